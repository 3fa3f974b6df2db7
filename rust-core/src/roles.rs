//! What the planners need of a skeleton, by role rather than by name (issue 12 §2): each leg's
//! thigh, shank, foot and toes, found by the names the common conventions give them.
//!
//! A role is a *bone* of the core's skeleton, given as the joint at its end (bone `b` is joint
//! `b + 1`, see [`crate::skeleton`]). The conventions name different things:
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

/// A leg role a skeleton lacks, in words.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "the skeleton has no bone for the {side} {role}: walkreach looks for {}",
    names.join(", ")
)]
pub struct RoleError {
    pub side: &'static str,
    pub role: &'static str,
    /// The names looked for (either convention).
    pub names: Vec<String>,
}

/// The names of one role on one side, by convention: ASF's bone, then BVH's joints.
fn role_names(side: usize, role: &str) -> Vec<String> {
    let (l, left) = if side == 0 {
        ("l", "Left")
    } else {
        ("r", "Right")
    };
    let bvh: &[&str] = match role {
        "thigh" => &["Leg", "Knee"],
        "shank" => &["Foot", "Ankle"],
        "foot" => &["ToeBase", "Toe"],
        _ => &[],
    };
    let asf = match role {
        "thigh" => "femur",
        "shank" => "tibia",
        "foot" => "foot",
        _ => "toes",
    };
    std::iter::once(format!("{l}{asf}"))
        .chain(bvh.iter().map(|n| format!("{left}{n}")))
        .collect()
}

/// A name as compared: no namespace, no separators, lower case.
fn key(name: &str) -> String {
    let bare = name.rsplit(':').next().unwrap_or(name);
    bare.chars()
        .filter(|c| !matches!(c, '_' | '-' | '.' | ' '))
        .flat_map(char::to_lowercase)
        .collect()
}

/// The joint of the bone named as one of `names`, if any.
fn find(s: &Skeleton, names: &[String]) -> Option<usize> {
    let wanted: Vec<String> = names.iter().map(|n| key(n)).collect();
    wanted.iter().find_map(|w| {
        s.bones
            .iter()
            .position(|b| key(&b.name) == *w)
            .map(|b| b + 1)
    })
}

/// Both legs of `s`: left, then right.
pub fn legs(s: &Skeleton) -> Result<[LegRoles; 2], RoleError> {
    let side = |k: usize| -> Result<LegRoles, RoleError> {
        let side_name = if k == 0 { "left" } else { "right" };
        let get = |role: &'static str| {
            let names = role_names(k, role);
            find(s, &names).ok_or(RoleError {
                side: side_name,
                role,
                names,
            })
        };
        let (femur, tibia, foot) = (get("thigh")?, get("shank")?, get("foot")?);
        let toes = match find(s, &role_names(k, "toes")) {
            Some(t) => t,
            None => {
                // The foot's only child bone (a BVH End Site).
                let children: Vec<usize> = (0..s.bones.len())
                    .filter(|&b| s.bones[b].parent == foot)
                    .map(|b| b + 1)
                    .collect();
                match children[..] {
                    [only] => only,
                    _ => {
                        return Err(RoleError {
                            side: side_name,
                            role: "toes",
                            names: vec![
                                role_names(k, "toes")[0].clone(),
                                "the foot's only child".into(),
                            ],
                        })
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
    fn names_compare_without_namespace_case_or_separators() {
        assert_eq!(key("mixamorig:LeftToe_Base"), "lefttoebase");
        assert_eq!(key("Left Leg"), "leftleg");
        assert_eq!(key("lfemur"), "lfemur");
    }

    #[test]
    fn each_side_looks_for_both_conventions() {
        assert_eq!(role_names(0, "thigh"), ["lfemur", "LeftLeg", "LeftKnee"]);
        assert_eq!(role_names(1, "foot"), ["rfoot", "RightToeBase", "RightToe"]);
        assert_eq!(role_names(1, "toes"), ["rtoes"]);
    }
}
