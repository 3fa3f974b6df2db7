//! Numeric helpers of the arm solver: polar coordinates about a channel, a boundary search
//! and a small dense linear solve.

use super::{SWIVEL_BISECTIONS, SWIVEL_STEP_DEG};
use crate::num::Det;
use crate::skeleton::Channel;
use glam::DVec3;

/// A vector in polar coordinates about a rotation channel's axis: (angle in the plane the
/// channel turns, distance from the axis, component along it). Turning about the channel
/// by θ adds θ to the angle.
pub(super) fn plane_coords(channel: Channel, v: DVec3) -> (f64, f64, f64) {
    match channel {
        Channel::Rx => (v.z.datan2(v.y), v.y.dhypot(v.z), v.x),
        Channel::Ry => (v.x.datan2(v.z), v.z.dhypot(v.x), v.y),
        _ => (v.y.datan2(v.x), v.x.dhypot(v.y), v.z),
    }
}

/// The limit boundary between swivels `outside` (margin `m_out` > 0) and `inside` (margin
/// `m_in` ≤ 0), to within the bisection's precision (`SWIVEL_STEP_DEG`/2^`SWIVEL_BISECTIONS`);
/// returns the inside end. Regula falsi on the signed margin, each interpolated point
/// followed by a probe one tolerance toward the far end of the bracket: the margin is
/// smooth near the boundary, so the first interpolation usually lands within the tolerance
/// and the probe closes the bracket — two evaluations where bisection took six. Bisects
/// when interpolation would not shrink the bracket; never more evaluations than bisection's
/// twice over.
pub(super) fn boundary(
    outside: f64,
    m_out: f64,
    inside: f64,
    m_in: f64,
    margin: impl Fn(f64) -> f64,
) -> f64 {
    let (mut out, mut inn) = ((outside, m_out), (inside, m_in));
    let tolerance = SWIVEL_STEP_DEG.to_radians() / (1u32 << SWIVEL_BISECTIONS) as f64;
    // A new point replaces the end of the bracket on its side.
    let place = |x: f64, m: f64, out: &mut (f64, f64), inn: &mut (f64, f64)| {
        if m <= 0.0 {
            *inn = (x, m);
        } else {
            *out = (x, m);
        }
    };
    for _ in 0..SWIVEL_BISECTIONS {
        let ((xo, mo), (xi, mi)) = (out, inn);
        if (xi - xo).abs() <= tolerance {
            break;
        }
        let (lo, hi) = (xo.min(xi), xo.max(xi));
        let mut x = if mo - mi > 0.0 {
            xi + (xo - xi) * mi / (mi - mo)
        } else {
            f64::NAN
        };
        if !(x > lo + 0.5 * tolerance && x < hi - 0.5 * tolerance) {
            x = 0.5 * (lo + hi);
        }
        let m = margin(x);
        place(x, m, &mut out, &mut inn);
        // The probe: one tolerance from x toward the other end, if that is still inside
        // the bracket.
        let other = if m <= 0.0 { out.0 } else { inn.0 };
        if (other - x).abs() > tolerance {
            let probe = x + tolerance.copysign(other - x);
            place(probe, margin(probe), &mut out, &mut inn);
        }
    }
    inn.0
}

/// Solves `m·x = b` for the leading `n`×`n` block in place (Gaussian elimination with
/// partial pivoting; `b` becomes x). False when the matrix is singular.
pub(super) fn solve_dense<const N: usize>(
    m: &mut [[f64; N]; N],
    b: &mut [f64; N],
    n: usize,
) -> bool {
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap_or(col);
        let p = m[pivot][col].abs();
        if p.is_nan() || p <= 1e-300 {
            return false;
        }
        m.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = m[col];
        for row in col + 1..n {
            let f = m[row][col] / pivot_row[col];
            for (x, y) in m[row][col..n].iter_mut().zip(&pivot_row[col..n]) {
                *x -= f * y;
            }
            b[row] -= f * b[col];
        }
    }
    for col in (0..n).rev() {
        let mut v = b[col];
        for k in col + 1..n {
            v -= m[col][k] * b[k];
        }
        b[col] = v / m[col][col];
    }
    b[..n].iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_dense_solves_and_refuses_singular() {
        let mut m = [[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]];
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| m[i][j] * x[j]).sum();
        }
        assert!(solve_dense(&mut m, &mut b, 3));
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-12);
        }
        let mut z = [[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 0.0]];
        assert!(!solve_dense(&mut z, &mut [1.0, 1.0, 0.0], 2));
    }
}
