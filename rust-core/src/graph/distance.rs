//! Kovar's windowed point-cloud distance with the closed-form floor alignment.
//!
//! D(i, j) compares frames A[i … i+k−1] with B[j−k+1 … j] — the frames a transition from A_i
//! to B_j blends — after the rigid floor motion of B (rotation θ about Y, translation x0, z0)
//! that best aligns B's window to A's: D = min Σ_t Σ_joints w·|a − T(b)|². The minimum has a
//! closed form (docs/algorithms.md §2): with A = Σw(xa·zb − xb·za) − (X̄a·Z̄b − X̄b·Z̄a)/W,
//! B = Σw(xa·xb + za·zb) − (X̄a·X̄b + Z̄a·Z̄b)/W, Sa = Σw(xa²+za²) − (X̄a²+Z̄a²)/W (Sb alike),
//! Y = Σw(ya−yb)²:  D = Y + Sa + Sb − 2·√(A²+B²),  θ = atan2(A, B).
//!
//! Every term is a window sum of per-frame-pair products (3 over the joints) or per-frame
//! sums, so [`distance_block`] walks each diagonal (i+t, j−k+1+t) once with running sums:
//! O(N_A·N_B·J) in all, against O(N_A·N_B·k·J) for [`naive_block`], which evaluates the
//! transform explicitly and is kept as the test oracle (and `--naive`).
//! Coordinates are re-centred per clip and accumulated in f64: floor positions in metres
//! squared over long windows would lose f32 precision.

use crate::fk::Poses;
use crate::num::Det;

/// One clip's point cloud at the working rate, re-centred on the floor.
#[derive(Debug, Clone)]
pub struct Cloud {
    pub frames: usize,
    pub joints: usize,
    /// Joints padded with zero-weight entries to a multiple of [`LANES`], the row stride.
    stride: usize,
    /// The floor offset subtracted from x and z (metres).
    pub centre: (f64, f64),
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// Joint-major copies (`xt[j * frames + f]`) for the row-at-a-time pair products.
    xt: Vec<f64>,
    yt: Vec<f64>,
    zt: Vec<f64>,
    /// Weights per joint.
    w: Vec<f64>,
    /// Weighted copies (w·x …) for the pair products.
    wx: Vec<f64>,
    wy: Vec<f64>,
    wz: Vec<f64>,
    /// Prefix sums over frames of Σw·x, Σw·z, Σw(x²+z²), Σw·y²: window sums in O(1).
    pre: Vec<[f64; 4]>,
}

/// Independent partial sums in [`pair`]: floating-point reductions only vectorise when the
/// code keeps separate accumulators (the compiler may not reorder additions itself).
const LANES: usize = 4;

/// A floor transform: rotation θ about +Y then translation (x0, z0), applied to B as
/// x' = x·cosθ + z·sinθ + x0, z' = −x·sinθ + z·cosθ + z0.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FloorTransform {
    pub theta: f64,
    pub x0: f64,
    pub z0: f64,
}

/// A [`FloorTransform`] ready to apply: see [`FloorTransform::applier`].
#[derive(Debug, Clone, Copy)]
pub struct FloorApplier {
    s: f64,
    c: f64,
    x0: f64,
    z0: f64,
}

impl FloorApplier {
    #[inline]
    pub fn apply(&self, x: f64, z: f64) -> (f64, f64) {
        let (s, c) = (self.s, self.c);
        (x * c + z * s + self.x0, -x * s + z * c + self.z0)
    }
}

impl FloorTransform {
    pub const IDENTITY: FloorTransform = FloorTransform {
        theta: 0.0,
        x0: 0.0,
        z0: 0.0,
    };

    pub fn apply(&self, x: f64, z: f64) -> (f64, f64) {
        self.applier().apply(x, z)
    }

    /// The transform with its sine and cosine taken once, for applying it to many points
    /// (bit-identical to [`FloorTransform::apply`]).
    pub fn applier(&self) -> FloorApplier {
        let (s, c) = self.theta.dsin_cos();
        FloorApplier {
            s,
            c,
            x0: self.x0,
            z0: self.z0,
        }
    }

    /// `outer ∘ self`: first self, then outer.
    pub fn then(&self, outer: &FloorTransform) -> FloorTransform {
        self.then_applied(outer, &outer.applier())
    }

    /// [`FloorTransform::then`] with `outer`'s applier at hand (the same result, to the bit).
    pub fn then_applied(&self, outer: &FloorTransform, applier: &FloorApplier) -> FloorTransform {
        let (x0, z0) = applier.apply(self.x0, self.z0);
        FloorTransform {
            theta: self.theta + outer.theta,
            x0,
            z0,
        }
    }

    /// The rotation as a quaternion about +Y (glam's Ry has the same sign convention).
    pub fn rotation(&self) -> glam::DQuat {
        glam::DQuat::from_rotation_y(self.theta)
    }
}

impl Cloud {
    /// `weights`: one per joint (≥ 0, not all zero).
    pub fn new(poses: &Poses, weights: &[f64]) -> Cloud {
        let (frames, joints) = (poses.frames, poses.joints);
        assert_eq!(weights.len(), joints, "one weight per joint");
        let n = (frames * joints).max(1) as f64;
        let (mut cx, mut cz) = (0.0, 0.0);
        for p in &poses.positions {
            cx += p.x as f64;
            cz += p.z as f64;
        }
        let centre = (cx / n, cz / n);
        let stride = joints.div_ceil(LANES) * LANES;
        let mut c = Cloud {
            frames,
            joints,
            stride,
            centre,
            xt: vec![0.0; frames * joints],
            yt: vec![0.0; frames * joints],
            zt: vec![0.0; frames * joints],
            w: weights.to_vec(),
            x: Vec::with_capacity(frames * joints),
            y: Vec::with_capacity(frames * joints),
            z: Vec::with_capacity(frames * joints),
            wx: Vec::with_capacity(frames * joints),
            wy: Vec::with_capacity(frames * joints),
            wz: Vec::with_capacity(frames * joints),
            pre: Vec::with_capacity(frames + 1),
        };
        let mut acc = [0.0f64; 4];
        c.pre.push(acc);
        for f in 0..frames {
            for (j, &w) in weights.iter().enumerate() {
                let p = poses.positions[f * joints + j];
                let (x, y, z) = (p.x as f64 - centre.0, p.y as f64, p.z as f64 - centre.1);
                c.x.push(x);
                c.y.push(y);
                c.z.push(z);
                c.xt[j * frames + f] = x;
                c.yt[j * frames + f] = y;
                c.zt[j * frames + f] = z;
                c.wx.push(w * x);
                c.wy.push(w * y);
                c.wz.push(w * z);
                acc[0] += w * x;
                acc[1] += w * z;
                acc[2] += w * (x * x + z * z);
                acc[3] += w * y * y;
            }
            for v in [
                &mut c.x, &mut c.y, &mut c.z, &mut c.wx, &mut c.wy, &mut c.wz,
            ] {
                v.resize((f + 1) * stride, 0.0);
            }
            c.pre.push(acc);
        }
        c
    }

    /// Σ over frames [a, a+k) of the per-frame sums.
    fn window(&self, a: usize, k: usize) -> [f64; 4] {
        let (hi, lo) = (self.pre[a + k], self.pre[a]);
        [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], hi[3] - lo[3]]
    }

    /// Original (un-centred) position of a joint.
    pub fn position(&self, f: usize, j: usize) -> (f64, f64, f64) {
        let i = f * self.stride + j;
        (
            self.x[i] + self.centre.0,
            self.y[i],
            self.z[i] + self.centre.1,
        )
    }
}

/// Pair products of frame a of A with frame b of B: Σw(xa·xb + za·zb), Σw(xa·zb − xb·za), Σw·ya·yb.
#[inline]
fn pair(a: &Cloud, fa: usize, b: &Cloud, fb: usize) -> [f64; 3] {
    let n = a.stride;
    let (ia, ib) = (fa * n, fb * n);
    let (wxa, wza, wya) = (&a.wx[ia..ia + n], &a.wz[ia..ia + n], &a.wy[ia..ia + n]);
    let (xb, zb, yb) = (&b.x[ib..ib + n], &b.z[ib..ib + n], &b.y[ib..ib + n]);
    let (mut dot, mut cross, mut yy) = ([0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES]);
    for q in (0..n).step_by(LANES) {
        for l in 0..LANES {
            let (wx, wz, x, z) = (wxa[q + l], wza[q + l], xb[q + l], zb[q + l]);
            dot[l] += wx * x + wz * z;
            cross[l] += wx * z - wz * x;
            yy[l] += wya[q + l] * yb[q + l];
        }
    }
    let sum = |v: [f64; LANES]| (v[0] + v[1]) + (v[2] + v[3]);
    [sum(dot), sum(cross), sum(yy)]
}

/// The closed-form minimum and its transform, from window sums (`wsum` = k·Σw).
#[inline]
fn closed_form(wa: [f64; 4], wb: [f64; 4], s: [f64; 3], wsum: f64) -> DistanceTerms {
    let big_a = s[1] - (wa[0] * wb[1] - wb[0] * wa[1]) / wsum;
    let big_b = s[0] - (wa[0] * wb[0] + wa[1] * wb[1]) / wsum;
    let sa = wa[2] - (wa[0] * wa[0] + wa[1] * wa[1]) / wsum;
    let sb = wb[2] - (wb[0] * wb[0] + wb[1] * wb[1]) / wsum;
    let y = wa[3] + wb[3] - 2.0 * s[2];
    let d = (y + sa + sb - 2.0 * (big_a * big_a + big_b * big_b).sqrt()).max(0.0);
    DistanceTerms {
        y,
        sa,
        sb,
        big_a,
        big_b,
        w: wsum,
        d,
    }
}

/// The terms of the closed form for one window pair (`docs/algorithms.md` §2, with every sum
/// over the window pair's points in centred coordinates): D = Y + Sa + Sb − 2·√(A² + B²),
/// clamped at 0, over the total weight W.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct DistanceTerms {
    /// Σ w·(ya − yb)²: what no floor motion can change.
    pub y: f64,
    /// Each window's weighted spread on the floor about its weighted centroid.
    pub sa: f64,
    pub sb: f64,
    /// The cross terms whose angle is θ = atan2(A, B).
    pub big_a: f64,
    pub big_b: f64,
    /// W = k·Σ w.
    pub w: f64,
    pub d: f64,
}

/// D's terms, its RMS (m) and the aligning transform (in the clips' original coordinates) for
/// one window pair: A's window from frame `i`, B's ending at frame `j`.
pub fn explained(
    a: &Cloud,
    b: &Cloud,
    k: usize,
    weight_sum: f64,
    i: usize,
    j: usize,
) -> (DistanceTerms, f64, FloorTransform) {
    aligned(a, b, k, weight_sum, i, j, window_sums(a, b, k, i, j))
}

/// The pair products of a block, kept for the window sums of its local minima: one frame of A
/// (from `r0`) against every frame of B per row.
pub struct Products {
    r0: usize,
    nb: usize,
    d: Vec<f64>,
    c: Vec<f64>,
    y: Vec<f64>,
}

impl Products {
    /// The pair sums of A's window from frame `i` against B's window ending at frame `j`
    /// (the terms [`aligned`] takes), if this block holds them.
    pub fn sums(&self, i: usize, j: usize, k: usize) -> Option<[f64; 3]> {
        let rows = self.d.len() / self.nb.max(1);
        if i < self.r0 || i + k > self.r0 + rows || j + 1 < k || j >= self.nb {
            return None;
        }
        Some(self.diagonal(i - self.r0, j + 1 - k, k))
    }

    /// Σ_t P[pr + t][s + t] over t < k: product row `pr` (from `r0`), B-window start `s`.
    fn diagonal(&self, pr: usize, s: usize, k: usize) -> [f64; 3] {
        let mut w = [0.0; 3];
        for t in 0..k {
            let at = (pr + t) * self.nb + s + t;
            w[0] += self.d[at];
            w[1] += self.c[at];
            w[2] += self.y[at];
        }
        w
    }
}

/// Rows `rows` of the D matrix between two clips as RMS metres, row-major
/// `[rows.len() × b.frames]` (row i at `i − rows.start`); NaN where a window does not fit
/// (i > FA−k or j < k−1). Working in strips of rows, callers never hold N × N. Returns the
/// pair products it summed, for the window sums of local minima (`None` where no window fits).
pub fn distance_block(
    a: &Cloud,
    b: &Cloud,
    k: usize,
    weight_sum: f64,
    rows: std::ops::Range<usize>,
    out: &mut [f32],
) -> Option<Products> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { distance_block_avx2(a, b, k, weight_sum, rows, out) };
    }
    distance_block_on(a, b, k, weight_sum, rows, out)
}

/// [`distance_block`] compiled for AVX2: the products' and the running sums' loops take four
/// f64 a step instead of two. The same operations in the same order (AVX2 brings no fused
/// multiply-add), so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn distance_block_avx2(
    a: &Cloud,
    b: &Cloud,
    k: usize,
    weight_sum: f64,
    rows: std::ops::Range<usize>,
    out: &mut [f32],
) -> Option<Products> {
    distance_block_on(a, b, k, weight_sum, rows, out)
}

/// The body of [`distance_block`], inlined into each build of it.
#[inline(always)]
fn distance_block_on(
    a: &Cloud,
    b: &Cloud,
    k: usize,
    weight_sum: f64,
    rows: std::ops::Range<usize>,
    out: &mut [f32],
) -> Option<Products> {
    let (na, nb) = (a.frames, b.frames);
    assert_eq!(
        out.len(),
        rows.len() * nb,
        "one output row per requested row"
    );
    assert!(rows.end <= na, "rows inside clip A");
    out.fill(f32::NAN);
    let row0 = rows.start;
    if k == 0 || na < k || nb < k {
        return None;
    }
    let wsum = k as f64 * weight_sum;
    let inv = 1.0 / wsum;
    let last_i = na - k; // rows with a full A window
    let (r0, r1) = (rows.start, rows.end.min(last_i + 1));
    if r0 >= r1 {
        return None;
    }
    // P: the pair products of A's frames r0 … r1+k−2 with every frame of B.
    let prows = r1 - r0 + k - 1;
    let mut pd = vec![0.0f64; prows * nb];
    let mut pc = vec![0.0f64; prows * nb];
    let mut py = vec![0.0f64; prows * nb];
    let joints = LiveJoints::new(a);
    for pr in 0..prows {
        let at = pr * nb..(pr + 1) * nb;
        let mut row = ProductRow {
            d: &mut pd[at.clone()],
            c: &mut pc[at.clone()],
            y: &mut py[at],
        };
        row.add(a, r0 + pr, b, &joints);
    }
    // Window sums W_i[s] = Σ_t P[i+t][s+t] for B-window starts s, row by row:
    // W_i[s] = W_{i−1}[s−1] + P[i+k−1][s+k−1] − P[i−1][s−1] (a running sum along each diagonal).
    let ns = nb - k + 1;
    let p = Products {
        r0,
        nb,
        d: pd,
        c: pc,
        y: py,
    };
    let (pd, pc, py) = (&p.d, &p.c, &p.y);
    let direct = |pr: usize, s: usize| p.diagonal(pr, s, k);
    let mut cur = vec![[0.0f64; 3]; ns];
    let mut prev = vec![[0.0f64; 3]; ns];
    let wb: Vec<Terms> = (0..ns).map(|s| Terms::of(b.window(s, k), inv)).collect();
    for i in r0..r1 {
        let pr = i - r0;
        if pr == 0 {
            for (s, c) in cur.iter_mut().enumerate() {
                *c = direct(0, s);
            }
        } else {
            std::mem::swap(&mut cur, &mut prev);
            cur[0] = direct(pr, 0);
            let (add, sub) = ((pr + k - 1) * nb + k - 1, (pr - 1) * nb);
            for s in 1..ns {
                let (o, n) = (prev[s - 1], add + s);
                let m = sub + s - 1;
                cur[s] = [
                    o[0] + pd[n] - pd[m],
                    o[1] + pc[n] - pc[m],
                    o[2] + py[n] - py[m],
                ];
            }
        }
        let wa = Terms::of(a.window(i, k), inv);
        let at = (i - row0) * nb;
        let row = &mut out[at + k - 1..at + nb];
        for ((o, w), c) in row.iter_mut().zip(&wb).zip(&cur) {
            *o = (wa.distance(w, c, inv) * inv).sqrt() as f32;
        }
    }
    Some(p)
}

/// A window's per-frame sums with the centring terms taken once: x̄ = ΣwX, z̄ = ΣwZ,
/// s = Σw(x²+z²) − (x̄² + z̄²)/W, yy = Σw·y².
#[derive(Clone, Copy)]
struct Terms {
    x: f64,
    z: f64,
    s: f64,
    yy: f64,
}

impl Terms {
    #[inline]
    fn of(w: [f64; 4], inv: f64) -> Terms {
        Terms {
            x: w[0],
            z: w[1],
            s: w[2] - (w[0] * w[0] + w[1] * w[1]) * inv,
            yy: w[3],
        }
    }

    /// The closed-form minimum Σw|a − T(b)|² from this (A's) window, B's and their pair sums.
    #[inline]
    fn distance(&self, b: &Terms, p: &[f64; 3], inv: f64) -> f64 {
        let big_a = p[1] - (self.x * b.z - b.x * self.z) * inv;
        let big_b = p[0] - (self.x * b.x + self.z * b.z) * inv;
        let y = self.yy + b.yy - 2.0 * p[2];
        (y + self.s + b.s - 2.0 * (big_a * big_a + big_b * big_b).sqrt()).max(0.0)
    }
}

/// The joints of A with a weight (the others add nothing to any product).
struct LiveJoints(Vec<usize>);

impl LiveJoints {
    fn new(a: &Cloud) -> LiveJoints {
        LiveJoints((0..a.joints).filter(|&q| a.w[q] != 0.0).collect())
    }
}

/// One row of the pair products P (one A frame against every B frame).
struct ProductRow<'a> {
    d: &'a mut [f64],
    c: &'a mut [f64],
    y: &'a mut [f64],
}

impl ProductRow<'_> {
    /// Adds A frame `fa`'s products with every B frame, a joint at a time: the inner loop
    /// runs over B's frames (joint-major copies), has no reduction and vectorises. (Four
    /// joints a pass were no faster natively and slower in WebAssembly, whose registers spill.)
    #[inline(always)]
    fn add(&mut self, a: &Cloud, fa: usize, b: &Cloud, joints: &LiveJoints) {
        let nb = b.frames;
        let (d, c, y) = (&mut self.d[..nb], &mut self.c[..nb], &mut self.y[..nb]);
        for &q in &joints.0 {
            let at = fa * a.stride + q;
            let (wx, wz, wy) = (a.wx[at], a.wz[at], a.wy[at]);
            let (xt, zt, yt) = (
                &b.xt[q * nb..(q + 1) * nb],
                &b.zt[q * nb..(q + 1) * nb],
                &b.yt[q * nb..(q + 1) * nb],
            );
            for n in 0..nb {
                let (x, z) = (xt[n], zt[n]);
                d[n] += wx * x + wz * z;
                c[n] += wx * z - wz * x;
                y[n] += wy * yt[n];
            }
        }
    }
}

/// The pair sums of A's window from frame `i` against B's window ending at frame `j`, one
/// frame pair at a time.
pub fn window_sums(a: &Cloud, b: &Cloud, k: usize, i: usize, j: usize) -> [f64; 3] {
    let sb = j + 1 - k;
    let mut s = [0.0; 3];
    for t in 0..k {
        let p = pair(a, i + t, b, sb + t);
        s[0] += p[0];
        s[1] += p[1];
        s[2] += p[2];
    }
    s
}

/// [`explained`] from the window's pair sums `s` = [Σw(xa·xb + za·zb), Σw(xa·zb − xb·za),
/// Σw·ya·yb] (as [`Products::sums`] gives them). The reverse pair (B's window against A's)
/// has the sums [s0, −s1, s2].
pub fn aligned(
    a: &Cloud,
    b: &Cloud,
    k: usize,
    weight_sum: f64,
    i: usize,
    j: usize,
    s: [f64; 3],
) -> (DistanceTerms, f64, FloorTransform) {
    let sb = j + 1 - k;
    let wsum = k as f64 * weight_sum;
    let (wa, wb) = (a.window(i, k), b.window(sb, k));
    let terms = closed_form(wa, wb, s, wsum);
    let (d, big_a, big_b) = (terms.d, terms.big_a, terms.big_b);
    let theta = big_a.datan2(big_b);
    let (sn, cs) = theta.dsin_cos();
    // In centred coordinates: x0 = (X̄a − X̄b·cosθ − Z̄b·sinθ)/W, z0 = (Z̄a + X̄b·sinθ − Z̄b·cosθ)/W.
    let x0c = (wa[0] - wb[0] * cs - wb[1] * sn) / wsum;
    let z0c = (wa[1] + wb[0] * sn - wb[1] * cs) / wsum;
    // Undo the centring: x ↦ R(x − cb) + t + ca.
    let (bx, bz) = b.centre;
    let (rx, rz) = (bx * cs + bz * sn, -bx * sn + bz * cs);
    let t = FloorTransform {
        theta,
        x0: x0c - rx + a.centre.0,
        z0: z0c - rz + a.centre.1,
    };
    (terms, (d / wsum).sqrt(), t)
}

/// The brute-force oracle: for each window pair, find θ, x0, z0 by the closed form, then
/// apply that transform to every point and sum w·|a − T(b)|² explicitly. O(k·J) per entry.
pub fn naive_block(a: &Cloud, b: &Cloud, k: usize, weights: &[f64]) -> Vec<f32> {
    let mut out = vec![f32::NAN; a.frames * b.frames];
    naive_rows(a, b, k, weights, 0..a.frames, &mut out);
    out
}

/// Rows `rows` of [`naive_block`], laid out as [`distance_block`]'s.
pub fn naive_rows(
    a: &Cloud,
    b: &Cloud,
    k: usize,
    weights: &[f64],
    rows: std::ops::Range<usize>,
    out: &mut [f32],
) {
    let (na, nb) = (a.frames, b.frames);
    assert_eq!(
        out.len(),
        rows.len() * nb,
        "one output row per requested row"
    );
    out.fill(f32::NAN);
    let weight_sum: f64 = weights.iter().sum();
    if k == 0 || na < k || nb < k {
        return;
    }
    let row0 = rows.start;
    for i in rows.start..rows.end.min(na - k + 1) {
        for j in k - 1..nb {
            let (_, _, t) = explained(a, b, k, weight_sum, i, j);
            let mut sum = 0.0;
            for s in 0..k {
                for (q, w) in weights.iter().enumerate() {
                    let (xa, ya, za) = a.position(i + s, q);
                    let (xb, yb, zb) = b.position(j + 1 - k + s, q);
                    let (xt, zt) = t.apply(xb, zb);
                    sum += w * ((xa - xt).dpowi(2) + (ya - yb).dpowi(2) + (za - zt).dpowi(2));
                }
            }
            out[(i - row0) * nb + j] = (sum / (k as f64 * weight_sum)).sqrt() as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 build of the block (taken on CPUs that have it) gives the baseline build's
    /// bits: the wasm build and CPUs without AVX2 find the same graph.
    #[test]
    fn the_avx2_block_is_the_baseline_block_to_the_bit() {
        let lib = crate::synth::long_library(20.0, 3);
        let s = &lib.skeleton;
        let poses: Vec<_> = lib.clips[..2]
            .iter()
            .map(|c| crate::fk::forward(s, &crate::fk::local_poses(s, &c.motion)))
            .collect();
        let w: Vec<f64> = (0..poses[0].joints).map(|j| 1.0 + (j % 3) as f64).collect();
        let (a, b) = (Cloud::new(&poses[0], &w), Cloud::new(&poses[1], &w));
        let ws: f64 = w.iter().sum();
        let rows = 3..(a.frames - 2).min(200);
        let mut fast = vec![0f32; rows.len() * b.frames];
        let mut base = fast.clone();
        let pf = distance_block(&a, &b, 10, ws, rows.clone(), &mut fast).unwrap();
        let pb = distance_block_on(&a, &b, 10, ws, rows, &mut base).unwrap();
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fast), bits(&base));
        let bits64 = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits64(&pf.d), bits64(&pb.d));
        assert_eq!(bits64(&pf.c), bits64(&pb.c));
        assert_eq!(bits64(&pf.y), bits64(&pb.y));
        #[cfg(target_arch = "x86_64")]
        if !std::arch::is_x86_feature_detected!("avx2") {
            println!("this CPU has no AVX2: both blocks were the baseline build");
        }
    }
}
