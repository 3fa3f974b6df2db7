//! Any skeleton of the core (an ASF's, typically) as a BVH hierarchy, so that a walk planned on
//! ASF/AMC clips downloads as BVH too (issue 12 §3).
//!
//! An ASF bone's dofs turn the bone itself about its start; a BVH joint's rotation turns its
//! children. So each bone `b` becomes a BVH joint *at its start*, carrying `b`'s local rotation
//! L = C·M·C⁻¹ (which is in the world-aligned rest axes, BVH's convention, see [`crate::fk`]);
//! its children's OFFSETs are `b`'s rest vector (length · direction), and a bone with no child
//! ends in an End Site at that vector. Bones that leave the root start at it (OFFSET 0). This is
//! the layout of the CMU database's own BVH conversions (`LHipJoint` at the root with OFFSET 0,
//! `LeftUpLeg` at the hip, …), and siblings keep their own rotations because each is its own
//! joint.
//!
//! ```text
//!   ASF:  root ──lhipjoint──▶ ──lfemur──▶ ──ltibia──▶ …
//!   BVH:  ROOT Hips (at root)
//!           JOINT LHipJoint   OFFSET 0          rotation of lhipjoint
//!             JOINT LeftUpLeg OFFSET lhipjoint  rotation of lfemur
//!               JOINT LeftLeg OFFSET lfemur     rotation of ltibia …
//! ```
//!
//! Names: a CMU bone takes the name the CMU BVH conversions give its joint (so the reader's role
//! names find the legs again, and Blender's retargeting presets recognise them); any other bone
//! keeps its own. Every joint has the three rotation channels `Zrotation Yrotation Xrotation`
//! (R = Rz·Ry·Rx), a bone without dofs writing zeros: Blender's importer reads any rotation
//! order per joint, and a constant order keeps the file plain. The ROOT adds `Xposition
//! Yposition Zposition` first, its OFFSET is 0 and the channels carry the whole position. Y is
//! up, as the core and Blender's importer (axis_up = Y) expect.

use super::{Bvh, BvhJoint, Units};
use crate::amc::Motion;
use crate::fk;
use crate::skeleton::{decompose, Channel, Skeleton};
use glam::DVec3;
use std::collections::HashSet;

/// A joint's rotation channels in file order (R = Rz·Ry·Rx), and the same axes in the order
/// [`decompose`] takes them (first applied first).
const FILE_ROTATIONS: [Channel; 3] = [Channel::Rz, Channel::Ry, Channel::Rx];
const APPLIED: [Channel; 3] = [Channel::Rx, Channel::Ry, Channel::Rz];

/// CMU's ASF bone names and the joint names of the CMU BVH conversions (the joint at the bone's
/// start). The root is `Hips`.
const CMU_NAMES: [(&str, &str); 31] = [
    ("root", "Hips"),
    ("lhipjoint", "LHipJoint"),
    ("lfemur", "LeftUpLeg"),
    ("ltibia", "LeftLeg"),
    ("lfoot", "LeftFoot"),
    ("ltoes", "LeftToeBase"),
    ("rhipjoint", "RHipJoint"),
    ("rfemur", "RightUpLeg"),
    ("rtibia", "RightLeg"),
    ("rfoot", "RightFoot"),
    ("rtoes", "RightToeBase"),
    ("lowerback", "LowerBack"),
    ("upperback", "Spine"),
    ("thorax", "Spine1"),
    ("lowerneck", "Neck"),
    ("upperneck", "Neck1"),
    ("head", "Head"),
    ("lclavicle", "LeftShoulder"),
    ("lhumerus", "LeftArm"),
    ("lradius", "LeftForeArm"),
    ("lwrist", "LeftHand"),
    ("lhand", "LeftFingerBase"),
    ("lfingers", "LeftHandIndex1"),
    ("lthumb", "LThumb"),
    ("rclavicle", "RightShoulder"),
    ("rhumerus", "RightArm"),
    ("rradius", "RightForeArm"),
    ("rwrist", "RightHand"),
    ("rhand", "RightFingerBase"),
    ("rfingers", "RightHandIndex1"),
    ("rthumb", "RThumb"),
];

/// A skeleton's BVH hierarchy (no frames), and where each of the skeleton's joints lies in it.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonLayout {
    /// The hierarchy in file order; `frames` 0.
    pub bvh: Bvh,
    /// `joint_of[j]`: the BVH joint (or End Site) at the skeleton's joint `j` (joint `b + 1` is
    /// bone `b`'s end: its first child's joint, or its End Site).
    pub joint_of: Vec<usize>,
    /// `rotates[k]`: the skeleton joint whose local rotation BVH joint `k`'s channels carry
    /// (`Some(0)` for the root, `Some(b + 1)` for bone `b`), `None` for an End Site.
    rotates: Vec<Option<usize>>,
}

/// The BVH name of a skeleton bone (or of the root, `None`).
fn bvh_name(s: &Skeleton, bone: Option<usize>) -> String {
    let own = bone.map_or("root", |b| s.bones[b].name.as_str());
    CMU_NAMES
        .iter()
        .find(|(asf, _)| *asf == own)
        .map_or(own, |(_, bvh)| bvh)
        .to_string()
}

/// `name`, or `name_2`, `name_3` … where taken; a name that BVH cannot hold (empty, or with
/// white space or braces) becomes `joint`.
fn unique(name: String, taken: &mut HashSet<String>) -> String {
    let ok = !name.is_empty() && !name.chars().any(|c| c.is_whitespace() || "{}".contains(c));
    let base = if ok { name } else { "joint".to_string() };
    let mut out = base.clone();
    let mut n = 1;
    while taken.contains(&out) {
        n += 1;
        out = format!("{base}_{n}");
    }
    taken.insert(out.clone());
    out
}

impl SkeletonLayout {
    /// The hierarchy of `s` with lengths in `units`.
    pub fn new(s: &Skeleton, units: Units) -> SkeletonLayout {
        let m = units.metres_per_unit();
        let joints_n = s.joint_count();
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); joints_n];
        for (b, bone) in s.bones.iter().enumerate() {
            if bone.parent < joints_n && bone.parent != b + 1 {
                children[bone.parent].push(b);
            }
        }
        let mut out = Builder::default();
        let root_channels = [Channel::Tx, Channel::Ty, Channel::Tz]
            .into_iter()
            .chain(FILE_ROTATIONS)
            .collect();
        out.push(bvh_name(s, None), None, DVec3::ZERO, root_channels, Some(0));
        let mut joint_of: Vec<Option<usize>> = vec![None; joints_n];
        joint_of[0] = Some(0);
        // Depth first, children in bone order: the order the file lists them, and so the order
        // a reader numbers them in. (bone, BVH index of the joint its bone starts from.)
        let mut stack: Vec<(usize, usize)> = children[0].iter().rev().map(|&b| (b, 0)).collect();
        let mut visited = vec![false; s.bones.len()];
        while let Some((b, parent_at)) = stack.pop() {
            if std::mem::replace(&mut visited[b], true) {
                continue;
            }
            let bone = &s.bones[b];
            let offset = match bone.parent {
                0 => DVec3::ZERO,
                p => {
                    let pb = &s.bones[p - 1];
                    pb.direction * pb.length / m
                }
            };
            let name = bvh_name(s, Some(b));
            let at = out.push(
                name,
                Some(parent_at),
                offset,
                FILE_ROTATIONS.to_vec(),
                Some(b + 1),
            );
            // A bone's end is where its first child starts.
            joint_of[bone.parent].get_or_insert(at);
            let kids = &children[b + 1];
            if kids.is_empty() {
                let name = format!("{}_end", out.joints[at].name);
                let tip = bone.direction * bone.length / m;
                joint_of[b + 1] = Some(out.push(name, Some(at), tip, Vec::new(), None));
            }
            for &c in kids.iter().rev() {
                stack.push((c, at));
            }
        }
        SkeletonLayout {
            bvh: Bvh {
                file: format!("{}.bvh", s.name),
                joints: out.joints,
                frames: 0,
                frame_time: 1.0 / 120.0,
                values: Vec::new(),
                frame_lines: Vec::new(),
            },
            joint_of: joint_of.into_iter().map(|j| j.unwrap_or(0)).collect(),
            rotates: out.rotates,
        }
    }

    /// `motion` (on `s`, the skeleton this layout was made from) as a BVH table on this
    /// hierarchy: positions in the layout's units, rotations in degrees, `Frame Time` from the
    /// motion's rate.
    pub fn with_motion(&self, s: &Skeleton, units: Units, motion: &Motion) -> Bvh {
        let m = units.metres_per_unit();
        let lp = fk::local_poses(s, motion);
        let per_frame = self.bvh.channel_count();
        let mut values = Vec::with_capacity(lp.frames * per_frame);
        for f in 0..lp.frames {
            let local = &lp.local[f * lp.joints..(f + 1) * lp.joints];
            let root = lp.root[f] / m;
            values.extend([root.x, root.y, root.z]);
            for r in self.rotates.iter().flatten() {
                // x, y, z applied in that order; the file lists them Z Y X.
                let a = decompose(local[*r], &APPLIED);
                values.extend(a.iter().rev().map(|v| v.to_degrees()));
            }
        }
        Bvh {
            frames: lp.frames,
            frame_time: 1.0 / motion.fps,
            values,
            ..self.bvh.clone()
        }
    }
}

/// The joints as they are listed, with a running channel count and unique names.
#[derive(Default)]
struct Builder {
    joints: Vec<BvhJoint>,
    rotates: Vec<Option<usize>>,
    channels: usize,
    taken: HashSet<String>,
}

impl Builder {
    /// Appends a joint (an End Site where it has no channels and a parent); returns its index.
    fn push(
        &mut self,
        name: String,
        parent: Option<usize>,
        offset: DVec3,
        channels: Vec<Channel>,
        rotates: Option<usize>,
    ) -> usize {
        let first_channel = self.channels;
        self.channels += channels.len();
        self.joints.push(BvhJoint {
            name: unique(name, &mut self.taken),
            parent,
            offset,
            end_site: channels.is_empty() && parent.is_some(),
            channels,
            first_channel,
            line: 0,
        });
        self.rotates.push(rotates);
        self.joints.len() - 1
    }
}
