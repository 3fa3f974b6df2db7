//! The default clip library: walking motion made by a procedural gait model (not motion
//! capture), written as ASF/AMC on a skeleton with CMU's bone names and dofs (`rig`).
//!
//! # The gait model
//!
//! A clip is driven by three functions of time: path speed, turning rate and step rate
//! (`clips`). Integrated (`timeline`) they give the root path (position, heading, arc
//! length) and the gait phase φ in cycles; the left heel strikes at whole cycles, the right
//! at halves. Footsteps are planned on the floor first (`gait`): each step is put where the
//! pelvis will be about a fifth of a cycle after its heel strike, 5.5 cm beside the path
//! (8.5 cm standing), turned with the path and toed out 5°, with seeded variation of about
//! a centimetre and a degree. Each foot then follows its plan through the phases of the
//! cycle (fractions of it at 1.3 m/s): loading 0–0.11 (lands toes up and rolls about the
//! heel pad to flat), flat to heel-off 0.35, push-off to toe-off 0.59 (the heel rises
//! rolling about the ball, from 0.47 the toes pitch too, rolling about the toe tip), swing
//! to 1 (quintic Hermites matching value, velocity and acceleration at toe-off and heel
//! strike, shaped for floor clearance; the toe extensors lift the toes in early swing, so
//! the toe tip clears the floor by 3.5 cm or more within 0.05 s of toe-off). Every contact
//! is the fixed pivot of an exact rigid motion, so planted feet do not slide.
//!
//! The pelvis (`pose`) follows the path with lateral sway toward the stance foot, a small
//! surge, rotation (the swinging leg's hip leads), list (the swing side drops) and tilt. Its
//! height comes from the legs: each supporting leg proposes the height at which its knee has
//! the flexion the gait asks for at that moment (at 1.3 m/s about 10° at heel strike, 20°
//! in loading response, 14° at mid stance), the proposals are weighted by the load each
//! foot carries, capped by the legs' reach and smoothed. That gives the vertical bob, low in
//! double support and high over the stance leg (2.5 cm at 1.3 m/s). The legs are then solved
//! by analytic IK (`ik`: two-bone hip–knee–ankle, the knee swivel set so the shank lines up
//! with the foot, whose dofs are only `rx rz`), and every joint rotation is converted to AMC
//! angles (local = G_parent⁻¹·G, M = C⁻¹·local·C, M = Rz·Ry·Rx). The thorax counter-rotates,
//! the head keeps level and looks along the path a third of a second ahead, the arms swing
//! against the legs with the elbows bending as they come forward. Standing adds breathing,
//! slow weight shifts and glances.
//!
//! # Parameters
//!
//! Everything scales with speed v (`gait::GaitParams`, `pose::Style`): cadence
//! (1.1 + 0.6 v) steps/s, stance fraction 0.67 − 0.06 v, heel-strike pitch −(10 + 6 v)°,
//! toe-off pitch (50 + 8 v)°, stance knee targets, pelvis sway, rotation and list, trunk
//! lean, arm swing (6 + 8 v)° each way. Every oscillation is scaled by a walking weight
//! (1 walking, 0 standing), which is how start and stop blend into standing. Cycle-to-cycle
//! variation: step rate ±2 %, step placement ±1.2 cm along and ±0.6 cm across, foot heading
//! ±1.5°, arm swing ±6 %.
//!
//! Output is deterministic: seeded ChaCha8 variation, no clocks, no hash-map iteration.

// The synthesizer runs natively only (it writes public/clips, which every target reads): the
// standard library's math is its own, and its output files are what the freshness check pins.
#![allow(clippy::disallowed_methods)]

mod clips;
mod gait;
mod ik;
mod long;
mod math;
mod pose;
mod rig;
mod timeline;

pub use long::{long_library, LONG_FPS};

use crate::{Motion, Skeleton};
use std::fmt::Write;

pub struct SynthClip {
    pub name: String,
    pub description: String,
    pub motion: Motion,
}

pub struct SynthLibrary {
    pub skeleton: Skeleton,
    pub clips: Vec<SynthClip>,
}

/// Frames of a clip lasting `seconds` at `fps`.
fn frame_count(seconds: f64, fps: f64) -> usize {
    (seconds * fps).round() as usize
}

/// Makes one clip at the library's rate, with its diagnostics.
fn make_clip(rig: &rig::Rig, spec: &clips::ClipSpec) -> (SynthClip, pose::Diagnostics) {
    make_clip_at(rig, spec, clips::FPS)
}

/// Makes one clip sampled at `fps`, with its diagnostics.
fn make_clip_at(
    rig: &rig::Rig,
    spec: &clips::ClipSpec,
    fps: f64,
) -> (SynthClip, pose::Diagnostics) {
    let frames = frame_count(spec.duration, fps);
    let mut rng = math::rng(spec.seed);
    let span = (-timeline::PAD - 2.0, spec.duration + timeline::PAD + 2.0);
    // Step-rate variation drifts over about a step; the rate stays positive.
    let timing = math::Noise::new(&mut rng, span.0, span.1, 0.55);
    let rate = |t: f64| (spec.rate)(t) * (1.0 + spec.rate_jitter * timing.at(t));
    let drive = timeline::Drive {
        speed: &*spec.speed,
        turn: &*spec.turn,
        rate: &rate,
        heading0: spec.heading0,
        phase0: spec.phase0,
    };
    let tl = timeline::Timeline::new(&drive, fps, frames);
    let (lo, hi) = tl.phase_span();
    let step_noise: Vec<math::Noise> = (0..3)
        .map(|_| math::Noise::new(&mut rng, lo - 2.0, hi + 2.0, 0.5))
        .collect();
    let plan = gait::FootPlan {
        timeline: &tl,
        start: spec.start,
        stop: spec.stop,
        over: (0.23, -0.03),
        half_width: (0.055, 0.085),
        toe_out: (math::deg(5.0), math::deg(8.0)),
        jitter: (0.012, 0.006, math::deg(1.5)),
        noise: [&step_noise[0], &step_noise[1], &step_noise[2]],
        ankle_height: rig.foot.ankle_height,
    };
    let plants = [gait::plan_feet(&plan, 0), gait::plan_feet(&plan, 1)];
    let idle = pose::Idle {
        shift: math::Noise::new(&mut rng, span.0, span.1, 2.5),
        look: math::Noise::new(&mut rng, span.0, span.1, 1.8),
        nod: math::Noise::new(&mut rng, span.0, span.1, 2.2),
        torso: math::Noise::new(&mut rng, span.0, span.1 + 20.0, 2.0),
        arms: math::Noise::new(&mut rng, span.0, span.1 + 20.0, 1.5),
        swing: math::Noise::new(&mut rng, lo - 2.0, hi + 2.0, 1.0),
        shift_phase: math::TAU * rand::Rng::random::<f64>(&mut rng),
        breath_phase: math::TAU * rand::Rng::random::<f64>(&mut rng),
    };
    let inputs = pose::ClipInputs {
        name: &spec.name,
        timeline: &tl,
        plants,
        walk: &*spec.walk,
        idle,
    };
    let (motion, diag) = pose::synthesize(rig, &inputs);
    let clip = SynthClip {
        name: spec.name.clone(),
        description: spec.description.clone(),
        motion,
    };
    (clip, diag)
}

/// The default library: idle, three straight walks, two veers, two 90° turns, start and
/// stop, all on the walker skeleton at 120 fps. Bit-for-bit the same on every run.
pub fn default_library() -> SynthLibrary {
    let rig = rig::Rig::new();
    let clips = clips::specs()
        .iter()
        .map(|s| make_clip(&rig, s).0)
        .collect();
    SynthLibrary {
        skeleton: rig.skeleton,
        clips,
    }
}

/// The README written next to the clips.
pub fn library_readme(lib: &SynthLibrary) -> String {
    let mut o = String::new();
    let total: f64 = lib.clips.iter().map(|c| c.motion.duration()).sum();
    let _ = writeln!(o, "# walkreach default clip library\n");
    let _ = writeln!(
        o,
        "These clips are **synthetic**: they were made by walkreach's procedural gait model, not \
         recorded by motion capture. They exist so the project ships with a small, freely \
         usable locomotion library for building motion graphs.\n"
    );
    let _ = writeln!(o, "## How they were made\n");
    let _ = writeln!(
        o,
        "Footsteps are planned on the floor along each clip's path (alternating left and right, \
         at the step length and cadence of the walking speed). Each foot follows its plan: it \
         lands heel first with the toes up, rolls flat, lifts the heel and rolls over the ball \
         and toes, then lifts its toes and swings to the next footstep on a smooth curve that \
         clears the floor. The pelvis follows the path with a vertical bob (lowest when both feet \
         are down), sideways sway toward the standing foot, and small rotations; its height comes \
         from the knee bends the gait asks of the supporting legs. The legs are solved by \
         analytic inverse kinematics so the planted feet stay where they were put. The chest \
         counter-rotates, the head stays level and looks ahead, the arms swing against the legs. \
         Standing adds breathing, weight shifts and glances. Small seeded variations (step \
         length, timing, arm swing) keep cycles from being identical. The generator is \
         deterministic.\n"
    );
    let _ = writeln!(o, "## Skeleton\n");
    let _ = writeln!(
        o,
        "`{}` (`:name {}`): CMU's bone names, hierarchy and degrees of freedom ({} bones, {} \
         channels per frame), units `length {}` (file lengths are inches × {}) and `angle deg`, \
         root order `TX TY TZ RX RY RZ`. Proportions are our own, an adult about 1.75 m tall \
         (hip joints 0.92 m above the floor when standing). Rest pose as in CMU: legs down, arms \
         out sideways in a T; +y is up, the walker faces +z, +x is its left. Bone axes are \
         `0 0 0` except the forearm, wrist, hand and fingers, turned so that `radius rx` bends \
         the elbow and `hand rx` / `fingers rx` flex toward the palm. Joint limits are our own \
         and every clip stays inside them.\n",
        lib.skeleton.file,
        lib.skeleton.name,
        lib.skeleton.bones.len(),
        lib.skeleton.channel_count(),
        lib.skeleton.length_multiplier,
        lib.skeleton.length_multiplier
    );
    let _ = writeln!(o, "## Clips\n");
    let fps = lib.clips.first().map_or(clips::FPS, |c| c.motion.fps);
    let _ = writeln!(o, "All at {fps} fps, {total:.1} s in all.\n");
    let _ = writeln!(
        o,
        "| clip | file | frames | seconds | description |\n|---|---|---:|---:|---|"
    );
    for c in &lib.clips {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {:.2} | {} |",
            c.name,
            c.motion.file,
            c.motion.frames,
            c.motion.duration(),
            c.description
        );
    }
    let _ = writeln!(
        o,
        "\nThe 90° turns run between headings of ±45° (the veers ±17.5°) around +z rather than \
         starting at 0: the root's `RX RY RZ` Euler angles are singular at ±90° yaw, and a \
         motion graph aligns clips by their ground-plane transform anyway.\n"
    );
    let _ = writeln!(o, "## Regenerating\n");
    let _ = writeln!(
        o,
        "```\nwalkreach synth --out public/clips\n```\n\nwrites `{}`, one `.amc` per clip, `manifest.json` and this README. \
         The output is the same bit for bit on every run.",
        lib.skeleton.file
    );
    o
}

#[cfg(test)]
mod tests {
    use super::math::{dof_values, euler_xyz};
    use super::*;
    use crate::skeleton::{compose, Channel};
    use glam::{DMat3, DQuat, DVec3};

    fn rx(a: f64) -> DMat3 {
        let (s, c) = a.sin_cos();
        DMat3::from_cols(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, c, s),
            DVec3::new(0.0, -s, c),
        )
    }
    fn ry(a: f64) -> DMat3 {
        let (s, c) = a.sin_cos();
        DMat3::from_cols(
            DVec3::new(c, 0.0, -s),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(s, 0.0, c),
        )
    }
    fn rz(a: f64) -> DMat3 {
        let (s, c) = a.sin_cos();
        DMat3::from_cols(
            DVec3::new(c, s, 0.0),
            DVec3::new(-s, c, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        )
    }

    #[test]
    fn euler_matches_hand_built_matrices() {
        // Hand-multiplied Rz·Ry·Rx (x applied first) against euler_xyz and the crate's compose.
        for &(a, b, c) in &[
            (0.3, -0.5, 1.1),
            (-1.2, 0.9, -2.8),
            (2.5, 0.1, 0.4),
            (0.0, -1.4, 3.0),
        ] {
            let m = rz(c) * ry(b) * rx(a);
            let q = DQuat::from_mat3(&m);
            let [x, y, z] = euler_xyz(q);
            assert!(
                (x - a).abs() < 1e-9 && (y - b).abs() < 1e-9 && (z - c).abs() < 1e-9,
                "{a} {b} {c} → {x} {y} {z}"
            );
            let back = compose([(Channel::Rx, x), (Channel::Ry, y), (Channel::Rz, z)]);
            assert!(math::rotation_between(back, q) < 1e-9);
            // A vector through the matrix and through the quaternion.
            let v = DVec3::new(0.3, -0.7, 0.2);
            assert!((m * v - q * v).length() < 1e-12);
        }
    }

    #[test]
    fn partial_dofs_report_what_they_cannot_express() {
        let q = compose([(Channel::Rx, 0.4), (Channel::Rz, -0.3)]);
        let (v, res) = dof_values(&[Channel::Rx, Channel::Rz], q);
        assert!((v[0] - 0.4).abs() < 1e-12 && (v[1] + 0.3).abs() < 1e-12 && res < 1e-9);
        let twisted = DQuat::from_rotation_y(0.2) * q;
        let (_, res) = dof_values(&[Channel::Rx, Channel::Rz], twisted);
        assert!(res > 0.05, "a twist the dofs lack shows as residual: {res}");
    }

    #[test]
    fn leg_ik_reaches_its_target_with_the_knee_forward() {
        let (l1, l2) = (0.425, 0.42);
        let hip = DVec3::new(0.09, 0.9, 0.0);
        for (ankle, yaw, pitch) in [
            (DVec3::new(0.06, 0.1, 0.25), 0.1, -0.3),
            (DVec3::new(0.12, 0.18, -0.35), -0.2, 0.9),
            (DVec3::new(0.05, 0.25, -0.1), 0.4, 0.2),
            (DVec3::new(0.10, 0.08, 0.02), -0.1, 0.0),
        ] {
            let foot = DQuat::from_rotation_y(yaw) * DQuat::from_rotation_x(pitch);
            let s = ik::solve_leg(hip, ankle, foot, l1, l2);
            let knee = hip + s.femur * DVec3::new(0.0, -l1, 0.0);
            let end = knee + s.tibia * DVec3::new(0.0, -l2, 0.0);
            assert!((end - ankle).length() < 1e-9, "ankle {end} vs {ankle}");
            assert!((knee - s.knee).length() < 1e-9);
            // The knee bends forward: positive rx of the tibia relative to the femur, no other.
            let local = s.femur.inverse() * s.tibia;
            let [x, y, z] = euler_xyz(local);
            assert!(
                x > 0.0 && y.abs() < 1e-9 && z.abs() < 1e-9,
                "knee {x} {y} {z}"
            );
            assert!((x - s.knee_angle).abs() < 1e-9);
            // The foot relative to the shank needs only rx rz (the walker's foot dofs).
            let (_, res) = dof_values(&[Channel::Rx, Channel::Rz], s.tibia.inverse() * foot);
            assert!(res < 1e-9, "foot twist left over: {res}");
            // The knee points roughly where the foot does.
            let knee_dir = (s.knee - (hip + ankle) * 0.5).normalize();
            assert!(knee_dir.dot(foot * DVec3::Z) > 0.0);
        }
    }

    #[test]
    fn fk_puts_the_feet_where_the_plan_does() {
        let rig = rig::Rig::new();
        for spec in clips::specs()
            .iter()
            .filter(|s| ["walk_normal", "turn_left_90", "start"].contains(&s.name.as_str()))
        {
            let (clip, diag) = make_clip(&rig, spec);
            assert!(
                diag.max_reach < ik::MAX_REACH,
                "{}: leg over-stretched ({})",
                spec.name,
                diag.max_reach
            );
            assert!(
                diag.max_residual < 1e-6,
                "{}: dofs cannot express a rotation ({})",
                spec.name,
                diag.max_residual
            );
            // fk of the written angles against the planned ankle, ball and toe tip.
            let poses = crate::fk::motion_poses(&rig.skeleton, &clip.motion);
            let joint = |n: &str| rig.skeleton.joint_index(n).unwrap();
            let mut worst = 0.0f64;
            for (f, planned) in diag.feet.iter().enumerate() {
                for (side, p) in ["l", "r"].iter().enumerate() {
                    let foot = &planned[side];
                    for (name, want) in [
                        ("tibia", foot.ankle),
                        ("foot", foot.ball(&rig.foot)),
                        ("toes", foot.toe_tip(&rig.foot)),
                    ] {
                        let got = poses.position(f, joint(&format!("{p}{name}"))).as_dvec3();
                        worst = worst.max((got - want).length());
                    }
                }
            }
            // f32 positions: a few micrometres.
            assert!(
                worst < 2e-5,
                "{}: fk feet are {worst} m from the plan",
                spec.name
            );
        }
    }

    #[test]
    fn skeleton_round_trips_through_asf() {
        let rig = rig::Rig::new();
        let again = crate::parse_asf(&rig.skeleton.file, &crate::write_asf(&rig.skeleton)).unwrap();
        assert_eq!(again, rig.skeleton);
        assert_eq!(rig.skeleton.bones.len(), 30);
        assert_eq!(rig.skeleton.channel_count(), 62);
    }
}
