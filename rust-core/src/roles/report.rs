//! The roles of a skeleton as the page shows them (the skeleton coloured by role, and a pick per
//! limb to correct them): what each finds, or why it finds nothing.

use super::{arm, head, legs, RoleJoints};
use crate::ik::Side;
use crate::skeleton::Skeleton;
use serde::Serialize;

/// One limb's role: its bones (as the joints at their ends, root side first) and the joint
/// that picks it (wrist point, ankle, head top), or why the skeleton has none.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct RoleFound {
    pub joints: Vec<usize>,
    pub key: Option<usize>,
    pub error: Option<String>,
}

impl RoleFound {
    fn of<E: std::fmt::Display>(found: Result<(Vec<usize>, usize), E>) -> RoleFound {
        match found {
            Ok((joints, key)) => RoleFound {
                joints,
                key: Some(key),
                error: None,
            },
            Err(e) => RoleFound {
                joints: Vec::new(),
                key: None,
                error: Some(e.to_string()),
            },
        }
    }
}

/// Every role of a skeleton and the picks it was found with.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct RolesReport {
    pub picked: RoleJoints,
    /// Thigh, shank, foot, toes.
    pub left_leg: RoleFound,
    pub right_leg: RoleFound,
    /// Three spine bones, clavicle, upper arm, forearm, then the wrist and hand bones.
    pub left_arm: RoleFound,
    pub right_arm: RoleFound,
    /// The bones that turn the head.
    pub head: RoleFound,
}

impl RolesReport {
    pub fn of(s: &Skeleton) -> RolesReport {
        let legs = legs(s);
        let leg = |k: usize| {
            RoleFound::of(legs.clone().map(|l| {
                let l = l[k];
                (vec![l.femur, l.tibia, l.foot, l.toes], l.tibia)
            }))
        };
        let arm_of = |side| RoleFound::of(arm(s, side).map(|a| (a.joints(), a.radius)));
        RolesReport {
            picked: s.roles,
            left_leg: leg(0),
            right_leg: leg(1),
            left_arm: arm_of(Side::Left),
            right_arm: arm_of(Side::Right),
            head: RoleFound::of(
                head(s)
                    .filter(|h| !h.is_empty())
                    .map(|h| {
                        let top = *h.last().expect("a bone");
                        (h, top)
                    })
                    .ok_or(
                        "the skeleton shows no head: walkreach looks for a bone named head \
                            (ASF) or a joint named Head (BVH)",
                    ),
            ),
        }
    }
}
