//! Toe clearance at toe-off in the synthesized clip library (issue 11, part 5).
//!
//! In normal gait the toe comes closest to the floor at mid swing, 1–2 cm up (1.3 cm in
//! Winter 1991, *The Biomechanics and Motor Control of Human Gait*; 1.9 ± 0.5 cm at 51 % of
//! swing in Moosabhoy & Gard 2006), when the foot passes the stance leg at its fastest; right
//! after toe-off it rises clear of the floor. A toe tip that skims the floor just after
//! toe-off while the foot accelerates forward reads as a drag, and the weighted contact speed
//! of `quality` counts it as skating: the brisk walk's toe tips did, 2.0 cm up for 0.1 s at up
//! to 6.9 m/s. Every toe-off of the library must clear [`CLEARANCE_M`] within [`WITHIN_S`].
//!
//! Measured on the motion itself at the clip's 120 fps: toe-off is the end of a foot's plant
//! (`quality::plants`, not cut by the clip's end); the toe tip (the `ltoes`/`rtoes` end point)
//! height is taken above the clip's lowest toe-tip height.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

use std::sync::OnceLock;
use walkreach::quality::{self, FootPoints, PlantParams};
use walkreach::synth::{default_library, SynthLibrary};
use walkreach::{fk, Poses};

/// The toe tip must clear the floor by this much …
const CLEARANCE_M: f64 = 0.03;
/// … within this long of toe-off.
const WITHIN_S: f64 = 0.05;
/// A toe tip below this height moving faster than [`FAST_M_S`] drags.
const DRAG_HEIGHT_M: f64 = 0.02;
const FAST_M_S: f64 = 0.5;

fn lib() -> &'static SynthLibrary {
    static LIB: OnceLock<SynthLibrary> = OnceLock::new();
    LIB.get_or_init(default_library)
}

/// One toe-off of one foot.
#[derive(Debug, Clone, Copy)]
struct ToeOff {
    left: bool,
    /// The plant's end (the first frame off the floor), in frames.
    frame: usize,
    /// The highest the toe tip gets within [`WITHIN_S`] of toe-off (m above the lowest).
    clearance: f64,
    /// The lowest the toe tip gets after its first rise until the foot's next plant (m above
    /// the lowest): the swing's minimum clearance.
    swing_min: f64,
    /// How long, from [`DRAG_BEFORE_S`] before toe-off to [`DRAG_AFTER_S`] after it, the toe
    /// tip is below [`DRAG_HEIGHT_M`] and moving faster than [`FAST_M_S`] (s).
    drag_s: f64,
    /// The toe tip's fastest horizontal speed while it drags (m/s).
    drag_speed: f64,
}

/// The span around toe-off in which a dragging toe tip is looked for (s).
const DRAG_BEFORE_S: f64 = 0.1;
const DRAG_AFTER_S: f64 = 0.25;

fn toe_height(p: &Poses, f: usize, j: usize, floor: f64) -> f64 {
    p.position(f, j).y as f64 - floor
}

/// The toe tip's horizontal speed over frames f → f + 1 (the last frame: from the one before).
fn toe_speed(p: &Poses, f: usize, j: usize) -> f64 {
    let (a, b) = if f + 1 < p.frames {
        (f, f + 1)
    } else {
        (f - 1, f)
    };
    let (u, v) = (p.position(a, j), p.position(b, j));
    ((v.x - u.x) as f64).hypot((v.z - u.z) as f64) * p.fps
}

/// Every toe-off of a clip's poses, with the toe tip's clearance and drag around it.
fn toe_offs(s: &walkreach::Skeleton, p: &Poses) -> Vec<ToeOff> {
    let feet = FootPoints::of(s).unwrap();
    let plants = quality::plants(p, &feet, &PlantParams::default());
    let toes = [
        s.joint_index("ltoes").unwrap(),
        s.joint_index("rtoes").unwrap(),
    ];
    let floor = (0..p.frames)
        .flat_map(|f| toes.iter().map(move |&j| p.position(f, j).y as f64))
        .fold(f64::INFINITY, f64::min);
    let frames = |secs: f64| (secs * p.fps).round() as usize;
    let window = frames(WITHIN_S);
    let mut out = Vec::new();
    for (left, runs, j) in [
        (true, &plants.left, toes[0]),
        (false, &plants.right, toes[1]),
    ] {
        for (k, r) in runs.iter().enumerate().filter(|(_, r)| r.end < p.frames) {
            let off = r.end;
            let last = (off + window).min(p.frames - 1);
            let h = |f: usize| toe_height(p, f, j, floor);
            let clearance = (off..=last).map(h).fold(f64::NEG_INFINITY, f64::max);
            // The swing's lowest, after the toe tip's first rise and before the next plant.
            let next = runs.get(k + 1).map_or(p.frames, |n| n.start);
            let mut peak = off;
            while peak + 1 < next && h(peak + 1) >= h(peak) {
                peak += 1;
            }
            let swing_min = (peak..next.max(peak + 1))
                .map(h)
                .fold(f64::INFINITY, f64::min);
            let span = off.saturating_sub(frames(DRAG_BEFORE_S)).max(r.start)
                ..(off + frames(DRAG_AFTER_S)).min(p.frames);
            let drags: Vec<usize> = span
                .filter(|&f| h(f) < DRAG_HEIGHT_M && toe_speed(p, f, j) > FAST_M_S)
                .collect();
            out.push(ToeOff {
                left,
                frame: off,
                clearance,
                swing_min,
                drag_s: drags.len() as f64 / p.fps,
                drag_speed: drags
                    .iter()
                    .map(|&f| toe_speed(p, f, j))
                    .fold(0.0, f64::max),
            });
        }
    }
    out
}

#[test]
fn the_toe_tip_clears_the_floor_right_after_toe_off() {
    let s = &lib().skeleton;
    let mut failures = Vec::new();
    let mut walking = 0;
    for c in &lib().clips {
        let p = fk::motion_poses(s, &c.motion);
        let offs = toe_offs(s, &p);
        if c.name != "idle" {
            walking += 1;
            assert!(!offs.is_empty(), "{}: no toe-off found", c.name);
        }
        for t in offs {
            if t.clearance < CLEARANCE_M {
                failures.push(format!(
                    "{} {} toe-off at frame {}: toe tip {:.1} cm up within {WITHIN_S} s \
                     (drags {:.3} s at up to {:.1} m/s)",
                    c.name,
                    if t.left { "left" } else { "right" },
                    t.frame,
                    t.clearance * 100.0,
                    t.drag_s,
                    t.drag_speed
                ));
            }
        }
    }
    assert_eq!(walking, 9, "the library's walking clips");
    assert!(
        failures.is_empty(),
        "the toe tip must clear {} cm within {WITHIN_S} s of every toe-off:\n{}",
        CLEARANCE_M * 100.0,
        failures.join("\n")
    );
}

/// Prints each clip's toe-offs (run with `--nocapture`).
#[test]
fn report() {
    let s = &lib().skeleton;
    eprintln!(
        "{:<14} {:>8} {:>20} {:>16} {:>12} {:>14}",
        "clip", "toe-offs", "clears in 0.05 s, cm", "swing min, cm", "drag s", "drag m/s"
    );
    for c in &lib().clips {
        let p = fk::motion_poses(s, &c.motion);
        let offs = toe_offs(s, &p);
        let range = |f: &dyn Fn(&ToeOff) -> f64, scale: f64| {
            let (lo, hi) = offs
                .iter()
                .map(f)
                .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
            if offs.is_empty() {
                "-".to_string()
            } else {
                format!("{:.2}–{:.2}", lo * scale, hi * scale)
            }
        };
        eprintln!(
            "{:<14} {:>8} {:>20} {:>16} {:>12} {:>14}",
            c.name,
            offs.len(),
            range(&|t| t.clearance, 100.0),
            range(&|t| t.swing_min, 100.0),
            range(&|t| t.drag_s, 1.0),
            range(&|t| t.drag_speed, 1.0),
        );
    }
}
