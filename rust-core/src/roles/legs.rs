//! The legs: each leg's thigh, shank, foot and toes (what foot plants and held feet need), by
//! the names the conventions give them, else from the rest pose.
//!
//! The conventions name different things:
//!
//! * ASF (CMU) names bones: `lfemur` is the thigh, `ltibia` the shank, `lfoot` the foot (ankle →
//!   ball), `ltoes` the toes.
//! * BVH names joints, and the core's bone ending at a BVH joint takes its name
//!   ([`crate::bvh`]): the thigh ends at the knee, `LeftLeg` (CMU's BVH conversions, Mixamo,
//!   LAFAN1) or `LeftKnee`; the shank at the ankle, `LeftFoot` or `LeftAnkle`; the foot at the
//!   ball, `LeftToeBase` or `LeftToe`; the toes at the End Site below it.
//!
//! Names are compared without case, without a namespace prefix (`mixamorig:`), and without
//! `_`, `-`, `.` or spaces. A foot without a toes bone of its own name takes its only child bone
//! (a BVH End Site).
//!
//! Where the names do not say (a skeleton of other names), the legs are read off the rest
//! pose ([`legs_from_hierarchy`]): each leg is the chain from the root to one of the two lowest
//! end points on either side, its thigh and shank the last two of its first run of bones that
//! point down, then the foot and the toes. Forward is where the feet point (ankle to toe tip),
//! and left is up × forward (a character facing +z has its left at +x).

use super::{find, in_line_child, parent, rest_positions, usable};
use crate::skeleton::Skeleton;
use thiserror::Error;

/// One leg's bones, as joint indices (each bone's end): knee, ankle, ball, toe tip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LegRoles {
    /// Hip → knee.
    pub femur: usize,
    /// Knee → ankle.
    pub tibia: usize,
    /// Ankle → ball.
    pub foot: usize,
    /// Ball → toe tip.
    pub toes: usize,
}

/// A bone of a leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegBone {
    Thigh,
    Shank,
    Foot,
    Toes,
}

impl LegBone {
    /// The role in words.
    pub fn name(self) -> &'static str {
        match self {
            LegBone::Thigh => "thigh",
            LegBone::Shank => "shank",
            LegBone::Foot => "foot",
            LegBone::Toes => "toes",
        }
    }

    /// The names of this role on side `side` (0 left, 1 right): ASF's bone, then the BVH joints
    /// the bone ends at (none for the toes, which end at an End Site).
    fn names(self, side: usize) -> Vec<String> {
        let (l, left) = if side == 0 {
            ("l", "Left")
        } else {
            ("r", "Right")
        };
        let (asf, bvh): (&str, &[&str]) = match self {
            LegBone::Thigh => ("femur", &["Leg", "Knee"]),
            LegBone::Shank => ("tibia", &["Foot", "Ankle"]),
            LegBone::Foot => ("foot", &["ToeBase", "Toe"]),
            LegBone::Toes => ("toes", &[]),
        };
        std::iter::once(format!("{l}{asf}"))
            .chain(bvh.iter().map(|n| format!("{left}{n}")))
            .collect()
    }
}

/// A leg role a skeleton lacks, in words.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "the skeleton has no bone for the {side} {}: walkreach looks for {}",
    role.name(),
    names.join(", ")
)]
pub struct RoleError {
    pub side: &'static str,
    pub role: LegBone,
    /// The names looked for (either convention).
    pub names: Vec<String>,
}

/// Both legs of `s`, left then right: from the ankles the user picked
/// ([`super::RoleJoints`]), else by name ([`legs_by_name`]), else from the rest pose
/// ([`legs_from_hierarchy`]); where none finds them, the names' error.
pub fn legs(s: &Skeleton) -> Result<[LegRoles; 2], RoleError> {
    let picked = [s.roles.left_ankle, s.roles.right_ankle].map(|a| usable(s, a));
    let search = || legs_by_name(s).or_else(|e| legs_from_hierarchy(s).ok_or(e));
    match picked {
        [Some(l), Some(r)] => Ok([from_ankle(s, 0, l)?, from_ankle(s, 1, r)?]),
        [Some(l), None] => Ok([from_ankle(s, 0, l)?, search()?[1]]),
        [None, Some(r)] => Ok([search()?[0], from_ankle(s, 1, r)?]),
        [None, None] => search(),
    }
}

/// The leg whose ankle (the shank's end) is joint `ankle`: the thigh above the shank, the
/// foot and toes the children most in line below it.
fn from_ankle(s: &Skeleton, side: usize, ankle: usize) -> Result<LegRoles, RoleError> {
    let side_name = if side == 0 { "left" } else { "right" };
    let missing = |role: LegBone| RoleError {
        side: side_name,
        role,
        names: vec![format!(
            "a bone {} the joint '{}' picked as the ankle",
            if role == LegBone::Thigh {
                "above"
            } else {
                "below"
            },
            s.bones[ankle - 1].name
        )],
    };
    let femur = parent(s, ankle);
    if femur == 0 {
        return Err(missing(LegBone::Thigh));
    }
    let foot = in_line_child(s, ankle).ok_or_else(|| missing(LegBone::Foot))?;
    let toes = in_line_child(s, foot).ok_or_else(|| missing(LegBone::Toes))?;
    Ok(LegRoles {
        femur,
        tibia: ankle,
        foot,
        toes,
    })
}

/// A bone that points down in the rest pose (within about 45° of straight down).
fn points_down(s: &Skeleton, joint: usize) -> bool {
    s.bones[joint - 1].direction.y < -0.7
}

/// The legs from the rest pose alone, or `None` if it does not show two (see the module's
/// note).
pub fn legs_from_hierarchy(s: &Skeleton) -> Option<[LegRoles; 2]> {
    let n = s.joint_count();
    let rest = rest_positions(s);
    let has_child = |j: usize| s.bones.iter().any(|b| b.parent == j);
    // Each end point's chain from the root, as joints (bones' ends), zero-length bones left out.
    let chain = |leaf: usize| {
        let mut c = vec![leaf];
        let mut j = leaf;
        while j != 0 {
            j = s.bones[j - 1].parent;
            if j != 0 {
                c.push(j);
            }
        }
        c.reverse();
        c.retain(|&j| s.bones[j - 1].length > 1e-9);
        c
    };
    // A leg: the last two bones of the chain's first run pointing down, then the foot and
    // the toes.
    let leg = |c: &[usize]| -> Option<LegRoles> {
        let start = c.iter().position(|&j| points_down(s, j))?;
        let run = c[start..]
            .iter()
            .take_while(|&&j| points_down(s, j))
            .count();
        let end = start + run; // the first bone after the run
        if run < 2 || c.len() < end + 2 {
            return None;
        }
        Some(LegRoles {
            femur: c[end - 2],
            tibia: c[end - 1],
            foot: c[end],
            toes: c[end + 1],
        })
    };
    let mut found: Vec<LegRoles> = (1..n)
        .filter(|&j| !has_child(j))
        .filter_map(|j| leg(&chain(j)))
        .collect();
    // Lowest toe tips first; a chain found from two end points once.
    found.sort_by(|a, b| rest[a.toes].y.total_cmp(&rest[b.toes].y));
    found.dedup_by_key(|l| l.foot);
    let forward = found.iter().take(2).fold(glam::DVec3::ZERO, |f, l| {
        f + (rest[l.toes] - rest[l.tibia]) * glam::DVec3::new(1.0, 0.0, 1.0)
    });
    let left = glam::DVec3::Y.cross(forward.normalize_or_zero());
    let side = |l: &LegRoles| (rest[l.femur] - rest[0]).dot(left);
    let a = *found.first()?;
    // The lowest leg on the other side of the body.
    let b = *found
        .iter()
        .skip(1)
        .find(|l| side(l) * side(&a) < 0.0 && l.femur != a.femur)?;
    Some(if side(&a) > 0.0 { [a, b] } else { [b, a] })
}

/// Both legs of `s` by the names of the conventions: left, then right.
pub fn legs_by_name(s: &Skeleton) -> Result<[LegRoles; 2], RoleError> {
    let side = |k: usize| -> Result<LegRoles, RoleError> {
        let side_name = if k == 0 { "left" } else { "right" };
        let missing = |role: LegBone, names: Vec<String>| RoleError {
            side: side_name,
            role,
            names,
        };
        let get = |role: LegBone| {
            let names = role.names(k);
            find(s, &names).ok_or_else(|| missing(role, names))
        };
        let (femur, tibia, foot) = (
            get(LegBone::Thigh)?,
            get(LegBone::Shank)?,
            get(LegBone::Foot)?,
        );
        let toes = match get(LegBone::Toes) {
            Ok(t) => t,
            Err(e) => {
                // The foot's only child bone (a BVH End Site).
                let mut children = (0..s.bones.len()).filter(|&b| s.bones[b].parent == foot);
                match (children.next(), children.next()) {
                    (Some(only), None) => only + 1,
                    _ => {
                        let mut names = e.names;
                        names.push("the foot's only child".into());
                        return Err(missing(LegBone::Toes, names));
                    }
                }
            }
        };
        Ok(LegRoles {
            femur,
            tibia,
            foot,
            toes,
        })
    };
    Ok([side(0)?, side(1)?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_side_looks_for_both_conventions() {
        assert_eq!(LegBone::Thigh.names(0), ["lfemur", "LeftLeg", "LeftKnee"]);
        assert_eq!(
            LegBone::Foot.names(1),
            ["rfoot", "RightToeBase", "RightToe"]
        );
        assert_eq!(LegBone::Toes.names(1), ["rtoes"]);
    }
}
