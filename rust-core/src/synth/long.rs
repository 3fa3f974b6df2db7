//! Libraries of many minutes for scale tests and benchmarks (issue 12 §5): seeded sequences
//! of the default library's kinds of walking (straight at any pace, veers, sharp turns), each
//! clip with its own seed, speed, turn and length. Not shipped: `walkreach synth --minutes`
//! writes one on demand. Deterministic for a seed.

use super::clips::{straight, turning, ClipSpec};
use super::math::{deg, rng};
use super::{make_clip_at, rig, SynthLibrary};
use rand::Rng;

/// The rate long libraries are sampled at: the graph's working rate, so a drop of ten
/// minutes is about 18,000 frames and a few megabytes a minute rather than four times that.
pub const LONG_FPS: f64 = 30.0;

/// About `seconds` of walking in clips of 8 to 14 s (the last one shorter), made from `seed`.
pub fn long_library(seconds: f64, seed: u64) -> SynthLibrary {
    let rig = rig::Rig::new();
    let mut r = rng(seed);
    let mut clips = Vec::new();
    let mut left = seconds.max(0.0);
    let mut n = 0;
    while left >= 1.0 {
        let duration = r.random_range(8.0..14.0f64).min(left);
        let spec = long_spec(&mut r, n, duration);
        clips.push(make_clip_at(&rig, &spec, LONG_FPS).0);
        left -= duration;
        n += 1;
    }
    SynthLibrary {
        skeleton: rig.skeleton,
        clips,
    }
}

/// One clip: a straight walk (0.8–1.8 m/s), a veer (30–75° over 3–5 s) or a turn
/// (60–100° over 1–1.6 s), either way.
fn long_spec(r: &mut impl Rng, n: usize, duration: f64) -> ClipSpec {
    let seed = r.random::<u64>();
    let phase0 = r.random_range(0.0..1.0);
    let side = if r.random_bool(0.5) { 1.0 } else { -1.0 };
    let way = if side > 0.0 { "left" } else { "right" };
    let mut spec = match r.random_range(0..3) {
        0 => {
            let v = r.random_range(0.8..1.8f64);
            let name = format!("long_{n:03}_walk");
            let text = format!("Walking straight ahead at {v:.2} m/s.");
            straight(&name, &text, v, seed, phase0)
        }
        1 => {
            let angle = r.random_range(30.0..75.0f64);
            let len = r.random_range(3.0..5.0f64);
            let name = format!("long_{n:03}_veer_{way}");
            let text =
                format!("Walking while curving {angle:.0} degrees to the {way} over {len:.1} s.");
            let t0 = ((duration - len) / 2.0).max(0.5);
            turning(&name, &text, side * deg(angle), t0, len, 0.05, seed, phase0)
        }
        _ => {
            let angle = r.random_range(60.0..100.0f64);
            let len = r.random_range(1.0..1.6f64);
            let name = format!("long_{n:03}_turn_{way}");
            let text = format!("Walking, then turning {angle:.0} degrees to the {way} in {len:.1} s, then walking on.");
            let t0 = ((duration - len) / 2.0).max(0.5);
            turning(&name, &text, side * deg(angle), t0, len, 0.4, seed, phase0)
        }
    };
    spec.duration = duration;
    spec
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_libraries_are_as_long_as_asked_and_repeat() {
        let a = long_library(60.0, 3);
        let seconds: f64 = a.clips.iter().map(|c| c.motion.duration()).sum();
        assert!((seconds - 60.0).abs() < 1.0, "{seconds} s");
        assert!(a.clips.iter().all(|c| c.motion.fps == LONG_FPS));
        let b = long_library(60.0, 3);
        for (x, y) in a.clips.iter().zip(&b.clips) {
            assert_eq!(x.name, y.name);
            assert_eq!(x.motion.values, y.motion.values);
        }
        let c = long_library(60.0, 4);
        assert_ne!(a.clips[0].motion.values, c.clips[0].motion.values);
    }
}
