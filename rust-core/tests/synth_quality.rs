//! Quality of the synthesized clip library, measured on the motion itself through the
//! crate's own forward kinematics: planted feet do not slide, feet stay above the floor,
//! angles stay inside the ASF limits, there are no pops, and each clip goes where its name
//! says. Each checker is also run on a deliberately corrupted copy, which it must reject.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

use std::sync::OnceLock;
use walkreach::synth::{default_library, SynthLibrary};
use walkreach::{fk, parse_amc, parse_asf, write_amc, write_asf, Motion, Poses, Skeleton};

fn lib() -> &'static SynthLibrary {
    static LIB: OnceLock<SynthLibrary> = OnceLock::new();
    LIB.get_or_init(default_library)
}

fn clip(name: &str) -> &'static Motion {
    &lib()
        .clips
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no clip {name}"))
        .motion
}

fn poses(m: &Motion) -> Poses {
    fk::motion_poses(&lib().skeleton, m)
}

const WALKS: &[&str] = &[
    "walk_slow",
    "walk_normal",
    "walk_fast",
    "veer_left",
    "veer_right",
    "turn_left_90",
    "turn_right_90",
];

// ---------------------------------------------------------------- thresholds

/// A contact point within this height of its lowest is on the floor (stance).
const CONTACT_BAND: f64 = 0.01;
/// Largest horizontal travel of a contact point over one stance.
const MAX_SLIDE: f64 = 0.02;
/// Lowest any foot joint may go (the floor is y = 0).
const FLOOR: f64 = -0.01;
/// A joint's acceleration may not exceed this multiple of the clip's 99th percentile
/// (over all joints and frames): smooth motion peaks within a small multiple of its high
/// percentiles (these clips: 1.4–2×), a pop is far outside them.
const ACCEL_RATIO: f64 = 8.0;
/// Absolute ceiling on |p[t+1] − 2p[t] + p[t−1]| at 120 fps: 6 mm/frame² = 86 m/s² ≈ 9 g.
/// From principle: a swing foot starts and ends a stride at rest, so it must accelerate at
/// least 4·stride/T² (bang-bang) and a smooth profile about 5.8·stride/T² (minimum jerk);
/// at 1.7 m/s (1.6 m stride in a 0.41 s swing) that is 2.6 and 3.8 mm/frame², so 3 mm is
/// out of reach for a brisk walk. 6 mm leaves room for that and still rejects any pop of a
/// centimetre or more (a 1 cm jump alone is 10 mm/frame²).
const MAX_ACCEL: f64 = 0.006;

// ---------------------------------------------------------------- checkers

fn foot_joints(s: &Skeleton) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for side in ["l", "r"] {
        for (what, bone) in [("ankle", "tibia"), ("ball", "foot"), ("toe tip", "toes")] {
            out.push((
                format!("{side} {what}"),
                s.joint_index(&format!("{side}{bone}")).unwrap(),
            ));
        }
    }
    out
}

/// Maximal runs of frames where `ys` stays within `band` of its minimum.
fn contact_runs(ys: &[f64], band: f64) -> Vec<std::ops::Range<usize>> {
    let floor = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let mut runs = Vec::new();
    let mut start = None;
    for (f, &y) in ys.iter().enumerate() {
        match (y <= floor + band, start) {
            (true, None) => start = Some(f),
            (false, Some(s)) => {
                runs.push(s..f);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push(s..ys.len());
    }
    runs
}

#[derive(Debug)]
struct Slide {
    max: f64,
    /// Runs of at least 0.2 s of each foot's ball (left, right).
    stances: [usize; 2],
}

/// Every stance run of each foot's ball and toe tip: horizontal extent below MAX_SLIDE.
fn check_slide(s: &Skeleton, p: &Poses) -> Result<Slide, String> {
    let mut max = 0.0f64;
    let mut stances = [0; 2];
    for (k, side) in ["l", "r"].iter().enumerate() {
        for bone in ["foot", "toes"] {
            let j = s.joint_index(&format!("{side}{bone}")).unwrap();
            let pts: Vec<[f64; 3]> = (0..p.frames)
                .map(|f| {
                    let v = p.position(f, j).as_dvec3();
                    [v.x, v.y, v.z]
                })
                .collect();
            let ys: Vec<f64> = pts.iter().map(|v| v[1]).collect();
            for run in contact_runs(&ys, CONTACT_BAND) {
                let mut extent = 0.0f64;
                for a in run.clone() {
                    for b in a + 1..run.end {
                        let (dx, dz) = (pts[a][0] - pts[b][0], pts[a][2] - pts[b][2]);
                        extent = extent.max((dx * dx + dz * dz).sqrt());
                    }
                }
                if extent >= MAX_SLIDE {
                    return Err(format!(
                        "{side}{bone} slides {:.1} mm over frames {run:?}",
                        extent * 1000.0
                    ));
                }
                max = max.max(extent);
                if bone == "foot" && run.len() as f64 >= 0.2 * p.fps {
                    stances[k] += 1;
                }
            }
        }
    }
    Ok(Slide { max, stances })
}

/// Lowest foot joint over the clip; below FLOOR is an error.
fn check_floor(s: &Skeleton, p: &Poses) -> Result<f64, String> {
    let mut low = f64::INFINITY;
    for (name, j) in foot_joints(s) {
        for f in 0..p.frames {
            let y = p.position(f, j).y as f64;
            if y < FLOOR {
                return Err(format!("{name} at {:.1} mm in frame {f}", y * 1000.0));
            }
            low = low.min(y);
        }
    }
    Ok(low)
}

/// Every dof value inside its ASF limits.
fn check_limits(s: &Skeleton, m: &Motion) -> Result<(), String> {
    let offsets = s.channel_offsets();
    for f in 0..m.frames {
        let row = m.frame(f);
        for (b, bone) in s.bones.iter().enumerate() {
            for (k, (&(lo, hi), ch)) in bone.limits.iter().zip(&bone.dofs).enumerate() {
                let v = row[offsets[b] + k];
                if !(lo - 1e-9..=hi + 1e-9).contains(&v) {
                    return Err(format!(
                        "{} {} = {:.2}° outside ({:.1}, {:.1}) in frame {f}",
                        bone.name,
                        ch.name(),
                        v.to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees()
                    ));
                }
            }
        }
    }
    Ok(())
}

#[derive(Debug)]
struct Accel {
    max: f64,
    p99: f64,
}

/// Per joint and frame, |p[t+1] − 2p[t] + p[t−1]|: the maximum within ACCEL_RATIO × the
/// clip's 99th percentile and below MAX_ACCEL.
fn check_accel(s: &Skeleton, p: &Poses) -> Result<Accel, String> {
    let names = s.joint_names();
    let mut all = Vec::with_capacity(p.frames * p.joints);
    let mut worst = (0.0f64, 0, 0);
    for f in 1..p.frames.saturating_sub(1) {
        for j in 0..p.joints {
            let a = (p.position(f + 1, j).as_dvec3() - 2.0 * p.position(f, j).as_dvec3()
                + p.position(f - 1, j).as_dvec3())
            .length();
            all.push(a);
            if a > worst.0 {
                worst = (a, j, f);
            }
        }
    }
    all.sort_by(|a, b| a.total_cmp(b));
    let p99 = all[(all.len() as f64 * 0.99) as usize];
    let (max, j, f) = worst;
    if max > ACCEL_RATIO * p99 {
        return Err(format!(
            "{} jumps {:.3} mm/frame² in frame {f}, {:.1}× the 99th percentile {:.4}",
            names[j],
            max * 1e3,
            max / p99,
            p99 * 1e3
        ));
    }
    if max > MAX_ACCEL {
        return Err(format!(
            "{} accelerates {:.3} mm/frame² in frame {f}",
            names[j],
            max * 1e3
        ));
    }
    Ok(Accel { max, p99 })
}

fn root_xz(m: &Motion, f: usize) -> (f64, f64) {
    (m.frame(f)[0], m.frame(f)[2])
}

fn heading_between(m: &Motion, a: usize, b: usize) -> f64 {
    let (x0, z0) = root_xz(m, a);
    let (x1, z1) = root_xz(m, b);
    (x1 - x0).atan2(z1 - z0)
}

fn speed_between(m: &Motion, a: usize, b: usize) -> f64 {
    let (x0, z0) = root_xz(m, a);
    let (x1, z1) = root_xz(m, b);
    ((x1 - x0).powi(2) + (z1 - z0).powi(2)).sqrt() / ((b - a) as f64 / m.fps)
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

// ---------------------------------------------------------------- tests

#[test]
fn library_is_deterministic_and_round_trips() {
    let again = default_library();
    let lib = lib();
    assert_eq!(again.skeleton, lib.skeleton);
    assert_eq!(again.clips.len(), lib.clips.len());
    for (a, b) in again.clips.iter().zip(&lib.clips) {
        assert_eq!((&a.name, &a.description), (&b.name, &b.description));
        assert_eq!(
            (a.motion.frames, a.motion.channels, a.motion.fps),
            (b.motion.frames, b.motion.channels, b.motion.fps)
        );
        assert!(
            a.motion
                .values
                .iter()
                .zip(&b.motion.values)
                .all(|(x, y)| x.to_bits() == y.to_bits()),
            "{} differs between runs",
            a.name
        );
    }
    let s = &lib.skeleton;
    assert_eq!((s.name.as_str(), s.file.as_str()), ("walker", "walker.asf"));
    assert_eq!(&parse_asf(&s.file, &write_asf(s)).unwrap(), s);
    let total: f64 = lib.clips.iter().map(|c| c.motion.duration()).sum();
    assert!(total >= 40.0, "{total} s of motion");
    for c in &lib.clips {
        let m = &c.motion;
        assert_eq!(
            (m.fps, m.name.as_str(), m.file.clone()),
            (120.0, c.name.as_str(), format!("{}.amc", c.name))
        );
        let back = parse_amc(&m.file, &write_amc(s, m), s, m.fps).unwrap();
        assert_eq!((back.frames, back.channels), (m.frames, m.channels));
        let worst = back
            .values
            .iter()
            .zip(&m.values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-5, "{}: AMC round trip off by {worst}", c.name);
    }
}

#[test]
fn planted_feet_do_not_slide() {
    for c in &lib().clips {
        let p = poses(&c.motion);
        let slide = check_slide(&lib().skeleton, &p).unwrap_or_else(|e| panic!("{}: {e}", c.name));
        if WALKS.contains(&c.name.as_str()) {
            // One stance per foot per stride (≤ 1.5 s at walking speeds): the check above
            // saw real stance phases, not none.
            let want = (c.motion.duration() / 1.5).floor() as usize;
            assert!(
                slide.stances.iter().all(|&n| n >= want),
                "{}: stances {:?}, want ≥ {want}",
                c.name,
                slide.stances
            );
        }
    }
}

#[test]
fn feet_stay_above_the_floor() {
    for c in &lib().clips {
        check_floor(&lib().skeleton, &poses(&c.motion))
            .unwrap_or_else(|e| panic!("{}: {e}", c.name));
    }
}

#[test]
fn angles_stay_inside_the_limits() {
    for c in &lib().clips {
        check_limits(&lib().skeleton, &c.motion).unwrap_or_else(|e| panic!("{}: {e}", c.name));
    }
}

#[test]
fn no_pops() {
    for c in &lib().clips {
        check_accel(&lib().skeleton, &poses(&c.motion))
            .unwrap_or_else(|e| panic!("{}: {e}", c.name));
    }
}

#[test]
fn clips_go_where_their_names_say() {
    let fps = 120.0;
    let sec = |s: f64| (s * fps) as usize;
    for (name, target) in [("walk_slow", 0.9), ("walk_normal", 1.3), ("walk_fast", 1.7)] {
        let m = clip(name);
        let v = speed_between(m, 0, m.frames - 1);
        assert!(
            (v - target).abs() < 0.05 * target,
            "{name}: {v:.3} m/s, want {target}"
        );
        let turn = wrap(
            heading_between(m, m.frames - 1 - sec(1.0), m.frames - 1)
                - heading_between(m, 0, sec(1.0)),
        );
        assert!(
            turn.abs() < 3f64.to_radians(),
            "{name} turns {:.1}°",
            turn.to_degrees()
        );
    }
    for (name, target) in [
        ("veer_left", 60.0f64),
        ("veer_right", -60.0),
        ("turn_left_90", 90.0),
        ("turn_right_90", -90.0),
    ] {
        let m = clip(name);
        let turn = wrap(
            heading_between(m, m.frames - 1 - sec(1.0), m.frames - 1)
                - heading_between(m, 0, sec(1.0)),
        )
        .to_degrees();
        let tol = if target.abs() < 50.0 { 5.0 } else { 10.0 };
        assert!(
            (turn - target).abs() < tol,
            "{name}: heading changes {turn:.1}°, want {target}°"
        );
        let v = speed_between(m, 0, sec(1.0));
        assert!((1.1..1.5).contains(&v), "{name} walks at {v:.2} m/s");
    }
    let idle = clip("idle");
    let (x0, z0) = root_xz(idle, 0);
    for f in 0..idle.frames {
        let (x, z) = root_xz(idle, f);
        assert!(
            ((x - x0).powi(2) + (z - z0).powi(2)).sqrt() < 0.10,
            "idle wanders at frame {f}"
        );
    }
    let start = clip("start");
    assert!(
        speed_between(start, 0, sec(1.0)) < 0.02,
        "start begins still"
    );
    let v = speed_between(start, start.frames - 1 - sec(1.0), start.frames - 1);
    assert!((1.15..1.45).contains(&v), "start ends at {v:.2} m/s");
    let stop = clip("stop");
    let v = speed_between(stop, 0, sec(1.0));
    assert!((1.15..1.45).contains(&v), "stop begins at {v:.2} m/s");
    assert!(
        speed_between(stop, stop.frames - 1 - sec(1.0), stop.frames - 1) < 0.02,
        "stop ends still"
    );
}

#[test]
fn checkers_reject_corrupted_motion() {
    let s = &lib().skeleton;
    let m = clip("walk_normal");
    let corrupt = |edit: &dyn Fn(&mut Motion)| {
        let mut c = m.clone();
        edit(&mut c);
        c
    };
    let ch = m.channels;
    // A root pop in one frame, and a jump that stays: 2 cm, and even 1 cm.
    for size in [0.02, 0.01] {
        let pop = corrupt(&|c| c.values[300 * ch] += size);
        assert!(
            check_accel(s, &poses(&pop)).is_err(),
            "a one-frame {size} m pop passes"
        );
        let jump = corrupt(&|c| (300..c.frames).for_each(|f| c.values[f * ch] += size));
        assert!(
            check_accel(s, &poses(&jump)).is_err(),
            "a {size} m jump passes"
        );
    }
    // The body drifting 4 cm sideways over 0.4 s drags the planted foot with it.
    let drift = corrupt(&|c| {
        (0..c.frames)
            .for_each(|f| c.values[f * ch] += 0.04 * ((f as f64 - 300.0) / 48.0).clamp(0.0, 1.0))
    });
    assert!(
        check_slide(s, &poses(&drift)).is_err(),
        "a sliding foot passes"
    );
    // Sinking 4 cm.
    let sunk = corrupt(&|c| (0..c.frames).for_each(|f| c.values[f * ch + 1] -= 0.04));
    assert!(
        check_floor(s, &poses(&sunk)).is_err(),
        "feet under the floor pass"
    );
    // A knee bent backward beyond its limit in one frame.
    let knee = s.channel_offsets()[s.bone_index("ltibia").unwrap()];
    let bent = corrupt(&|c| c.values[200 * ch + knee] = (-20f64).to_radians());
    assert!(
        check_limits(s, &bent).is_err(),
        "an out-of-limits knee passes"
    );
    // And the originals pass.
    let p = poses(m);
    assert!(
        check_accel(s, &p).is_ok()
            && check_slide(s, &p).is_ok()
            && check_floor(s, &p).is_ok()
            && check_limits(s, m).is_ok()
    );
}

/// Prints the measured values (run with `--nocapture`).
#[test]
fn report() {
    let t0 = std::time::Instant::now();
    let _ = default_library();
    eprintln!(
        "default_library() took {:.0} ms",
        t0.elapsed().as_secs_f64() * 1e3
    );
    let s = &lib().skeleton;
    eprintln!(
        "{:<14} {:>6} {:>9} {:>10} {:>12} {:>9} {:>6} {:>8}",
        "clip", "secs", "slide mm", "min foot", "max acc mm", "p99 mm", "ratio", "stances"
    );
    for c in &lib().clips {
        let p = poses(&c.motion);
        let slide = check_slide(s, &p);
        let floor = check_floor(s, &p);
        let acc = check_accel(s, &p);
        let fmt = |r: Result<String, String>| r.unwrap_or_else(|e| format!("FAIL {e}"));
        eprintln!(
            "{:<14} {:>6.2} {:>9} {:>10} {:>12} {:>9} {:>6} {:>8}",
            c.name,
            c.motion.duration(),
            fmt(slide
                .as_ref()
                .map(|s| format!("{:.2}", s.max * 1e3))
                .map_err(|e| e.clone())),
            fmt(floor.map(|y| format!("{:.1} mm", y * 1e3))),
            fmt(acc
                .as_ref()
                .map(|a| format!("{:.3}", a.max * 1e3))
                .map_err(|e| e.clone())),
            acc.as_ref()
                .map(|a| format!("{:.3}", a.p99 * 1e3))
                .unwrap_or_default(),
            acc.as_ref()
                .map(|a| format!("{:.1}", a.max / a.p99))
                .unwrap_or_default(),
            slide
                .map(|s| format!("{:?}", s.stances))
                .unwrap_or_default(),
        );
        if let Err(e) = check_limits(s, &c.motion) {
            eprintln!("    limits: {e}");
        }
    }
    for c in &lib().clips {
        let m = &c.motion;
        let sec = (m.fps) as usize;
        let turn =
            wrap(heading_between(m, m.frames - 1 - sec, m.frames - 1) - heading_between(m, 0, sec));
        eprintln!(
            "{:<14} speed first s {:.2} m/s, last s {:.2} m/s, overall {:.2} m/s, heading change {:+.1}°",
            c.name,
            speed_between(m, 0, sec),
            speed_between(m, m.frames - 1 - sec, m.frames - 1),
            speed_between(m, 0, m.frames - 1),
            turn.to_degrees()
        );
    }
}
