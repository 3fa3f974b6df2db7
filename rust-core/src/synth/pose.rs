//! Whole-body poses, frame by frame: pelvis (position along the path with sway and bob,
//! orientation with rotation, list and tilt), legs by IK to the planned feet, spine and neck
//! counter-rotating to keep the head steady, arms swinging against the legs. The result is
//! the channel vector of each frame, in the walker's ASF layout.

use super::gait::{foot_at, FootPose, Plant, Support};
use super::ik::{solve_leg, MAX_REACH};
use super::math::{
    deg, dof_values, euler_xyz, forward_left, qpow, smin, yaw_roll_pitch, Noise, TAU,
};
use super::rig::Rig;
use super::timeline::Timeline;
use crate::amc::Motion;
use crate::skeleton::compose;
use glam::{DQuat, DVec3};

/// Speed-dependent amplitudes of the walking style (radians and metres).
#[derive(Debug, Clone, Copy)]
struct Style {
    /// Lateral pelvis sway toward the stance foot, each way.
    sway: f64,
    /// Forward-backward surge of the pelvis about the path (slowest at mid stance).
    surge: f64,
    /// Pelvis rotation about the vertical (the swinging leg's hip goes forward).
    pelvis_yaw: f64,
    /// Pelvic list (the swing side drops in single support).
    list: f64,
    /// Thorax counter-rotation against the pelvis.
    thorax_yaw: f64,
    /// Forward trunk lean added while walking.
    lean: f64,
    /// Shoulder flexion each way.
    arm: f64,
}

impl Style {
    fn at(speed: f64) -> Style {
        let v = speed.clamp(0.6, 2.0);
        Style {
            sway: 0.032 - 0.008 * v,
            surge: 0.008,
            pelvis_yaw: deg(2.0 + 2.5 * v),
            list: deg(2.5 + 1.5 * v),
            thorax_yaw: deg(1.5 + 2.0 * v),
            lean: deg(1.0 + 2.5 * v),
            arm: deg(6.0 + 8.0 * v),
        }
    }
}

/// Slow standing variation (weight shifts, glances, breathing), seeded per clip.
pub(crate) struct Idle {
    pub shift: Noise,
    pub look: Noise,
    pub nod: Noise,
    pub torso: Noise,
    pub arms: Noise,
    /// Per-cycle variation of arm swing amplitude.
    pub swing: Noise,
    /// Phase offsets of the weight-shift and breathing rhythms.
    pub shift_phase: f64,
    pub breath_phase: f64,
}

/// Everything that makes one clip.
pub(crate) struct ClipInputs<'a> {
    pub name: &'a str,
    pub timeline: &'a Timeline,
    pub plants: [Vec<Plant>; 2],
    /// 1 while walking, 0 while standing: scales every gait oscillation.
    pub walk: &'a dyn Fn(f64) -> f64,
    pub idle: Idle,
}

/// Worst cases seen while posing a clip (for tests and the report).
#[derive(Debug, Clone, Default)]
pub(crate) struct Diagnostics {
    /// Largest hip–ankle distance over leg length asked of the IK.
    pub max_reach: f64,
    /// Largest rotation (radians) a bone's dofs could not express.
    pub max_residual: f64,
    /// Knee flexion range (radians).
    pub knee_min: f64,
    pub knee_max: f64,
    /// The planned feet of every frame (left, right), to check fk against.
    pub feet: Vec<[FootPose; 2]>,
}

const BREATH_PERIOD: f64 = 4.2;
const SHIFT_PERIOD: f64 = 7.5;
/// Lateral pelvis travel of a full weight shift while standing.
const STAND_SHIFT: f64 = 0.025;

/// Frames posed beyond each end of the clip so the height filter has data there.
const MARGIN: isize = 24;
/// Standard deviation of the Gaussian that smooths the pelvis height, seconds: removes the
/// corners where support passes from one leg to the other, much shorter than a step.
const HEIGHT_SMOOTHING: f64 = 0.045;
/// Margin inside the reach of the cap applied before smoothing, metres.
const PRE_CAP: f64 = 0.001;
const PRE_CAP_SOFTNESS: f64 = 0.005;
/// Softness of the final reach cap, metres.
const FINAL_CAP: f64 = 0.004;

/// Poses every frame of a clip: first the pelvis and feet of every frame (and a margin),
/// then the smoothed pelvis height, then the joints.
pub(crate) fn synthesize(rig: &Rig, clip: &ClipInputs) -> (Motion, Diagnostics) {
    let sk = &rig.skeleton;
    let tl = clip.timeline;
    let channels = sk.channel_count();
    let bodies: Vec<Body> = (-MARGIN..tl.frames as isize + MARGIN)
        .map(|f| body_at(rig, clip, f))
        .collect();
    // Capped (a little inside the reach) before smoothing, so the smoothing also rounds off
    // the corners where a leg's reach takes over; the final cap below then only trims the
    // little that smoothing pushes over.
    let wanted: Vec<f64> = bodies
        .iter()
        .map(|b| smin(b.height, b.reach_limit - PRE_CAP, PRE_CAP_SOFTNESS))
        .collect();
    let sigma = HEIGHT_SMOOTHING * tl.fps;
    let radius = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-radius..=radius)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let ksum: f64 = kernel.iter().sum();
    let mut values = Vec::with_capacity(tl.frames * channels);
    let mut diag = Diagnostics {
        knee_min: f64::INFINITY,
        knee_max: f64::NEG_INFINITY,
        ..Default::default()
    };
    let mut row = vec![0.0; channels];
    for f in 0..tl.frames {
        let c = f as isize + MARGIN;
        let smooth: f64 = kernel
            .iter()
            .enumerate()
            .map(|(k, w)| w * wanted[(c + k as isize - radius) as usize])
            .sum::<f64>()
            / ksum;
        let body = &bodies[c as usize];
        // Smoothing may lift the pelvis where a leg was at full stretch: cap it again.
        let root_y = smin(smooth, body.reach_limit, FINAL_CAP);
        pose_frame(rig, clip, body, root_y, &mut row, &mut diag);
        values.extend_from_slice(&row);
    }
    let motion = Motion {
        name: clip.name.to_string(),
        file: format!("{}.amc", clip.name),
        fps: tl.fps,
        frames: tl.frames,
        channels,
        values,
    };
    (motion, diag)
}

fn set(rig: &Rig, row: &mut [f64], bone: usize, vals: &[f64]) {
    let o = rig.offsets[bone];
    row[o..o + vals.len()].copy_from_slice(vals);
}

/// Sets a bone from its local rotation (parent frame), noting what its dofs cannot express.
fn set_local(rig: &Rig, row: &mut [f64], bone: usize, local: DQuat, diag: &mut Diagnostics) {
    let b = &rig.skeleton.bones[bone];
    // Motion rotation M = C⁻¹·L·C (fk builds L = C·M·C⁻¹).
    let m = b.axis_rotation.inverse() * local * b.axis_rotation;
    let (vals, residual) = dof_values(&b.dofs, m);
    diag.max_residual = diag.max_residual.max(residual);
    set(rig, row, bone, &vals);
}

/// The local rotation fk will build from dof values (for chaining world rotations).
fn local_of(rig: &Rig, bone: usize, vals: &[f64]) -> DQuat {
    let b = &rig.skeleton.bones[bone];
    b.axis_rotation
        * compose(b.dofs.iter().copied().zip(vals.iter().copied()))
        * b.axis_rotation.inverse()
}

/// The pelvis, feet and rhythms of one frame (f may lie outside the clip).
fn body_at(rig: &Rig, clip: &ClipInputs, f: isize) -> Body {
    let tl = clip.timeline;
    let i = tl.frame_sample(f);
    let t = f as f64 / tl.fps;
    let (path, heading, speed, turn, phi) = (
        tl.pos[i],
        tl.heading[i],
        tl.speed[i],
        tl.turn[i],
        tl.phase[i],
    );
    let g = (clip.walk)(t).clamp(0.0, 1.0);
    let st = 1.0 - g;
    let style = Style::at(speed);
    let idle = &clip.idle;
    let (fwd, left) = forward_left(heading);

    // Standing rhythms: a slow weight shift (+1 = onto the left foot) and breathing.
    let shift = (0.6 * (TAU * t / SHIFT_PERIOD + idle.shift_phase).sin() + 0.4 * idle.shift.at(t))
        .clamp(-1.0, 1.0);
    let breath = (TAU * t / BREATH_PERIOD + idle.breath_phase).sin();

    // Pelvis. Left heel strikes at whole cycles: sway peaks toward the left at its mid
    // stance (φ ≈ 0.3), the pelvis turns so the swinging leg's hip leads, the swing side
    // drops in early single support.
    let sway = g * style.sway * (TAU * (phi - 0.05)).sin() + st * STAND_SHIFT * shift;
    let surge =
        -g * style.surge * (2.0 * TAU * (phi - 0.3)).sin() + st * 0.006 * idle.torso.at(t + 11.0);
    let pelvis_yaw = -g * style.pelvis_yaw * (TAU * phi).cos() + st * deg(2.0) * idle.torso.at(t);
    let list = g * style.list * (TAU * (phi - 0.2)).cos() + st * deg(2.5) * shift;
    let tilt = g * deg(1.0) * (2.0 * TAU * (phi - 0.1)).cos();
    let root_rot = yaw_roll_pitch(heading + pelvis_yaw, list, tilt);
    let root_xz = path + left * sway + fwd * surge;

    let mut feet = [
        foot_at(&clip.plants[0], &rig.foot, phi),
        foot_at(&clip.plants[1], &rig.foot, phi),
    ];
    for (side, (_, sup)) in feet.iter_mut().enumerate() {
        // Standing: the loaded leg straightens a little and carries more of the height.
        let sign = if side == 0 { 1.0 } else { -1.0 };
        sup.weight *= 1.0 + 0.8 * st * sign * shift;
        sup.knee = (sup.knee - st * sign * shift * deg(1.5)).max(deg(1.0));
    }
    let (height, reach_limit) = pelvis_height(rig, root_xz, root_rot, &feet);
    Body {
        t,
        phi,
        g,
        heading,
        speed,
        turn,
        breath,
        list,
        root_xz,
        root_rot,
        feet: [feet[0].0, feet[1].0],
        height,
        reach_limit,
    }
}

/// One frame's pelvis and feet, before the height is smoothed.
struct Body {
    t: f64,
    phi: f64,
    g: f64,
    heading: f64,
    speed: f64,
    turn: f64,
    breath: f64,
    list: f64,
    root_xz: DVec3,
    root_rot: DQuat,
    feet: [FootPose; 2],
    /// Height the supporting legs ask for, and the most the legs can reach.
    height: f64,
    reach_limit: f64,
}

/// Sets the channels of a frame from its body and pelvis height.
fn pose_frame(
    rig: &Rig,
    clip: &ClipInputs,
    body: &Body,
    root_y: f64,
    row: &mut [f64],
    diag: &mut Diagnostics,
) {
    let tl = clip.timeline;
    let Body {
        t,
        phi,
        g,
        heading,
        speed,
        turn,
        breath,
        list,
        root_xz,
        root_rot,
        ..
    } = *body;
    let st = 1.0 - g;
    let style = Style::at(speed);
    let idle = &clip.idle;
    diag.feet.push(body.feet);
    let root = DVec3::new(root_xz.x, root_y, root_xz.z);
    let [rx, ry, rz] = euler_xyz(root_rot);
    row[..6].copy_from_slice(&[root.x, root.y, root.z, rx, ry, rz]);

    // Legs.
    for (side, foot) in body.feet.iter().enumerate() {
        let [_, femur, tibia, foot_b, toes] = rig.leg[side];
        let hip = root + root_rot * rig.hip[side];
        let sol = solve_leg(hip, foot.ankle, foot.rotation(), rig.thigh, rig.shank);
        diag.max_reach = diag.max_reach.max(sol.reach);
        diag.knee_min = diag.knee_min.min(sol.knee_angle);
        diag.knee_max = diag.knee_max.max(sol.knee_angle);
        set_local(rig, row, femur, root_rot.inverse() * sol.femur, diag);
        set_local(rig, row, tibia, sol.femur.inverse() * sol.tibia, diag);
        set_local(
            rig,
            row,
            foot_b,
            sol.tibia.inverse() * foot.rotation(),
            diag,
        );
        set_local(
            rig,
            row,
            toes,
            foot.rotation().inverse() * foot.toe_rotation(),
            diag,
        );
    }

    // Spine: the thorax faces the path, counter-rotating against the pelvis, levelled
    // against the list, leaning forward with speed and into turns; the three spine joints
    // share the bend equally.
    let lateral_acc = speed * turn;
    let turn_lean = -(lateral_acc / 9.81).atan() * 0.7;
    let lean = deg(1.5) + g * style.lean + deg(0.5) * breath;
    let thorax_yaw =
        g * style.thorax_yaw * (TAU * phi).cos() + st * deg(3.0) * idle.torso.at(t + 5.0);
    let thorax_roll = -0.3 * list + turn_lean;
    let thorax_target = yaw_roll_pitch(heading + thorax_yaw, thorax_roll, lean);
    let [lowerback, upperback, thorax, lowerneck, upperneck, head] = rig.spine;
    let spine_q = qpow(root_rot.inverse() * thorax_target, 1.0 / 3.0);
    let mut g_thorax = root_rot;
    for bone in [lowerback, upperback, thorax] {
        set_local(rig, row, bone, spine_q, diag);
        let o = rig.offsets[bone];
        let n = rig.skeleton.bones[bone].dofs.len();
        g_thorax *= local_of(rig, bone, &row[o..o + n]);
    }

    // Head: looks where the path will be in a third of a second, level, slightly down;
    // glances about while standing.
    let look = tl.heading_at(t + 0.35) + st * deg(12.0) * idle.look.at(t);
    let head_target = yaw_roll_pitch(look, 0.3 * turn_lean, deg(6.0) + deg(3.0) * idle.nod.at(t));
    let neck_q = g_thorax.inverse() * head_target;
    for (bone, share) in [(lowerneck, 0.35), (upperneck, 0.35), (head, 0.3)] {
        set_local(rig, row, bone, qpow(neck_q, share), diag);
    }

    // Arms: each swings forward with the opposite leg (peaking just after that leg's heel
    // strike), elbows bend more as the arm comes forward.
    let amp = style.arm * (1.0 + 0.06 * idle.swing.at(phi));
    for side in 0..2 {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let [clavicle, humerus, radius, wrist, hand, fingers, thumb] = rig.arm[side];
        let peak = if side == 0 { 0.54 } else { 0.04 };
        let swing = (TAU * (phi - peak)).cos();
        let flex =
            g * (amp * swing + deg(3.0)) + st * deg(2.0) * idle.arms.at(t + 7.0 * side as f64);
        let clav = [
            -sign * g * deg(3.0) * swing,
            sign * (deg(2.0) + deg(0.8) * breath),
        ];
        set(rig, row, clavicle, &clav);
        let g_clav = g_thorax * local_of(rig, clavicle, &clav);
        let abduction = deg(7.0) + g * deg(2.0);
        let arm_target = g_thorax
            * DQuat::from_rotation_x(-flex)
            * DQuat::from_rotation_z(-sign * (deg(90.0) - abduction));
        set_local(rig, row, humerus, g_clav.inverse() * arm_target, diag);
        let elbow = deg(12.0) + g * (deg(6.0) + deg(12.0) * 0.5 * (swing + 1.0));
        set(rig, row, radius, &[elbow]);
        set(rig, row, wrist, &[0.0]);
        set(rig, row, hand, &[deg(10.0), 0.0]);
        set(rig, row, fingers, &[deg(15.0) + g * deg(3.0) * swing]);
        set(rig, row, thumb, &[deg(10.0), deg(10.0)]);
    }
}

/// Root height from the legs. Each supporting leg proposes the height at which its knee has
/// the flexion the gait asks for (straight-ish at heel strike and mid stance, bent in loading
/// response); the proposals are averaged by the weight each foot carries. That gives the
/// pelvis its two lows per stride in double support and its highs over the stance leg, as
/// an inverted pendulum would. The height is then kept below what either leg can reach.
fn pelvis_height(
    rig: &Rig,
    root_xz: DVec3,
    root_rot: DQuat,
    feet: &[(FootPose, Support); 2],
) -> (f64, f64) {
    let (l1, l2) = (rig.thigh, rig.shank);
    let max_d = (l1 + l2) * MAX_REACH * (1.0 - 1e-4);
    let mut num = 0.0;
    let mut den = 0.0;
    let mut reach = [0.0; 2];
    for (side, (foot, sup)) in feet.iter().enumerate() {
        let hip = root_rot * rig.hip[side];
        let dx = root_xz.x + hip.x - foot.ankle.x;
        let dz = root_xz.z + hip.z - foot.ankle.z;
        let horiz2 = dx * dx + dz * dz;
        reach[side] = foot.ankle.y + (max_d * max_d - horiz2).max(0.0).sqrt() - hip.y;
        if sup.weight > 0.0 {
            let d2 = l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * sup.knee.cos();
            let y = foot.ankle.y + (d2 - horiz2).max(0.0).sqrt() - hip.y;
            num += sup.weight * y;
            den += sup.weight;
        }
    }
    // Whichever leg is the nearer to full stretch limits; blended where they swap so the
    // limit has no corner.
    let limit = smin(reach[0], reach[1], 0.01);
    let wanted = if den > 0.0 { num / den } else { limit };
    (wanted, limit)
}
