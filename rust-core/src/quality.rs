//! Measures of motion quality on world poses: how much the feet skate.
//!
//! **Weighted contact speed** (the foot-skating measure of Zhang, Starke, Komura & Saito 2018,
//! "Mode-adaptive neural networks for quadruped motion control"): over every frame and each of
//! the four foot joints (the end points of each foot's `foot` and `toes` bones), the joint's
//! horizontal speed v weighted by 2 − 2^(h/H) where its height h above the motion's lowest
//! foot height is under H = [`CONTACT_HEIGHT_M`], and 0 where it is higher: a joint on the
//! floor counts fully, one lifting off less and less. The measure is the mean over frames and
//! joints, in cm/s.
//!
//! **Sliding frames**: the share of frames in which some foot joint within [`SLIDE_HEIGHT_M`]
//! of that lowest height moves faster than [`SLIDE_SPEED_M_S`].
//!
//! A frame's speed is the step to the next frame times the frame rate, so a motion of n frames
//! has n − 1 measured frames.

use crate::fk::Poses;
use crate::skeleton::Skeleton;
use thiserror::Error;

/// Height band of the weighted contact speed (m): H.
pub const CONTACT_HEIGHT_M: f64 = 0.025;
/// A foot joint this close to the lowest foot height is on the floor (m).
pub const SLIDE_HEIGHT_M: f64 = 0.01;
/// A foot joint on the floor moving faster than this slides (m/s).
pub const SLIDE_SPEED_M_S: f64 = 0.10;

/// The bones whose end points are the foot joints: each foot's foot and toes.
pub const FOOT_BONES: [&str; 4] = ["lfoot", "ltoes", "rfoot", "rtoes"];

#[derive(Debug, Clone, PartialEq, Error)]
pub enum QualityError {
    #[error(
        "the skeleton has no bone named {bone}: foot skating is measured at the end points of \
         {}",
        FOOT_BONES.join(", ")
    )]
    NoFootBone { bone: &'static str },
}

/// The four foot joints of a skeleton (indices into [`Poses`] joints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FootJoints(pub [usize; 4]);

impl FootJoints {
    /// The end points of [`FOOT_BONES`] in `s`.
    pub fn of(s: &Skeleton) -> Result<FootJoints, QualityError> {
        let mut joints = [0; 4];
        for (j, bone) in joints.iter_mut().zip(FOOT_BONES) {
            *j = s
                .joint_index(bone)
                .ok_or(QualityError::NoFootBone { bone })?;
        }
        Ok(FootJoints(joints))
    }
}

/// How much a motion's feet skate (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Skate {
    /// Weighted contact speed, cm/s.
    pub contact_speed_cm_s: f64,
    /// Share of the measured frames in which a foot on the floor slides (0 … 1).
    pub sliding_share: f64,
    /// Frames measured (the motion's frames less one).
    pub frames: usize,
}

/// The foot-skating measures of `p` at its foot joints `feet`.
pub fn skate(p: &Poses, feet: &FootJoints) -> Skate {
    let n = p.frames;
    if n < 2 {
        return Skate {
            contact_speed_cm_s: 0.0,
            sliding_share: 0.0,
            frames: 0,
        };
    }
    let at = |f: usize, j: usize| p.positions[f * p.joints + j];
    let floor = (0..n)
        .flat_map(|f| feet.0.iter().map(move |&j| (f, j)))
        .map(|(f, j)| at(f, j).y as f64)
        .fold(f64::INFINITY, f64::min);
    let (mut weighted, mut sliding) = (0.0, 0usize);
    for f in 0..n - 1 {
        let mut slides = false;
        for &j in &feet.0 {
            let (a, b) = (at(f, j), at(f + 1, j));
            let h = a.y as f64 - floor;
            let v = ((b.x - a.x) as f64).hypot((b.z - a.z) as f64) * p.fps;
            if h < CONTACT_HEIGHT_M {
                weighted += v * (2.0 - (h / CONTACT_HEIGHT_M).exp2());
            }
            slides |= h < SLIDE_HEIGHT_M && v > SLIDE_SPEED_M_S;
        }
        sliding += slides as usize;
    }
    let measured = n - 1;
    Skate {
        contact_speed_cm_s: 100.0 * weighted / (measured * feet.0.len()) as f64,
        sliding_share: sliding as f64 / measured as f64,
        frames: measured,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    /// Poses of four joints (the feet) over `frames` frames at 30 fps, from `place(frame,
    /// joint)`.
    fn poses(frames: usize, place: impl Fn(usize, usize) -> Vec3) -> Poses {
        Poses {
            fps: 30.0,
            frames,
            joints: 4,
            positions: (0..frames)
                .flat_map(|f| (0..4).map(move |j| (f, j)))
                .map(|(f, j)| place(f, j))
                .collect(),
            rotations: vec![Quat::IDENTITY; frames * 4],
        }
    }

    const FEET: FootJoints = FootJoints([0, 1, 2, 3]);

    #[test]
    fn a_foot_sliding_on_the_floor_counts_its_whole_speed() {
        // Joint 0 slides at 0.3 m/s on the floor; the others stand 10 cm up, still.
        let p = poses(31, |f, j| {
            if j == 0 {
                Vec3::new(0.01 * f as f32, 0.0, 0.0)
            } else {
                Vec3::new(0.0, 0.1, 0.0)
            }
        });
        let s = skate(&p, &FEET);
        assert_eq!(s.frames, 30);
        // 30 cm/s on one joint of four.
        assert!((s.contact_speed_cm_s - 7.5).abs() < 1e-3, "{s:?}");
        assert_eq!(s.sliding_share, 1.0);
    }

    #[test]
    fn the_weight_falls_to_zero_at_the_contact_height() {
        // Joint 0 sits on the floor still (the lowest height); joint 1 moves at 1 m/s at a
        // height: weight 1 at 0, 2 − √2 at H/2, 0 from H up.
        for (h, w) in [
            (0.0, 1.0),
            (CONTACT_HEIGHT_M / 2.0, 2.0 - 2f64.sqrt()),
            (CONTACT_HEIGHT_M, 0.0),
            (0.1, 0.0),
        ] {
            let p = poses(11, |f, j| match j {
                1 => Vec3::new(f as f32 / 30.0, h as f32, 0.0),
                _ => Vec3::ZERO,
            });
            let s = skate(&p, &FEET);
            assert!(
                (s.contact_speed_cm_s - 100.0 * w / 4.0).abs() < 1e-3,
                "h {h}: {s:?}"
            );
            assert_eq!(s.sliding_share, if h < SLIDE_HEIGHT_M { 1.0 } else { 0.0 });
        }
    }

    #[test]
    fn heights_are_measured_from_the_lowest_foot_and_slow_feet_do_not_slide() {
        // The whole motion 1 m up (a raised floor): the same as on the floor. 5 cm/s is planted.
        let p = poses(21, |f, j| {
            Vec3::new(if j == 2 { 0.05 * f as f32 / 30.0 } else { 0.0 }, 1.0, 0.0)
        });
        let s = skate(&p, &FEET);
        assert!((s.contact_speed_cm_s - 5.0 / 4.0).abs() < 1e-3, "{s:?}");
        assert_eq!(s.sliding_share, 0.0);
        assert_eq!(skate(&poses(1, |_, _| Vec3::ZERO), &FEET).frames, 0);
    }
}
