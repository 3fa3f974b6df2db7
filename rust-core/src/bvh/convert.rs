//! [`Bvh`] → the core's [`Skeleton`] and [`Motion`], so that [`crate::fk`] gives the BVH's
//! joint positions (see the module docs of [`crate::bvh`] for the mapping and conventions).

use super::{Bvh, BvhWarning, Units};
use crate::amc::Motion;
use crate::skeleton::{compose, AngleUnit, Bone, Channel, Root, Skeleton, METRES_PER_INCH};
use glam::{DQuat, DVec3};

/// Where a warning starts: 1 mm.
const WARN_M: f64 = 1e-3;

/// A converted file: the skeleton, its motion, and what the conversion had to approximate.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhImport {
    pub skeleton: Skeleton,
    pub motion: Motion,
    pub warnings: Vec<BvhWarning>,
}

/// Where a Motion value comes from in a BVH frame.
#[derive(Clone, Copy)]
pub(super) enum Source {
    /// A rotation channel (degrees → radians).
    Rotation(usize),
    /// A root position channel, plus the root's OFFSET on that axis (file units → metres).
    Position(usize, f64),
}

/// Position channels replace the OFFSET on their axes, rotation channels are reversed
/// (BVH reads outermost first, [`compose`] applies first listed first).
fn reversed_rotations(channels: &[Channel]) -> Vec<Channel> {
    let mut rev = channels.iter().rev().filter(|c| c.is_rotation());
    channels
        .iter()
        .map(|c| {
            if c.is_rotation() {
                rev.next().copied().unwrap_or(*c)
            } else {
                *c
            }
        })
        .collect()
}

pub(super) fn axis(c: Channel) -> usize {
    match c {
        Channel::Tx | Channel::Rx => 0,
        Channel::Ty | Channel::Ry => 1,
        Channel::Tz | Channel::Rz => 2,
    }
}

/// (unit direction, length) of a vector, or `None` for a zero vector. Scaled first so that
/// huge components cannot overflow the length to infinity.
fn direction_and_length(v: DVec3) -> Option<(DVec3, f64)> {
    let m = v.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let u = v / m;
    let l = u.length();
    Some((u / l, m * l))
}

impl Bvh {
    /// The file's name without directories or extension.
    fn stem(&self) -> String {
        std::path::Path::new(&self.file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// Joint `k`'s place in its parent in frame `f` (file units): its OFFSET, with the
    /// position channels of a non-root joint replacing it on the axes they cover. For the root,
    /// the OFFSET alone (its channels are added by the caller).
    pub(super) fn local_offset(&self, k: usize, row: Option<&[f64]>) -> DVec3 {
        let j = &self.joints[k];
        let mut v = j.offset;
        if let (Some(row), Some(_)) = (row, j.parent) {
            for (i, c) in j.channels.iter().enumerate() {
                if !c.is_rotation() {
                    v[axis(*c)] = row.get(j.first_channel + i).copied().unwrap_or(0.0);
                }
            }
        }
        v
    }

    /// Joint `k`'s rotation in frame `row` (BVH: the channels' product in listed order).
    fn local_rotation(&self, k: usize, row: &[f64]) -> DQuat {
        let j = &self.joints[k];
        let rots: Vec<(Channel, f64)> = j
            .channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_rotation())
            .map(|(i, c)| {
                let deg = row.get(j.first_channel + i).copied().unwrap_or(0.0);
                (*c, deg.to_radians())
            })
            .collect();
        compose(rots.into_iter().rev())
    }

    /// World joint positions (file units) in the rest pose: OFFSETs only, no rotation.
    pub fn rest_positions(&self) -> Vec<DVec3> {
        self.world(None)
    }

    /// World joint positions (file units) in frame `f` (0-based) by the BVH's own forward
    /// kinematics, or `None` past the last frame.
    pub fn frame_positions(&self, f: usize) -> Option<Vec<DVec3>> {
        self.frame(f).map(|row| self.world(Some(row)))
    }

    fn world(&self, row: Option<&[f64]>) -> Vec<DVec3> {
        let n = self.joints.len();
        let mut pos = vec![DVec3::ZERO; n];
        let mut rot = vec![DQuat::IDENTITY; n];
        for k in 0..n {
            let mut t = self.local_offset(k, row);
            let r = row.map_or(DQuat::IDENTITY, |row| self.local_rotation(k, row));
            match self.joints[k].parent {
                Some(p) if p < k => {
                    pos[k] = pos[p] + rot[p] * t;
                    rot[k] = rot[p] * r;
                }
                _ => {
                    if let Some(row) = row {
                        let j = &self.joints[k];
                        for (i, c) in j.channels.iter().enumerate() {
                            if !c.is_rotation() {
                                t[axis(*c)] += row.get(j.first_channel + i).copied().unwrap_or(0.0);
                            }
                        }
                    }
                    pos[k] = t;
                    rot[k] = r;
                }
            }
        }
        pos
    }

    /// The skeleton, lengths in metres. Joint `k` is BVH joint `k`; the bone ending at a joint
    /// has the OFFSET's direction and length (a non-root joint's position channels, first
    /// frame, replace it), and carries its parent's rotation channels unless the parent is the
    /// root. A zero-length bone keeps length 0 and takes its parent bone's direction (+Y under
    /// the root), so no direction is NaN. Limits are infinite; axes are the identity.
    pub fn to_skeleton(&self, units: Units) -> Skeleton {
        let m = units.metres_per_unit();
        let first = self.frame(0);
        let (root_channels, root_offset) = self
            .joints
            .first()
            .map_or((&[][..], DVec3::ZERO), |r| (&r.channels[..], r.offset));
        let mut bones: Vec<Bone> = Vec::with_capacity(self.joints.len().saturating_sub(1));
        for (k, j) in self.joints.iter().enumerate().skip(1) {
            let parent = j.parent.filter(|&p| p < k).unwrap_or(0);
            let v = self.local_offset(k, first) * m;
            let (direction, length) = direction_and_length(v).unwrap_or_else(|| {
                let d = if parent == 0 {
                    DVec3::Y
                } else {
                    bones[parent - 1].direction
                };
                (d, 0.0)
            });
            let dofs: Vec<Channel> = if parent == 0 {
                Vec::new()
            } else {
                reversed_rotations(&self.joints[parent].channels)
                    .into_iter()
                    .filter(|c| c.is_rotation())
                    .collect()
            };
            // The first bone leaving the same BVH joint holds its rotation.
            let twin_of = (parent != 0)
                .then(|| bones.iter().position(|b: &Bone| b.parent == parent))
                .flatten();
            bones.push(Bone {
                twin_of,
                name: j.name.clone(),
                id: Some(k as i64),
                direction,
                length,
                axis_values: [0.0; 3],
                axis_order: [Channel::Rx, Channel::Ry, Channel::Rz],
                axis_rotation: DQuat::IDENTITY,
                limits: vec![(f64::NEG_INFINITY, f64::INFINITY); dofs.len()],
                dofs,
                parent,
            });
        }
        let parents = std::iter::once(None)
            .chain(bones.iter().map(|b| Some(b.parent)))
            .collect();
        Skeleton {
            name: self.stem(),
            file: self.file.clone(),
            // So that `length_to_metres` (and AMC/ASF writing) use the file's unit.
            length_multiplier: METRES_PER_INCH / m,
            angle_unit: AngleUnit::Degrees,
            root: Root {
                order: reversed_rotations(root_channels),
                axis_order: [Channel::Rx, Channel::Ry, Channel::Rz],
                position: root_offset * m,
                orientation_values: [0.0; 3],
                axis_rotation: DQuat::IDENTITY,
            },
            parents,
            eval_order: (0..=bones.len()).collect(),
            bones,
            roles: Default::default(),
        }
    }

    /// Where each value of a Motion frame comes from, in [`Bvh::to_skeleton`]'s layout.
    pub(super) fn sources(&self) -> Vec<Source> {
        let rotations_reversed = |k: usize| -> Vec<usize> {
            let j = &self.joints[k];
            let idx: Vec<usize> = (0..j.channels.len())
                .filter(|&i| j.channels[i].is_rotation())
                .map(|i| j.first_channel + i)
                .collect();
            idx.into_iter().rev().collect()
        };
        let mut out = Vec::with_capacity(self.channel_count());
        let Some(root) = self.joints.first() else {
            return out;
        };
        let mut rev = rotations_reversed(0).into_iter();
        for (i, c) in root.channels.iter().enumerate() {
            out.push(if c.is_rotation() {
                Source::Rotation(rev.next().unwrap_or(root.first_channel + i))
            } else {
                Source::Position(root.first_channel + i, root.offset[axis(*c)])
            });
        }
        for (k, j) in self.joints.iter().enumerate().skip(1) {
            match j.parent {
                Some(p) if p != 0 && p < k => {
                    out.extend(rotations_reversed(p).into_iter().map(Source::Rotation))
                }
                _ => {}
            }
        }
        out
    }

    /// The clip in [`Bvh::to_skeleton`]'s channel layout: radians, metres; the root's
    /// position is its OFFSET plus its position channels. Named after the file.
    pub fn to_motion(&self, units: Units) -> Motion {
        let m = units.metres_per_unit();
        let sources = self.sources();
        let channels = sources.len();
        let mut values = Vec::with_capacity(self.frames * channels);
        for f in 0..self.frames {
            let row = self.frame(f).unwrap_or(&[]);
            let get = |i: usize| row.get(i).copied().unwrap_or(0.0);
            values.extend(sources.iter().map(|s| match *s {
                Source::Rotation(i) => get(i).to_radians(),
                Source::Position(i, offset) => (offset + get(i)) * m,
            }));
        }
        Motion {
            name: self.stem(),
            file: self.file.clone(),
            fps: self.fps(),
            frames: self.frames,
            channels,
            values,
        }
    }

    /// What [`Bvh::to_skeleton`] and [`Bvh::to_motion`] approximate in this file, in file
    /// order of the joints concerned.
    pub fn warnings(&self, units: Units) -> Vec<BvhWarning> {
        let m = units.metres_per_unit();
        let mut out = Vec::new();
        let (Some(first), Some(root)) = (self.frame(0), self.joints.first()) else {
            return out;
        };
        if root.channels.iter().any(|c| !c.is_rotation()) {
            let mut p = DVec3::ZERO;
            for (i, c) in root.channels.iter().enumerate() {
                if !c.is_rotation() {
                    p[axis(*c)] = first.get(root.first_channel + i).copied().unwrap_or(0.0);
                }
            }
            let o = root.offset * m;
            if o.length() > 10.0 * WARN_M && (p * m - o).length() < 0.1 * o.length() {
                out.push(BvhWarning::RootOffsetRepeated { offset_m: o });
            }
        }
        for (k, j) in self.joints.iter().enumerate().skip(1) {
            if j.channels.iter().all(|c| c.is_rotation()) {
                continue;
            }
            let v0 = self.local_offset(k, Some(first));
            let d = (v0 - j.offset).length() * m;
            if d > WARN_M {
                out.push(BvhWarning::PositionNotOffset {
                    joint: j.name.clone(),
                    difference_m: d,
                });
            }
            let (mut worst, mut at) = (0.0, 0);
            for f in 1..self.frames {
                let c = (self.local_offset(k, self.frame(f)) - v0).length() * m;
                if c > worst {
                    (worst, at) = (c, f);
                }
            }
            if worst > WARN_M {
                out.push(BvhWarning::JointMoves {
                    joint: j.name.clone(),
                    largest_change_m: worst,
                    frame: at + 1,
                });
            }
        }
        out
    }

    /// Skeleton, motion and warnings in one call.
    pub fn import(&self, units: Units) -> BvhImport {
        BvhImport {
            skeleton: self.to_skeleton(units),
            motion: self.to_motion(units),
            warnings: self.warnings(units),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::axis_rotation;

    #[test]
    fn bvh_rotations_reverse_in_place() {
        use Channel::*;
        assert_eq!(
            reversed_rotations(&[Tx, Rz, Ty, Rx, Ry]),
            vec![Tx, Ry, Ty, Rx, Rz]
        );
    }

    #[test]
    fn bvh_reading_order_is_composes_reverse() {
        // File `Zrotation Xrotation Yrotation` (a, b, c) means Rz(a)·Rx(b)·Ry(c).
        let (a, b, c) = (0.3, -0.7, 1.1);
        let bvh = axis_rotation(Channel::Rz, a)
            * axis_rotation(Channel::Rx, b)
            * axis_rotation(Channel::Ry, c);
        let ours = compose([(Channel::Ry, c), (Channel::Rx, b), (Channel::Rz, a)]);
        assert!(bvh.angle_between(ours) < 1e-12);
    }

    #[test]
    fn bvh_bone_directions_are_never_nan() {
        assert_eq!(direction_and_length(DVec3::ZERO), None);
        let (d, l) = direction_and_length(DVec3::new(1e300, 1e300, 0.0)).unwrap();
        assert!(d.is_finite() && l.is_finite() && (d.length() - 1.0).abs() < 1e-12);
        let (d, l) = direction_and_length(DVec3::new(0.0, -2.0, 0.0)).unwrap();
        assert_eq!((d, l), (DVec3::NEG_Y, 2.0));
    }
}
