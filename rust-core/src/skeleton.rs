//! The skeleton read from an ASF file, in a data-oriented form.
//!
//! Joints are numbered root first (joint 0), then the ASF's bones in `:bonedata` order
//! (bone `b` is joint `b + 1`). A bone's joint sits at the bone's *end* point, so the
//! joint array is exactly the point cloud that forward kinematics produces.
//!
//! ```text
//!   root(0) ── lhipjoint(1) ── lfemur(2) ── ltibia(3) …
//!          └── lowerback(…) ── upperback ── thorax ── …
//! ```

use crate::num::Det;
use glam::{DQuat, DVec3};

/// Metres per inch: CMU lengths are inches × the ASF length multiplier.
pub const METRES_PER_INCH: f64 = 0.0254;

/// A rotational degree of freedom of a bone, or a channel of the root.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Channel {
    Tx,
    Ty,
    Tz,
    Rx,
    Ry,
    Rz,
}

impl Channel {
    pub fn parse(token: &str) -> Option<Channel> {
        Some(match token.to_ascii_lowercase().as_str() {
            "tx" => Channel::Tx,
            "ty" => Channel::Ty,
            "tz" => Channel::Tz,
            "rx" => Channel::Rx,
            "ry" => Channel::Ry,
            "rz" => Channel::Rz,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Channel::Tx => "tx",
            Channel::Ty => "ty",
            Channel::Tz => "tz",
            Channel::Rx => "rx",
            Channel::Ry => "ry",
            Channel::Rz => "rz",
        }
    }

    pub fn is_rotation(self) -> bool {
        matches!(self, Channel::Rx | Channel::Ry | Channel::Rz)
    }
}

/// Rotation about one coordinate axis (radians).
pub fn axis_rotation(channel: Channel, radians: f64) -> DQuat {
    match channel {
        Channel::Rx => DQuat::from_rotation_x(radians),
        Channel::Ry => DQuat::from_rotation_y(radians),
        Channel::Rz => DQuat::from_rotation_z(radians),
        _ => DQuat::IDENTITY,
    }
}

/// Composes rotations applied one after another about fixed axes, first listed first:
/// `[(Rx, a), (Ry, b), (Rz, c)]` gives Rz(c)·Ry(b)·Rx(a) (column vectors).
pub fn compose(rotations: impl IntoIterator<Item = (Channel, f64)>) -> DQuat {
    rotations
        .into_iter()
        .fold(DQuat::IDENTITY, |acc, (ch, r)| axis_rotation(ch, r) * acc)
}

/// The angle unit of a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum AngleUnit {
    Degrees,
    Radians,
}

impl AngleUnit {
    pub fn to_radians(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degrees => v.to_radians(),
            AngleUnit::Radians => v,
        }
    }
    pub fn from_radians(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degrees => v.to_degrees(),
            AngleUnit::Radians => v,
        }
    }
}

/// One ASF bone.
#[derive(Debug, Clone, PartialEq)]
pub struct Bone {
    pub name: String,
    pub id: Option<i64>,
    /// Unit vector in the global rest frame.
    pub direction: DVec3,
    /// Metres.
    pub length: f64,
    /// The `axis` line as given (file units) with its order, e.g. `([0, 0, 20], [Rx, Ry, Rz])`.
    pub axis_values: [f64; 3],
    pub axis_order: [Channel; 3],
    /// C: the bone's local frame in the global rest frame.
    pub axis_rotation: DQuat,
    /// Degrees of freedom in file order (CMU: a subset of rx ry rz, in that order).
    pub dofs: Vec<Channel>,
    /// One (lo, hi) per dof, radians; infinite where the file says `inf`.
    pub limits: Vec<(f64, f64)>,
    /// Parent joint index (0 = root).
    pub parent: usize,
    /// The bone whose rotation this one shares, if any: a BVH joint's rotation turns all its
    /// children, so the bones leaving one BVH joint carry copies of its channels (the first
    /// bone holds them, [`crate::bvh`]); whatever turns one must turn its twins. `None` in an
    /// ASF, whose bones turn on their own.
    pub twin_of: Option<usize>,
}

impl Bone {
    /// The bone's local rotation L = C·M·C⁻¹ (in the global rest frame) for dof angles
    /// (radians, in [`Bone::dofs`] order): what AMC values mean.
    pub fn local_rotation(&self, angles: &[f64]) -> DQuat {
        let m = compose(self.dofs.iter().copied().zip(angles.iter().copied()));
        self.axis_rotation * m * self.axis_rotation.inverse()
    }

    /// The dof angles of a local rotation ([`Bone::local_rotation`]'s inverse, as
    /// [`decompose`] gives it).
    pub fn dof_angles(&self, local: DQuat) -> Vec<f64> {
        let c = self.axis_rotation;
        decompose(c.inverse() * local * c, &self.dofs)
    }
}

/// The root's specification.
#[derive(Debug, Clone, PartialEq)]
pub struct Root {
    /// Channel order of the AMC root line, e.g. TX TY TZ RX RY RZ.
    pub order: Vec<Channel>,
    pub axis_order: [Channel; 3],
    /// Rest position, metres.
    pub position: DVec3,
    /// `orientation` as given (file units).
    pub orientation_values: [f64; 3],
    /// C_root.
    pub axis_rotation: DQuat,
}

/// A whole skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// `:name` of the ASF, or the file stem.
    pub name: String,
    pub file: String,
    /// The ASF's `length` multiplier L (metres = value / L × 0.0254).
    pub length_multiplier: f64,
    pub angle_unit: AngleUnit,
    pub root: Root,
    pub bones: Vec<Bone>,
    /// Joint parents: `parents[0] = None` (root), `parents[b + 1] = Some(bones[b].parent)`.
    pub parents: Vec<Option<usize>>,
    /// Joints in an order where every parent comes before its children.
    pub eval_order: Vec<usize>,
    /// Roles the user set by hand (none from a file): [`crate::roles`] takes them first.
    pub roles: crate::roles::RoleJoints,
}

impl Skeleton {
    /// Gives each bone of `changed` (bone indices) its new local rotation in `local` (one
    /// frame's, joint-indexed) to its twins ([`Bone::twin_of`]), so that a BVH joint turns
    /// all its children as one. Nothing changes on an ASF skeleton.
    pub fn share_rotations(&self, local: &mut [DQuat], changed: impl IntoIterator<Item = usize>) {
        for c in changed {
            let Some(bone) = self.bones.get(c) else {
                continue;
            };
            let head = bone.twin_of.unwrap_or(c);
            for (b, other) in self.bones.iter().enumerate() {
                if b != c && (b == head || other.twin_of == Some(head)) {
                    local[b + 1] = local[c + 1];
                }
            }
        }
    }

    /// Number of joints (root + bones).
    pub fn joint_count(&self) -> usize {
        self.bones.len() + 1
    }

    /// Joint names: "root" then the bones.
    pub fn joint_names(&self) -> Vec<&str> {
        std::iter::once("root")
            .chain(self.bones.iter().map(|b| b.name.as_str()))
            .collect()
    }

    /// The joint index of a name ("root" is 0).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        if name == "root" {
            return Some(0);
        }
        self.bones
            .iter()
            .position(|b| b.name == name)
            .map(|b| b + 1)
    }

    /// The bone index of a name.
    pub fn bone_index(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }

    /// File units → metres.
    pub fn length_to_metres(&self) -> f64 {
        METRES_PER_INCH / self.length_multiplier
    }

    /// Bone length in metres of each joint (0 for the root).
    pub fn joint_lengths(&self) -> Vec<f64> {
        std::iter::once(0.0)
            .chain(self.bones.iter().map(|b| b.length))
            .collect()
    }

    /// Total number of channel values in one AMC frame (root's included).
    pub fn channel_count(&self) -> usize {
        self.root.order.len() + self.bones.iter().map(|b| b.dofs.len()).sum::<usize>()
    }

    /// Offset of each bone's first value within a frame's channel vector.
    pub fn channel_offsets(&self) -> Vec<usize> {
        let mut at = self.root.order.len();
        self.bones
            .iter()
            .map(|b| {
                let o = at;
                at += b.dofs.len();
                o
            })
            .collect()
    }
}

/// The dof angles (radians, in `dofs` order) of a rotation composed as [`compose`] does:
/// the exact inverse for three dofs; for fewer, the closest angles about those axes (a
/// rotation with a component about a missing axis — a blend, say — loses that component).
pub fn decompose(q: DQuat, dofs: &[Channel]) -> Vec<f64> {
    use glam::EulerRot as E;
    let letter = |c: Channel| match c {
        Channel::Rx => 'x',
        Channel::Ry => 'y',
        _ => 'z',
    };
    let third = |a: Channel, b: Channel| {
        [Channel::Rx, Channel::Ry, Channel::Rz]
            .into_iter()
            .find(|c| *c != a && *c != b)
            .unwrap()
    };
    match dofs {
        [] => Vec::new(),
        [c] => {
            let axis = match c {
                Channel::Rx => DVec3::X,
                Channel::Ry => DVec3::Y,
                _ => DVec3::Z,
            };
            let q = if q.w < 0.0 { -q } else { q };
            vec![2.0 * q.xyz().dot(axis).datan2(q.w)]
        }
        [a, b] => {
            let full = decompose(q, &[*a, *b, third(*a, *b)]);
            vec![full[0], full[1]]
        }
        [a, b, c, ..] => {
            let order: String = [letter(*a), letter(*b), letter(*c)].iter().collect();
            // Extrinsic order = first listed applied first, as `compose` composes.
            let rot = match order.as_str() {
                "xyz" => E::XYZEx,
                "xzy" => E::XZYEx,
                "yxz" => E::YXZEx,
                "yzx" => E::YZXEx,
                "zxy" => E::ZXYEx,
                _ => E::ZYXEx,
            };
            let (x, y, z) = q.to_euler(rot);
            vec![x, y, z]
        }
    }
}
