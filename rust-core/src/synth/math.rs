//! Small numeric helpers of the synthesizer: easing curves, Hermite splines, a smooth
//! minimum, Euler angles in the ASF convention and seeded smooth noise.

use crate::skeleton::{compose, Channel};
use glam::{DMat3, DQuat, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub(crate) const TAU: f64 = std::f64::consts::TAU;

pub(crate) fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// Cubic ease 0 → 1 on [0, 1] with zero slope at both ends (clamped outside).
pub(crate) fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Quintic ease 0 → 1 with zero slope and curvature at both ends (clamped outside).
pub(crate) fn smootherstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (6.0 * x - 15.0) + 10.0)
}

/// The end point, first and second derivative of a curve at one end of a segment: what the
/// quintic Hermite segment joining two motion phases must match to be C².
#[derive(Debug, Clone, Copy)]
pub(crate) struct Jet<T> {
    pub p: T,
    pub v: T,
    pub a: T,
}

/// Quintic Hermite basis at `s`: weights of p0, v0, a0, a1, v1, p1.
fn quintic_basis(s: f64) -> [f64; 6] {
    let s2 = s * s;
    let s3 = s2 * s;
    let s4 = s3 * s;
    let s5 = s4 * s;
    [
        1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
        s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
        0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,
        0.5 * s3 - s4 + 0.5 * s5,
        -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
        10.0 * s3 - 15.0 * s4 + 6.0 * s5,
    ]
}

/// The quintic through `a` at s = 0 and `b` at s = 1 matching value, first and second
/// derivative at both ends; derivatives are per unit of the segment parameter times `span`
/// (i.e. given per unit of the outer parameter, the segment lasting `span` of it).
pub(crate) fn quintic(a: Jet<f64>, b: Jet<f64>, span: f64, s: f64) -> f64 {
    let h = quintic_basis(s);
    h[0] * a.p
        + h[1] * a.v * span
        + h[2] * a.a * span * span
        + h[3] * b.a * span * span
        + h[4] * b.v * span
        + h[5] * b.p
}

/// [`quintic`] for points.
pub(crate) fn quintic3(a: Jet<DVec3>, b: Jet<DVec3>, span: f64, s: f64) -> DVec3 {
    let h = quintic_basis(s);
    a.p * h[0]
        + a.v * (h[1] * span)
        + a.a * (h[2] * span * span)
        + b.a * (h[3] * span * span)
        + b.v * (h[4] * span)
        + b.p * h[5]
}

/// Value, first and second derivative of `f` at `x` by central differences (the functions
/// differentiated are polynomials and rotations, smooth across `x`).
pub(crate) fn jet3(f: impl Fn(f64) -> DVec3, x: f64) -> Jet<DVec3> {
    let h = 1e-4;
    let (m, c, p) = (f(x - h), f(x), f(x + h));
    Jet {
        p: c,
        v: (p - m) / (2.0 * h),
        a: (p - 2.0 * c + m) / (h * h),
    }
}

/// [`jet3`] for scalars.
pub(crate) fn jet(f: impl Fn(f64) -> f64, x: f64) -> Jet<f64> {
    let h = 1e-4;
    let (m, c, p) = (f(x - h), f(x), f(x + h));
    Jet {
        p: c,
        v: (p - m) / (2.0 * h),
        a: (p - 2.0 * c + m) / (h * h),
    }
}

/// A smooth (C¹) minimum: equals `min(a, b)` when they differ by more than `k`, and is
/// never above it, so a height limited by it never exceeds either bound.
pub(crate) fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = ((k - (a - b).abs()).max(0.0)) / k;
    a.min(b) - h * h * k * 0.25
}

/// Euler angles `[rx, ry, rz]` with `q = Rz(rz)·Ry(ry)·Rx(rx)` (column vectors): the AMC
/// convention for `dof rx ry rz` (x applied first). `ry` lies in [−90°, 90°].
pub(crate) fn euler_xyz(q: DQuat) -> [f64; 3] {
    let m = DMat3::from_quat(q.normalize());
    // Column 0 of Rz·Ry·Rx is (cos ry cos rz, cos ry sin rz, −sin ry); row 2 is
    // (−sin ry, cos ry sin rx, cos ry cos rx).
    let ry = (-m.x_axis.z).clamp(-1.0, 1.0).asin();
    let rz = m.x_axis.y.atan2(m.x_axis.x);
    let rx = m.y_axis.z.atan2(m.z_axis.z);
    [rx, ry, rz]
}

/// The values of `dofs` (a subset of rx ry rz, in that order) that reproduce `q`, and the
/// angle (radians) of whatever part of `q` those dofs cannot express.
pub(crate) fn dof_values(dofs: &[Channel], q: DQuat) -> (Vec<f64>, f64) {
    let [rx, ry, rz] = euler_xyz(q);
    let vals: Vec<f64> = dofs
        .iter()
        .map(|c| match c {
            Channel::Rx => rx,
            Channel::Ry => ry,
            Channel::Rz => rz,
            _ => 0.0,
        })
        .collect();
    let back = compose(dofs.iter().copied().zip(vals.iter().copied()));
    (vals, rotation_between(back, q))
}

/// The angle of the rotation taking `a` to `b` (radians), accurate near zero (unlike an
/// arccosine of the dot product).
pub(crate) fn rotation_between(a: DQuat, b: DQuat) -> f64 {
    let d = a.inverse() * b;
    2.0 * d.xyz().length().atan2(d.w.abs())
}

/// Seeded smooth noise in [−1, 1]: random knot values every `spacing`, joined by a
/// Catmull-Rom spline (C¹), so variation drifts instead of jittering.
#[derive(Debug, Clone)]
pub(crate) struct Noise {
    origin: f64,
    spacing: f64,
    knots: Vec<f64>,
}

impl Noise {
    pub(crate) fn new(rng: &mut ChaCha8Rng, origin: f64, end: f64, spacing: f64) -> Noise {
        let count = ((end - origin) / spacing).ceil() as usize + 4;
        let knots = (0..count).map(|_| rng.random_range(-1.0..1.0)).collect();
        Noise {
            origin: origin - spacing,
            spacing,
            knots,
        }
    }

    pub(crate) fn at(&self, x: f64) -> f64 {
        let u = ((x - self.origin) / self.spacing).max(0.0);
        let i = (u.floor() as usize)
            .min(self.knots.len().saturating_sub(3))
            .max(1);
        let t = (u - i as f64).clamp(0.0, 1.0);
        let k = |j: usize| self.knots[j.min(self.knots.len() - 1)];
        let (p0, p1, p2, p3) = (k(i - 1), k(i), k(i + 1), k(i + 2));
        let t2 = t * t;
        let t3 = t2 * t;
        // Catmull-Rom, clamped to [−1, 1] by the knots' range up to a small overshoot.
        0.5 * (2.0 * p1
            + (p2 - p0) * t
            + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
            + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3)
    }
}

/// A seeded generator for one clip's variation.
pub(crate) fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Rotation about the world (or parent) y axis, then tilt: the orientation of a body part
/// with heading `yaw`, roll about its forward axis `roll` and pitch about its lateral axis
/// `pitch` (pitch applied first, in the part's own frame).
pub(crate) fn yaw_roll_pitch(yaw: f64, roll: f64, pitch: f64) -> DQuat {
    DQuat::from_rotation_y(yaw) * DQuat::from_rotation_z(roll) * DQuat::from_rotation_x(pitch)
}

/// Horizontal forward and left unit vectors of a heading (+z forward at 0, +x is left).
pub(crate) fn forward_left(heading: f64) -> (DVec3, DVec3) {
    let (s, c) = heading.sin_cos();
    (DVec3::new(s, 0.0, c), DVec3::new(c, 0.0, -s))
}

/// `q` raised to a fraction `t` (the same axis, `t` times the angle).
pub(crate) fn qpow(q: DQuat, t: f64) -> DQuat {
    DQuat::IDENTITY.slerp(q, t)
}
