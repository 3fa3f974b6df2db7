//! Forward kinematics: channel values → local joint rotations → world joint positions.
//!
//! With column vectors, C the bone's `axis` rotation and M its motion rotation (dofs applied
//! in file order, so M = Rz·Ry·Rx for CMU's `rx ry rz`), a bone's local rotation is
//! L = C·M·C⁻¹ and its global rotation G = G_parent·L (root: G = C_root·M_root·C_root⁻¹).
//! A bone's end point is its parent's end point plus `length · G · direction`.
//!
//! Results are stored data-oriented: flat frames × joints arrays.

use crate::amc::Motion;
use crate::skeleton::{compose, Channel, Skeleton};
use glam::{DQuat, DVec3, Quat, Vec3};

/// A clip as local joint rotations and root translations: what blending and resampling
/// interpolate. `local[f * joints + j]` is joint j's L in frame f (joint 0 = root's G).
#[derive(Debug, Clone, PartialEq)]
pub struct LocalPoses {
    pub fps: f64,
    pub frames: usize,
    pub joints: usize,
    /// Root position per frame, metres.
    pub root: Vec<DVec3>,
    pub local: Vec<DQuat>,
}

impl LocalPoses {
    /// A 64-bit FNV-1a hash of the motion's every bit (rate, sizes, root positions, local
    /// rotations): two motions with the same digest are, for any practical purpose, the same to
    /// the bit — what a test compares across targets (native and WebAssembly) without moving
    /// the motion itself.
    pub fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |v: u64| {
            for b in v.to_le_bytes() {
                h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        eat(self.fps.to_bits());
        eat(self.frames as u64);
        eat(self.joints as u64);
        for r in &self.root {
            r.to_array().iter().for_each(|x| eat(x.to_bits()));
        }
        for q in &self.local {
            q.to_array().iter().for_each(|x| eat(x.to_bits()));
        }
        h
    }
}

/// World positions (metres, Y up) and rotations per frame and joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Poses {
    pub fps: f64,
    pub frames: usize,
    pub joints: usize,
    pub positions: Vec<Vec3>,
    pub rotations: Vec<Quat>,
}

impl Poses {
    pub fn position(&self, frame: usize, joint: usize) -> Vec3 {
        self.positions[frame * self.joints + joint]
    }
    /// frames × joints × 7 floats: x y z, then quaternion x y z w.
    pub fn to_buffer(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.positions.len() * 7);
        for (p, q) in self.positions.iter().zip(&self.rotations) {
            out.extend_from_slice(&[p.x, p.y, p.z, q.x, q.y, q.z, q.w]);
        }
        out
    }
    /// frames × joints × 3 floats (the `.npy` layout).
    pub fn position_buffer(&self) -> Vec<f32> {
        self.positions
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .collect()
    }
}

/// Channel values → local rotations.
pub fn local_poses(skeleton: &Skeleton, motion: &Motion) -> LocalPoses {
    let joints = skeleton.joint_count();
    let offsets = skeleton.channel_offsets();
    let c_root = skeleton.root.axis_rotation;
    let mut root = Vec::with_capacity(motion.frames);
    let mut local = Vec::with_capacity(motion.frames * joints);
    for f in 0..motion.frames {
        let row = motion.frame(f);
        let mut t = skeleton.root.position;
        let mut rots = Vec::with_capacity(3);
        for (k, ch) in skeleton.root.order.iter().enumerate() {
            match ch {
                Channel::Tx => t.x = row[k],
                Channel::Ty => t.y = row[k],
                Channel::Tz => t.z = row[k],
                r => rots.push((*r, row[k])),
            }
        }
        root.push(t);
        local.push(c_root * compose(rots) * c_root.inverse());
        for (b, bone) in skeleton.bones.iter().enumerate() {
            let vals = &row[offsets[b]..offsets[b] + bone.dofs.len()];
            local.push(bone.local_rotation(vals));
        }
    }
    LocalPoses {
        fps: motion.fps,
        frames: motion.frames,
        joints,
        root,
        local,
    }
}

/// Local rotations → world positions and rotations.
pub fn forward(skeleton: &Skeleton, lp: &LocalPoses) -> Poses {
    let joints = lp.joints;
    let mut positions = vec![Vec3::ZERO; lp.frames * joints];
    let mut rotations = vec![Quat::IDENTITY; lp.frames * joints];
    let mut g = vec![DQuat::IDENTITY; joints];
    let mut p = vec![DVec3::ZERO; joints];
    for f in 0..lp.frames {
        world_frame(
            skeleton,
            lp.root[f],
            &lp.local[f * joints..(f + 1) * joints],
            &mut g,
            &mut p,
        );
        for j in 0..joints {
            positions[f * joints + j] = p[j].as_vec3();
            rotations[f * joints + j] = g[j].as_quat();
        }
    }
    Poses {
        fps: lp.fps,
        frames: lp.frames,
        joints,
        positions,
        rotations,
    }
}

/// One frame's world rotations `g` and joint end points `p` (root: its position) from its root
/// position and local rotations, in full precision.
pub fn world_frame(
    skeleton: &Skeleton,
    root: DVec3,
    local: &[DQuat],
    g: &mut [DQuat],
    p: &mut [DVec3],
) {
    for &j in &skeleton.eval_order {
        if j == 0 {
            g[0] = local[0];
            p[0] = root;
        } else {
            let bone = &skeleton.bones[j - 1];
            let parent = bone.parent;
            g[j] = (g[parent] * local[j]).normalize();
            p[j] = p[parent] + bone.length * (g[j] * bone.direction);
        }
    }
}

/// Parse result → world poses in one call.
pub fn motion_poses(skeleton: &Skeleton, motion: &Motion) -> Poses {
    forward(skeleton, &local_poses(skeleton, motion))
}

/// Resamples to `fps`. When `fps` divides the source rate, keeps every n-th frame starting
/// with the first (exact copies); otherwise interpolates (root linearly, rotations by slerp)
/// at t = k / fps for every t inside the clip.
pub fn resample(lp: &LocalPoses, fps: f64) -> LocalPoses {
    let ratio = lp.fps / fps;
    let joints = lp.joints;
    if (ratio - ratio.round()).abs() < 1e-9 && ratio.round() >= 1.0 {
        let n = ratio.round() as usize;
        let picked: Vec<usize> = (0..lp.frames).step_by(n).collect();
        return LocalPoses {
            fps,
            frames: picked.len(),
            joints,
            root: picked.iter().map(|&f| lp.root[f]).collect(),
            local: picked
                .iter()
                .flat_map(|&f| lp.local[f * joints..(f + 1) * joints].iter().copied())
                .collect(),
        };
    }
    let frames = if lp.frames == 0 {
        0
    } else {
        ((lp.frames - 1) as f64 / ratio + 1e-9).floor() as usize + 1
    };
    let mut root = Vec::with_capacity(frames);
    let mut local = Vec::with_capacity(frames * joints);
    for k in 0..frames {
        let s = k as f64 * ratio;
        let a = (s.floor() as usize).min(lp.frames - 1);
        let b = (a + 1).min(lp.frames - 1);
        let t = s - a as f64;
        root.push(lp.root[a].lerp(lp.root[b], t));
        for j in 0..joints {
            let qa = lp.local[a * joints + j];
            let mut qb = lp.local[b * joints + j];
            if qa.dot(qb) < 0.0 {
                qb = -qb;
            }
            local.push(qa.slerp(qb, t));
        }
    }
    LocalPoses {
        fps,
        frames,
        joints,
        root,
        local,
    }
}

/// The inverse of [`local_poses`]: channel values (radians, metres) that reproduce `lp`
/// on `skeleton`, ready for [`crate::write_amc`]. Angles are unwrapped frame to frame so a
/// channel never jumps by a full turn.
pub fn to_motion(skeleton: &Skeleton, lp: &LocalPoses, name: &str) -> Motion {
    use crate::skeleton::decompose;
    let channels = skeleton.channel_count();
    let offsets = skeleton.channel_offsets();
    let mut values = vec![0.0; lp.frames * channels];
    let c_root = skeleton.root.axis_rotation;
    let root_rots: Vec<Channel> = skeleton
        .root
        .order
        .iter()
        .copied()
        .filter(|c| c.is_rotation())
        .collect();
    for f in 0..lp.frames {
        let row = &mut values[f * channels..(f + 1) * channels];
        let local = &lp.local[f * lp.joints..(f + 1) * lp.joints];
        let angles = decompose(c_root.inverse() * local[0] * c_root, &root_rots);
        let mut r = 0;
        for (k, ch) in skeleton.root.order.iter().enumerate() {
            row[k] = match ch {
                Channel::Tx => lp.root[f].x,
                Channel::Ty => lp.root[f].y,
                Channel::Tz => lp.root[f].z,
                _ => {
                    r += 1;
                    angles[r - 1]
                }
            };
        }
        for (b, bone) in skeleton.bones.iter().enumerate() {
            if bone.dofs.is_empty() {
                continue;
            }
            let angles = bone.dof_angles(local[b + 1]);
            row[offsets[b]..offsets[b] + bone.dofs.len()].copy_from_slice(&angles);
        }
    }
    // Unwrap: keep each rotation channel within half a turn of its previous value.
    let is_rot: Vec<bool> = skeleton
        .root
        .order
        .iter()
        .map(|c| c.is_rotation())
        .chain(
            skeleton
                .bones
                .iter()
                .flat_map(|b| b.dofs.iter().map(|_| true)),
        )
        .collect();
    for f in 1..lp.frames {
        for (ch, rot) in is_rot.iter().enumerate() {
            if *rot {
                let prev = values[(f - 1) * channels + ch];
                let v = &mut values[f * channels + ch];
                *v -= std::f64::consts::TAU * ((*v - prev) / std::f64::consts::TAU).round();
            }
        }
    }
    Motion {
        name: name.to_string(),
        file: format!("{name}.amc"),
        fps: lp.fps,
        frames: lp.frames,
        channels,
        values,
    }
}
