//! The clips of the default library: each is a speed, turning and step-rate profile over
//! time, whether it begins or ends standing, and a seed for its variation.

use super::gait::stride_rate;
use super::math::{deg, smoothstep};

/// Frame rate of every clip (CMU's capture rate).
pub(crate) const FPS: f64 = 120.0;

/// Cruising speed of the normal walk, which start ends in, stop begins in, and the veers
/// and turns use, so the clips share their poses.
pub(crate) const NORMAL: f64 = 1.3;

type Profile = Box<dyn Fn(f64) -> f64>;

pub(crate) struct ClipSpec {
    pub name: String,
    pub description: String,
    pub duration: f64,
    pub seed: u64,
    pub heading0: f64,
    pub phase0: f64,
    pub speed: Profile,
    pub turn: Profile,
    /// Step rate before variation, cycles/s.
    pub rate: Profile,
    /// Relative cycle-to-cycle variation of the step rate (0 where timing is scripted).
    pub rate_jitter: f64,
    /// Gait amplitude: 1 walking, 0 standing.
    pub walk: Profile,
    /// Begins standing: heel-strike phase of the right foot's standing plant.
    pub start: Option<f64>,
    /// Ends standing: heel-strike phase of the closing step.
    pub stop: Option<f64>,
}

fn constant(v: f64) -> Profile {
    Box::new(move |_| v)
}

/// A smooth bump on [t0, t0 + len] (sin², zero slope at both ends) with the given integral.
fn bump(t0: f64, len: f64, integral: f64) -> Profile {
    let peak = 2.0 * integral / len;
    Box::new(move |t| {
        let u = (t - t0) / len;
        if (0.0..=1.0).contains(&u) {
            peak * (std::f64::consts::PI * u).sin().powi(2)
        } else {
            0.0
        }
    })
}

pub(crate) fn straight(
    name: &str,
    description: &str,
    speed: f64,
    seed: u64,
    phase0: f64,
) -> ClipSpec {
    ClipSpec {
        name: name.to_string(),
        description: description.to_string(),
        duration: 6.0,
        seed,
        heading0: 0.0,
        phase0,
        speed: constant(speed),
        turn: constant(0.0),
        rate: constant(stride_rate(speed)),
        rate_jitter: 0.02,
        walk: constant(1.0),
        start: None,
        stop: None,
    }
}

/// Walking at the normal speed while the heading changes by `angle` (positive: left) over
/// `len` seconds from `t0`, slowing by `slow` m/s through the turn. Headings are centred on
/// +z (from −angle/2 to +angle/2): the root's Euler order has its singularity at ±90° yaw.
#[allow(clippy::too_many_arguments)]
pub(crate) fn turning(
    name: &str,
    description: &str,
    angle: f64,
    t0: f64,
    len: f64,
    slow: f64,
    seed: u64,
    phase0: f64,
) -> ClipSpec {
    let speed = move |t: f64| {
        let u = ((t - (t0 - 0.4)) / (len + 0.8)).clamp(0.0, 1.0);
        NORMAL - slow * (std::f64::consts::PI * u).sin().powi(2)
    };
    ClipSpec {
        name: name.to_string(),
        description: description.to_string(),
        duration: 6.0,
        seed,
        heading0: -angle / 2.0,
        phase0,
        speed: Box::new(speed),
        turn: bump(t0, len, angle),
        rate: Box::new(move |t| stride_rate(speed(t))),
        rate_jitter: 0.02,
        walk: constant(1.0),
        start: None,
        stop: None,
    }
}

pub(crate) fn specs() -> Vec<ClipSpec> {
    let f = stride_rate(NORMAL);
    // start: stands 1.5 s, the step clock spins up over 0.35 s (right foot first), the body
    // accelerates to the normal walk over 1.7 s.
    let start = ClipSpec {
        name: "start".into(),
        description: "Stands still, then starts walking: the right foot steps first, and the walk speeds up to the normal pace (1.3 m/s) within about three steps.".into(),
        duration: 5.0,
        seed: 7,
        heading0: 0.0,
        phase0: -0.17,
        speed: Box::new(|t| NORMAL * smoothstep((t - 1.55) / 1.7)),
        turn: constant(0.0),
        rate: Box::new(move |t| f * smoothstep((t - 1.5) / 0.35)),
        rate_jitter: 0.0,
        walk: Box::new(|t| smoothstep((t - 1.6) / 0.8)),
        start: Some(-0.5),
        stop: None,
    };
    // stop: walks at the normal pace; the left foot's heel strike at phase 3 is the closing
    // step (beside the right foot); the body slows over the last two steps and stands.
    let closing = 3.0;
    let t_close = closing / f;
    let t_slow = (closing - 1.25) / f;
    let stop = ClipSpec {
        name: "stop".into(),
        description: "Walking at the normal pace (1.3 m/s), slows over two steps and comes to a stop with the feet side by side, then stands.".into(),
        duration: 6.0,
        seed: 8,
        heading0: 0.0,
        phase0: 0.0,
        speed: Box::new(move |t| NORMAL * (1.0 - smoothstep((t - t_slow) / (t_close + 0.35 - t_slow)))),
        turn: constant(0.0),
        rate: Box::new(move |t| f * (1.0 - smoothstep((t - t_close) / 0.45))),
        rate_jitter: 0.0,
        walk: Box::new(move |t| 1.0 - smoothstep((t - (t_close - 0.4)) / 0.9)),
        start: None,
        stop: Some(closing),
    };
    vec![
        ClipSpec {
            name: "idle".into(),
            description: "Standing in place: breathing, slow weight shifts from foot to foot, small glances around. Feet stay planted.".into(),
            duration: 8.0,
            seed: 1,
            heading0: 0.0,
            phase0: 0.0,
            speed: constant(0.0),
            turn: constant(0.0),
            rate: constant(0.0),
            rate_jitter: 0.0,
            walk: constant(0.0),
            start: Some(-0.5),
            stop: Some(0.0),
        },
        straight("walk_slow", "Walking straight ahead at a slow, relaxed pace (0.9 m/s).", 0.9, 2, 0.15),
        straight("walk_normal", "Walking straight ahead at a normal pace (1.3 m/s).", NORMAL, 3, 0.4),
        straight("walk_fast", "Walking straight ahead briskly (1.7 m/s).", 1.7, 4, 0.65),
        turning(
            "veer_left",
            "Walking at the normal pace while curving to the left, about 60 degrees over three seconds (a circle of about 3.7 m radius).",
            deg(60.0),
            1.5,
            3.0,
            0.05,
            5,
            0.3,
        ),
        turning(
            "veer_right",
            "Walking at the normal pace while curving to the right, about 60 degrees over three seconds (a circle of about 3.7 m radius).",
            -deg(60.0),
            1.5,
            3.0,
            0.05,
            6,
            0.8,
        ),
        turning(
            "turn_left_90",
            "Walking, then turning 90 degrees to the left in about two steps (slowing to about 0.9 m/s), then walking on.",
            deg(90.0),
            1.8,
            1.2,
            0.4,
            9,
            0.2,
        ),
        turning(
            "turn_right_90",
            "Walking, then turning 90 degrees to the right in about two steps (slowing to about 0.9 m/s), then walking on.",
            -deg(90.0),
            1.8,
            1.2,
            0.4,
            10,
            0.7,
        ),
        start,
        stop,
    ]
}
