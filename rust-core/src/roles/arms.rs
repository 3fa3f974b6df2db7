//! The arms and the neck: each arm's chain for FABRIK (three spine bones, clavicle, upper arm,
//! forearm, then the wrist and hand bones it carries) and the bones that turn the head.
//!
//! The chain is found from its *wrist point* (the forearm's end) up: the forearm, the upper arm
//! above it, the clavicle above that, and the three bones above the clavicle are the spine's
//! (lower bones of a longer spine keep the walk's pose). Below the wrist point, the wrist and
//! hand are the child bones most in line with the forearm at rest (a Mixamo hand's middle
//! finger rather than its thumb); a hand that ends in an End Site has no hand bone, and one
//! that ends at the wrist point (LAFAN1's) neither.
//!
//! The wrist point by name:
//!
//! * ASF (CMU) names bones: the forearm is `lradius`, so the wrist point is its end.
//! * BVH names joints, and the core's bone ending at a joint takes its name ([`crate::bvh`]):
//!   the wrist point is the joint `LeftHand` (CMU's conversions, Mixamo, LAFAN1) or
//!   `LeftWrist`. The bone ending there carries the elbow's rotation (the forearm), the one
//!   above it the shoulder's, and so on up: the BVH joints `Spine … Spine2, LeftShoulder,
//!   LeftArm, LeftForeArm` turn the chain's bones in that order.
//!
//! Where the names do not say ([`arm_from_hierarchy`]): the hand is the end point farthest to
//! that side of the body at rest (left is up × forward, forward where the feet point), and on
//! its chain from the root the upper arm and forearm are the two consecutive bones longest
//! together.
//!
//! The neck ([`head`]): the bones that turn the head, root side first: from the head's top (the
//! end of ASF's bone `head`; in BVH, of the most upright bone leaving the joint `Head`) down to
//! the spine's top, the bones of the arms' spine and those sharing its rotation left out. ASF:
//! `lowerneck`, `upperneck`, `head`; BVH: the bones leaving the joints `Neck`, `Neck1` and
//! `Head` (the bone leaving the thorax's joint toward the neck carries the thorax's rotation).

use super::{find, in_line_child, legs, parent, rest_positions, usable};
use crate::ik::Side;
use crate::skeleton::Skeleton;
use glam::DVec3;
use thiserror::Error;

/// One arm's chain, as joint indices (each bone's end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArmRoles {
    /// Lower, middle and upper spine bones: the upper one ends where the clavicle starts.
    pub spine: [usize; 3],
    pub clavicle: usize,
    /// The upper arm (its end is the elbow).
    pub humerus: usize,
    /// The forearm (its end is the wrist point).
    pub radius: usize,
    /// The bone below the wrist point, and the one below it: none where the arm ends there
    /// (a LAFAN1 hand is a joint without an End Site: a point at the wrist).
    pub wrist: Option<usize>,
    pub hand: Option<usize>,
}

impl ArmRoles {
    /// The chain's bones (joints) root side first; the wrist and hand where there are.
    pub fn joints(&self) -> Vec<usize> {
        let mut v = self.spine.to_vec();
        v.extend([self.clavicle, self.humerus, self.radius]);
        v.extend(self.wrist);
        v.extend(self.hand);
        v
    }
}

/// Why a skeleton has no arm chain, in words.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ArmRoleError {
    #[error(
        "the skeleton has no {side} wrist: walkreach looks for the bone {} or the joint {}, \
         or an end point to that side of the body",
        names[0],
        names[1..].join(" or ")
    )]
    NoWrist {
        side: &'static str,
        names: Vec<String>,
    },
    #[error(
        "the {side} arm's chain needs three spine bones above the root before the clavicle \
         '{clavicle}'; this skeleton has {found}"
    )]
    ShortSpine {
        side: &'static str,
        clavicle: String,
        found: usize,
    },
}

fn side_name(side: Side) -> &'static str {
    match side {
        Side::Left => "left",
        Side::Right => "right",
    }
}

/// The names of the wrist point on `side`: ASF's forearm bone, then the BVH joints.
fn wrist_names(side: Side) -> Vec<String> {
    let (l, left) = match side {
        Side::Left => ("l", "Left"),
        Side::Right => ("r", "Right"),
    };
    vec![
        format!("{l}radius"),
        format!("{left}Hand"),
        format!("{left}Wrist"),
    ]
}

/// The arm of `side`: from the wrist the user picked ([`super::RoleJoints`]), else by name
/// ([`arm_by_name`]), else from the rest pose ([`arm_from_hierarchy`]); where none finds it,
/// the names' error.
pub fn arm(s: &Skeleton, side: Side) -> Result<ArmRoles, ArmRoleError> {
    let picked = match side {
        Side::Left => s.roles.left_wrist,
        Side::Right => s.roles.right_wrist,
    };
    if let Some(j) = usable(s, picked) {
        return from_wrist(s, side, j);
    }
    match arm_by_name(s, side) {
        Err(ArmRoleError::NoWrist { .. }) => arm_from_hierarchy(s, side),
        found => found,
    }
}

/// The arm of `side` from its wrist point named by a convention.
pub fn arm_by_name(s: &Skeleton, side: Side) -> Result<ArmRoles, ArmRoleError> {
    let names = wrist_names(side);
    let radius = find(s, &names).ok_or_else(|| ArmRoleError::NoWrist {
        side: side_name(side),
        names,
    })?;
    from_wrist(s, side, radius)
}

/// The chain above and below the wrist point `radius` (the forearm's end).
fn from_wrist(s: &Skeleton, side: Side, radius: usize) -> Result<ArmRoles, ArmRoleError> {
    let humerus = parent(s, radius);
    let clavicle = parent(s, humerus);
    let mut spine = [0; 3];
    let mut j = clavicle;
    let mut found = 0;
    for slot in spine.iter_mut().rev() {
        j = parent(s, j);
        if j == 0 {
            break;
        }
        *slot = j;
        found += 1;
    }
    if humerus == 0 || clavicle == 0 || found < 3 {
        return Err(ArmRoleError::ShortSpine {
            side: side_name(side),
            clavicle: if clavicle == 0 {
                "(none)".into()
            } else {
                s.bones[clavicle - 1].name.clone()
            },
            found,
        });
    }
    let wrist = in_line_child(s, radius);
    Ok(ArmRoles {
        spine,
        clavicle,
        humerus,
        radius,
        wrist,
        hand: wrist.and_then(|w| in_line_child(s, w)),
    })
}

/// The arm of `side` from the rest pose alone (see the module's note).
pub fn arm_from_hierarchy(s: &Skeleton, side: Side) -> Result<ArmRoles, ArmRoleError> {
    let no_wrist = || ArmRoleError::NoWrist {
        side: side_name(side),
        names: wrist_names(side),
    };
    let rest = rest_positions(s);
    // Left is up × forward; forward from the feet where the legs are found, else +z.
    let left = match legs(s) {
        Ok([l, r]) => (rest[l.femur] - rest[r.femur]) * DVec3::new(1.0, 0.0, 1.0),
        Err(_) => DVec3::X,
    }
    .try_normalize()
    .unwrap_or(DVec3::X);
    let toward = match side {
        Side::Left => left,
        Side::Right => -left,
    };
    let has_child = |j: usize| s.bones.iter().any(|b| b.parent == j);
    let tip = (1..s.joint_count())
        .filter(|&j| !has_child(j))
        .max_by(|&a, &b| {
            (rest[a] - rest[0])
                .dot(toward)
                .total_cmp(&(rest[b] - rest[0]).dot(toward))
        })
        .filter(|&j| (rest[j] - rest[0]).dot(toward) > 0.0)
        .ok_or_else(no_wrist)?;
    // Its chain from the root; the two consecutive bones longest together end at the wrist.
    let mut chain = vec![tip];
    let mut j = tip;
    while parent(s, j) != 0 {
        j = parent(s, j);
        chain.push(j);
    }
    chain.reverse();
    let length = |j: usize| s.bones[j - 1].length;
    let radius = chain
        .windows(2)
        .max_by(|a, b| (length(a[0]) + length(a[1])).total_cmp(&(length(b[0]) + length(b[1]))))
        .map(|w| w[1])
        .ok_or_else(no_wrist)?;
    from_wrist(s, side, radius)
}

/// The bones that turn the head, root side first (see the module's note), or `None` where
/// neither a pick nor the names show a head.
pub fn head(s: &Skeleton) -> Option<Vec<usize>> {
    if let Some(top) = usable(s, s.roles.head_top) {
        return Some(head_from_top(s, top));
    }
    // ASF names the head's bone `head` (its end is the top); BVH names the joint `Head`, and
    // the top is the end of the most upright bone leaving it.
    let head = find(s, &["head".to_string()])?;
    let top = (0..s.bones.len())
        .filter(|&b| s.bones[b].parent == head)
        .max_by(|&a, &b| s.bones[a].direction.y.total_cmp(&s.bones[b].direction.y))
        .map_or(head, |b| b + 1);
    Some(head_from_top(s, top))
}

/// The bones from the spine's top to the head's top `top` that turn the head: up from `top`
/// until a bone of the arms' spine (or one sharing its rotation: a BVH neck bone that carries
/// the thorax's joint), at most three where the skeleton has no arms to say where the spine
/// ends.
fn head_from_top(s: &Skeleton, top: usize) -> Vec<usize> {
    let group = |j: usize| s.bones[j - 1].twin_of.map_or(j, |t| t + 1);
    let spine: Vec<usize> = [Side::Left, Side::Right]
        .into_iter()
        .filter_map(|side| arm(s, side).ok())
        .flat_map(|a| a.spine.map(group))
        .collect();
    let cap = if spine.is_empty() { 3 } else { usize::MAX };
    let mut turning = Vec::new();
    let mut j = top;
    while j != 0 && turning.len() < cap && !spine.contains(&group(j)) {
        turning.push(j);
        j = parent(s, j);
    }
    turning.reverse();
    turning
}
