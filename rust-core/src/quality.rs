//! Measures of motion quality on world poses: how much the feet skate.
//!
//! **Weighted contact speed** (the foot-skating measure of Zhang, Starke, Komura & Saito 2018,
//! "Mode-adaptive neural networks for quadruped motion control"): over every frame and each of
//! the four foot joints (the end points of each foot's foot and toes bones, found by
//! [`crate::roles`]), the joint's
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
//!
//! **Foot plants** ([`plants`]; Kovar, Schreiner & Gleicher 2002 find them the same way, from
//! height and speed): a foot is planted while its heel (the ankle, the tibia's end), ball or
//! toe tip is on the floor and still. Each point's height is taken above its own lowest in the
//! motion. A point comes into contact below [`PlantParams::on_height_m`] and
//! [`PlantParams::on_speed_m_s`] and stays in contact until it rises above `off_height_m` or
//! moves faster than `off_speed_m_s` (hysteresis: no flicker at the thresholds). Runs of one
//! foot less than `merge_gap_s` apart are one plant (a foot that stirs mid-stance has not
//! stepped: a swing takes 0.3 s or more), and plants shorter than `min_s` are dropped.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §14.

use crate::fk::Poses;
use crate::num::Det;
use crate::roles::{self, RoleError};
use crate::skeleton::Skeleton;

/// Height band of the weighted contact speed (m): H.
pub const CONTACT_HEIGHT_M: f64 = 0.025;
/// A foot joint this close to the lowest foot height is on the floor (m).
pub const SLIDE_HEIGHT_M: f64 = 0.01;
/// A foot joint on the floor moving faster than this slides (m/s).
pub const SLIDE_SPEED_M_S: f64 = 0.10;

/// Why a skeleton's feet cannot be measured: a leg bone it lacks ([`crate::roles`]).
pub type QualityError = RoleError;

/// The four foot joints of a skeleton (indices into [`Poses`] joints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FootJoints(pub [usize; 4]);

impl FootJoints {
    /// The end points of each foot's foot and toes bones in `s` (left, then right).
    pub fn of(s: &Skeleton) -> Result<FootJoints, QualityError> {
        let [l, r] = roles::legs(s)?;
        Ok(FootJoints([l.foot, l.toes, r.foot, r.toes]))
    }
}

/// The points of each foot that can stand on the floor: heel (the ankle), ball, toe tip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FootPoints {
    pub left: [usize; 3],
    pub right: [usize; 3],
}

impl FootPoints {
    /// The end points of each leg's shank, foot and toes in `s` (ASF: `ltibia`, `lfoot`,
    /// `ltoes`; see [`crate::roles`]).
    pub fn of(s: &Skeleton) -> Result<FootPoints, QualityError> {
        let [l, r] = roles::legs(s)?;
        Ok(FootPoints {
            left: [l.tibia, l.foot, l.toes],
            right: [r.tibia, r.foot, r.toes],
        })
    }
}

/// Thresholds of plant detection (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    pub on_height_m: f64,
    pub off_height_m: f64,
    pub on_speed_m_s: f64,
    pub off_speed_m_s: f64,
    /// Runs of a foot's contact closer than this are one plant (s).
    pub merge_gap_s: f64,
    /// Shortest plant kept (s).
    pub min_s: f64,
}

impl Default for PlantParams {
    fn default() -> Self {
        PlantParams {
            on_height_m: 0.02,
            off_height_m: 0.035,
            on_speed_m_s: 0.2,
            off_speed_m_s: 0.45,
            merge_gap_s: 0.15,
            min_s: 0.1,
        }
    }
}

/// Each foot's plants: the runs of frames in which it stands on the floor, in frame order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Plants {
    pub left: Vec<std::ops::Range<usize>>,
    pub right: Vec<std::ops::Range<usize>>,
}

impl Plants {
    /// Keeps the plants (and the parts of them) within the first `frames` frames.
    pub fn truncate(&mut self, frames: usize) {
        for runs in [&mut self.left, &mut self.right] {
            runs.retain(|r| r.start < frames);
            for r in runs.iter_mut() {
                r.end = r.end.min(frames);
            }
        }
    }
}

/// The foot plants of `p` (see the module docs).
pub fn plants(p: &Poses, feet: &FootPoints, o: &PlantParams) -> Plants {
    Plants {
        left: foot_plants(p, &feet.left, o),
        right: foot_plants(p, &feet.right, o),
    }
}

/// Joint `j`'s height at frame `f` (m).
fn height(p: &Poses, f: usize, j: usize) -> f64 {
    p.positions[f * p.joints + j].y as f64
}

/// The lowest height any of `joints` reaches over the motion (m).
fn lowest(p: &Poses, joints: &[usize]) -> f64 {
    (0..p.frames)
        .flat_map(|f| joints.iter().map(move |&j| height(p, f, j)))
        .fold(f64::INFINITY, f64::min)
}

/// Joint `j`'s horizontal speed stepping from frame `a` to frame `b` (m/s).
fn floor_speed(p: &Poses, j: usize, a: usize, b: usize) -> f64 {
    let (u, v) = (p.positions[a * p.joints + j], p.positions[b * p.joints + j]);
    ((v.x - u.x) as f64).dhypot((v.z - u.z) as f64) * p.fps
}

fn foot_plants(p: &Poses, points: &[usize; 3], o: &PlantParams) -> Vec<std::ops::Range<usize>> {
    let n = p.frames;
    if n < 2 {
        return Vec::new();
    }
    // Each point's speed at frame f: the step to the next frame (the last frame: from the one
    // before).
    let speed = |f: usize, j: usize| {
        let (a, b) = if f + 1 < n { (f, f + 1) } else { (f - 1, f) };
        floor_speed(p, j, a, b)
    };
    let floors: Vec<f64> = points.iter().map(|&j| lowest(p, &[j])).collect();
    let mut contact = [false; 3];
    let mut planted = Vec::with_capacity(n);
    for f in 0..n {
        for (k, &j) in points.iter().enumerate() {
            let (h, v) = (height(p, f, j) - floors[k], speed(f, j));
            contact[k] = if contact[k] {
                h <= o.off_height_m && v <= o.off_speed_m_s
            } else {
                h < o.on_height_m && v < o.on_speed_m_s
            };
        }
        planted.push(contact.iter().any(|&c| c));
    }
    plant_runs(&planted, p.fps, o)
}

/// The runs of frames where `planted` holds, runs less than `merge_gap_s` apart merged and
/// those shorter than `min_s` dropped (see the module docs).
pub fn plant_runs(planted: &[bool], fps: f64, o: &PlantParams) -> Vec<std::ops::Range<usize>> {
    let n = planted.len();
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    let gap = (o.merge_gap_s * fps).round() as usize;
    let mut f = 0;
    while f < n {
        if !planted[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f < n && planted[f] {
            f += 1;
        }
        match runs.last_mut() {
            Some(last) if start - last.end < gap => last.end = f,
            _ => runs.push(start..f),
        }
    }
    let min_frames = ((o.min_s * fps).round() as usize).max(1);
    runs.retain(|r| r.len() >= min_frames);
    runs
}

/// Where a plant left its mark: the foot's heel (the ankle) and toe tip on the floor (x, z) at
/// the plant's middle frame, for drawing footprints.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Footprint {
    pub left: bool,
    /// The frames it stands: [start, end).
    #[cfg_attr(feature = "ts", ts(type = "{ start: number, end: number }"))]
    pub frames: std::ops::Range<usize>,
    pub heel: [f64; 2],
    pub toe: [f64; 2],
}

/// The footprints of `plants` found in `p`, left foot's first.
pub fn footprints(p: &Poses, feet: &FootPoints, plants: &Plants) -> Vec<Footprint> {
    let at = |f: usize, j: usize| {
        let v = p.positions[f * p.joints + j];
        [v.x as f64, v.z as f64]
    };
    [
        (true, &plants.left, &feet.left),
        (false, &plants.right, &feet.right),
    ]
    .into_iter()
    .flat_map(|(left, runs, points)| {
        runs.iter().map(move |r| {
            let mid = (r.start + r.end - 1) / 2;
            Footprint {
                left,
                frames: r.clone(),
                heel: at(mid, points[0]),
                toe: at(mid, points[2]),
            }
        })
    })
    .collect()
}

/// How much a motion's feet skate (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Skate {
    /// Weighted contact speed, cm/s.
    pub contact_speed_cm_s: f64,
    /// Share of the measured frames in which a foot on the floor slides (0 … 1).
    pub sliding_share: f64,
    /// Frames measured (the motion's frames less one).
    pub frames: usize,
}

/// Per frame of `p`, whether both feet are on the floor (double support): each has a point
/// (heel, i.e. the ankle; ball; toe tip) within [`DOUBLE_SUPPORT_HEIGHT_M`] of the lowest that
/// point reached over the [`FLOOR_WINDOW_S`] up to that frame. Each point its own floor: at
/// heel strike only the ankle is as low as it gets (the toes are up), at toe-off only the
/// toe tip; and per stretch of motion, as capture often has one foot's markers higher than
/// the other's, and a walk through a motion graph joins clips whose floors differ by
/// centimetres. (Only frames up to the frame: a frame's verdict does not change when the
/// motion is cut after it.)
pub fn double_support(p: &Poses, feet: &FootPoints) -> Vec<bool> {
    let w = (FLOOR_WINDOW_S * p.fps).round() as usize;
    let near_lowest = |j: usize| -> Vec<bool> {
        (0..p.frames)
            .map(|f| {
                let floor = (f.saturating_sub(w)..=f)
                    .map(|k| height(p, k, j))
                    .fold(f64::INFINITY, f64::min);
                height(p, f, j) - floor < DOUBLE_SUPPORT_HEIGHT_M
            })
            .collect()
    };
    let down = |side: &[usize; 3]| -> Vec<bool> {
        let points: Vec<Vec<bool>> = side.iter().map(|&j| near_lowest(j)).collect();
        (0..p.frames).map(|f| points.iter().any(|v| v[f])).collect()
    };
    let (l, r) = (down(&feet.left), down(&feet.right));
    l.iter().zip(&r).map(|(a, b)| *a && *b).collect()
}

/// How near its lowest a foot point is on the floor, for [`double_support`] (m). Double
/// support takes about a fifth of a normal walk's gait cycle, more when slower (Perry,
/// "Gait Analysis", ch. 1); at 1 cm the default library's walk_slow, walk_normal and
/// walk_fast measure 28, 20 and 16 % of their frames, CMU 16_11 … 16_16 33–36 %; at
/// 2.5 cm (the contact band of the skate measure) 50, 43, 41 and up to 72 %.
pub const DOUBLE_SUPPORT_HEIGHT_M: f64 = 0.01;

/// The stretch of motion up to a frame (s) whose lowest foot height is the floor for
/// [`double_support`]: longer than a stride, shorter than a clip.
pub const FLOOR_WINDOW_S: f64 = 1.0;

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
    let floor = lowest(p, &feet.0);
    let (mut weighted, mut sliding) = (0.0, 0usize);
    for f in 0..n - 1 {
        let mut slides = false;
        for &j in &feet.0 {
            let h = height(p, f, j) - floor;
            let v = floor_speed(p, j, f, f + 1);
            if h < CONTACT_HEIGHT_M {
                weighted += v * (2.0 - (h / CONTACT_HEIGHT_M).dexp2());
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

    /// One foot whose three points share a height track `ys` (m) and stand still; the other
    /// foot's points 1 m up, moving.
    fn one_foot(ys: &[f64]) -> Poses {
        poses(ys.len(), |f, j| match j {
            0 => Vec3::new(0.0, ys[f] as f32, 0.0),
            _ => Vec3::new(f as f32, 1.0, 0.0),
        })
    }

    const POINTS: FootPoints = FootPoints {
        left: [0, 0, 0],
        right: [1, 2, 3],
    };

    #[test]
    fn plants_have_hysteresis_and_a_least_length() {
        let o = PlantParams::default();
        // Down at 0 for 10 frames, then hovering at 2.5 cm (between the on and off heights)
        // for 10: still planted; then 5 cm up: lifted; then 2.5 cm again: not planted (it
        // did not come down below the on height).
        let mut ys = vec![0.0; 10];
        ys.extend([0.025; 10]);
        ys.extend([0.05; 5]);
        ys.extend([0.025; 10]);
        let p = plants(&one_foot(&ys), &POINTS, &o);
        assert_eq!(p.left, vec![0..20]);
        // The right foot moves at 30 m/s, 1 m up (above its own lowest by 0): never planted.
        assert!(p.right.is_empty());
        // Down for 2 frames only (under 0.1 s at 30 fps): dropped.
        let mut ys = vec![0.1; 10];
        ys.extend([0.0; 2]);
        ys.extend([0.1; 10]);
        assert!(plants(&one_foot(&ys), &POINTS, &o).left.is_empty());
        // Two runs 3 frames apart (0.1 s, under the merge gap): one plant; 10 frames apart: two.
        let one: Vec<std::ops::Range<usize>> = std::iter::once(0..13).collect();
        for (gap, want) in [(3usize, one), (10, vec![0..5, 15..20])] {
            let mut ys = vec![0.0; 5];
            ys.extend(vec![0.1; gap]);
            ys.extend([0.0; 5]);
            ys.extend([0.1; 5]);
            assert_eq!(plants(&one_foot(&ys), &POINTS, &o).left, want, "gap {gap}");
        }
        // A foot down but sliding at 0.3 m/s (above the on speed) is not planted.
        let p = poses(20, |f, j| match j {
            0 => Vec3::new(0.01 * f as f32, 0.0, 0.0),
            _ => Vec3::new(0.0, 1.0, 0.0),
        });
        assert!(plants(&p, &POINTS, &o).left.is_empty());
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
