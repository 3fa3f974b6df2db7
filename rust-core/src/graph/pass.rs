//! The distance pass of [`super::analyse`]: D for every ordered clip pair, in strips of rows
//! (never N × N), its local minima under [`MAX_THRESHOLD_CM`] with their floor transforms, and
//! the min-pooled overview image.
//!
//! D is symmetric between the two orders of a clip pair: a transition A_i → B_j compares
//! A[i … i+k−1] with B[j−k+1 … j], and B_{j−k+1} → A_{i+k−1} compares the same two windows
//! (a rigid floor motion preserves distances, so aligning B to A or A to B gives one
//! minimum). So D_BA(j−k+1, i+k−1) = D_AB(i, j), the 3×3 neighbourhoods map onto each other,
//! and each unordered clip pair is computed once: half the work. A clip against itself is
//! computed whole.
//!
//! The strips are independent, so they run in batches on every core where the build has
//! threads ([`crate::par`]); minima are sorted and overview cells min-merged, so the result is
//! bit-identical on any number of threads.

use super::distance::{self, Cloud};
use super::{Candidate, Observer, Overview, MAX_THRESHOLD_CM, OVERVIEW_MAX, STRIP};
use crate::par;

/// The pass's inputs.
pub(super) struct Pass<'a> {
    pub clouds: &'a [Cloud],
    /// First frame of each clip in the concatenated numbering.
    pub offsets: &'a [usize],
    pub weights: &'a [f64],
    pub k: usize,
    /// Within one clip, a jump shorter than this (frames) is trivial.
    pub min_jump: isize,
    pub naive: bool,
}

pub(super) struct PassResult {
    pub minima: Vec<Candidate>,
    pub overview: Overview,
    pub distance_ms: f64,
    pub minima_ms: f64,
}

/// Rows `r0..r1` of the D block of clips `ai` → `bi`.
#[derive(Clone, Copy)]
struct Unit {
    ai: usize,
    bi: usize,
    r0: usize,
    r1: usize,
}

/// A unit's rows of D with one row of margin each side (the 3×3 neighbourhood): rows
/// `s0..s0 + dist.len() / nb`.
struct Strip {
    unit: Unit,
    s0: usize,
    dist: Vec<f32>,
    /// The pair products behind `dist` (none for the brute-force oracle).
    products: Option<distance::Products>,
}

/// A rectangle of overview cells, min-pooled from one strip.
struct Cells {
    row0: usize,
    col0: usize,
    cols: usize,
    values: Vec<f32>,
}

/// Rows per strip: [`STRIP`], fewer against long clips so a strip and its pair products stay
/// within a few megabytes whatever the clip lengths.
fn strip_rows(nb: usize) -> usize {
    ((1usize << 18) / nb.max(1)).clamp(8, STRIP)
}

impl Pass<'_> {
    pub(super) fn run(&self, obs: &mut dyn Observer) -> PassResult {
        let total: usize = self.clouds.iter().map(|c| c.frames).sum();
        let scale = (total as f64 / OVERVIEW_MAX as f64).max(1.0);
        let size = ((total as f64 / scale).ceil() as usize).max(1);
        let mut cells = vec![f32::NAN; size * size];
        let mut units = Vec::new();
        for ai in 0..self.clouds.len() {
            for bi in ai..self.clouds.len() {
                let (na, nb) = (self.clouds[ai].frames, self.clouds[bi].frames);
                let rows = strip_rows(nb);
                let mut r0 = 0;
                while r0 < na {
                    let r1 = (r0 + rows).min(na);
                    units.push(Unit { ai, bi, r0, r1 });
                    r0 = r1;
                }
            }
        }
        let entries = |u: &Unit| (u.r1 - u.r0) * self.clouds[u.bi].frames;
        let all = units.iter().map(entries).sum::<usize>().max(1);
        let (mut distance_ms, mut minima_ms) = (0.0, 0.0);
        let mut minima = Vec::new();
        let mut done = 0;
        // Batches of about a million entries of D a thread: big enough to keep every thread
        // busy, small enough for a progress report every few tenths of a second.
        let per_batch = par::threads() << 20;
        let mut batches = Vec::new();
        let (mut start, mut work) = (0, 0);
        for (n, u) in units.iter().enumerate() {
            work += entries(u);
            if work >= per_batch || n + 1 == units.len() {
                batches.push(&units[start..=n]);
                (start, work) = (n + 1, 0);
            }
        }
        for batch in batches {
            let ts = obs.now_ms();
            let found = par::map_clocked(batch, obs, |u, clock| {
                let t0 = clock();
                let strip = self.strip(u);
                let t1 = clock();
                let (m, c) = self.minima(&strip, scale, size);
                (m, c, t1 - t0, clock() - t1)
            });
            let (mut d, mut m) = (0.0, 0.0);
            for (found, c, dt, mt) in found {
                minima.extend(found);
                for c in &c {
                    c.merge_into(&mut cells, size);
                }
                (d, m) = (d + dt, m + mt);
            }
            // Units on several threads time CPU, not wall: split the batch's wall time in
            // their proportion.
            let wall = obs.now_ms() - ts;
            let share = if d + m > 0.0 { d / (d + m) } else { 1.0 };
            distance_ms += wall * share;
            minima_ms += wall * (1.0 - share);
            done += batch.iter().map(entries).sum::<usize>();
            obs.progress("distance", done as f64 / all as f64);
        }
        // Strip order puts B → A minima (found from A → B strips) out of place.
        minima.sort_unstable_by_key(|c| (c.from, c.i, c.to, c.j));
        minima.shrink_to_fit();
        PassResult {
            minima,
            overview: Overview { size, scale, cells },
            distance_ms,
            minima_ms,
        }
    }

    fn strip(&self, u: &Unit) -> Strip {
        let (a, b) = (&self.clouds[u.ai], &self.clouds[u.bi]);
        let (s0, s1) = (u.r0.saturating_sub(1), (u.r1 + 1).min(a.frames));
        let n = (s1 - s0) * b.frames;
        let mut dist = vec![0f32; n];
        let weight_sum: f64 = self.weights.iter().sum();
        let products = if self.naive {
            distance::naive_rows(a, b, self.k, self.weights, s0..s1, &mut dist);
            None
        } else {
            distance::distance_block(a, b, self.k, weight_sum, s0..s1, &mut dist)
        };
        Strip {
            unit: *u,
            s0,
            dist,
            products,
        }
    }

    /// The strip's local minima under the cap and its overview cells; for a pair of two
    /// clips, also those of the reverse order (see the module's note).
    fn minima(&self, s: &Strip, scale: f64, size: usize) -> (Vec<Candidate>, Vec<Cells>) {
        let u = &s.unit;
        let (a, b) = (&self.clouds[u.ai], &self.clouds[u.bi]);
        let nb = b.frames;
        let k = self.k;
        let weight_sum: f64 = self.weights.iter().sum();
        let cap = (MAX_THRESHOLD_CM / 100.0) as f32;
        let both = u.ai != u.bi;
        let cell = |f: usize| ((f as f64 / scale) as usize).min(size - 1);
        let (oa, ob) = (self.offsets[u.ai], self.offsets[u.bi]);
        // Forward: entry (i, j) at cell (oa + i, ob + j); reverse: at (ob + j−k+1, oa + i+k−1).
        let mut fwd = Cells::new(
            cell(oa + u.r0),
            cell(oa + u.r1 - 1),
            cell(ob),
            cell(ob + nb - 1),
        );
        // The rows with an A window are those up to na − k; a last strip may hold none.
        let windowed = u.r0..u.r1.min((a.frames + 1).saturating_sub(k));
        let mut rev = Cells::new(
            cell(ob),
            cell(ob + nb - 1),
            cell(oa + windowed.start + k - 1),
            cell(oa + windowed.end.max(windowed.start + 1) + k - 2),
        );
        // Runs of columns that share a cell, each way: min-pool a run at once.
        let runs = |of: &dyn Fn(usize) -> usize| {
            let mut runs: Vec<(usize, usize, usize)> = Vec::new();
            for j in 0..nb {
                match runs.last_mut() {
                    Some(r) if r.0 == of(j) => r.2 = j + 1,
                    _ => runs.push((of(j), j, j + 1)),
                }
            }
            runs
        };
        let fwd_runs = runs(&|j| cell(ob + j));
        // Entries with j < k − 1 are NaN (no window): their cell does not matter.
        let rev_runs = runs(&|j| cell(ob + (j + 1).max(k) - k));
        // The window sums from the strip's own products, else summed again (the oracle).
        let sums = |i: usize, j: usize| {
            s.products
                .as_ref()
                .and_then(|p| p.sums(i, j, k))
                .unwrap_or_else(|| distance::window_sums(a, b, k, i, j))
        };
        let mut found = Vec::new();
        for i in u.r0..u.r1 {
            let r = i - s.s0;
            let row = &s.dist[r * nb..(r + 1) * nb];
            let pool = |&(_, j0, j1): &(usize, usize, usize)| {
                row[j0..j1].iter().fold(f32::NAN, |m, &v| m.min(v))
            };
            let fwd_row = cell(oa + i);
            for run in &fwd_runs {
                fwd.min(fwd_row, run.0, pool(run));
            }
            if both && windowed.contains(&i) {
                let rev_col = cell(oa + i + k - 1);
                for run in &rev_runs {
                    rev.min(run.0, rev_col, pool(run));
                }
            }
            for (j, &v) in row.iter().enumerate() {
                if v.is_nan() {
                    continue;
                }
                // Both orders need v no larger than its row neighbours: test that first.
                if v >= cap || (j > 0 && row[j - 1] < v) || (j + 1 < nb && row[j + 1] < v) {
                    continue;
                }
                let trivial = !both
                    && (j as isize - (i as isize + k as isize - 1)).abs() < self.min_jump.max(1);
                let [own, reverse] = local_min(&s.dist, nb, v, r, j);
                let (fwd_min, rev_min) = (own && !trivial, reverse && both);
                if !(fwd_min || rev_min) {
                    continue;
                }
                let w = sums(i, j);
                if fwd_min {
                    let (rms, transform) = distance::aligned(a, b, k, weight_sum, i, j, w);
                    found.push(Candidate {
                        from: u.ai,
                        i,
                        to: u.bi,
                        j,
                        rms,
                        transform,
                    });
                }
                if rev_min {
                    let (ri, rj) = (j + 1 - k, i + k - 1);
                    let w = [w[0], -w[1], w[2]];
                    let (rms, transform) = distance::aligned(b, a, k, weight_sum, ri, rj, w);
                    found.push(Candidate {
                        from: u.bi,
                        i: ri,
                        to: u.ai,
                        j: rj,
                        rms,
                        transform,
                    });
                }
            }
        }
        let mut cells = vec![fwd];
        if both {
            cells.push(rev);
        }
        (found, cells)
    }
}

impl Cells {
    /// Cells `row0..=row1` × `col0..=col1`, empty.
    fn new(row0: usize, row1: usize, col0: usize, col1: usize) -> Cells {
        let cols = col1 + 1 - col0;
        Cells {
            row0,
            col0,
            cols,
            values: vec![f32::NAN; (row1 + 1 - row0) * cols],
        }
    }

    /// Lowers a cell to `v` (NaN: no value, changes nothing).
    #[inline]
    fn min(&mut self, row: usize, col: usize, v: f32) {
        if v.is_nan() {
            return;
        }
        let c = &mut self.values[(row - self.row0) * self.cols + col - self.col0];
        if c.is_nan() || v < *c {
            *c = v;
        }
    }

    fn merge_into(&self, cells: &mut [f32], size: usize) {
        for (r, row) in self.values.chunks(self.cols).enumerate() {
            let at = (self.row0 + r) * size + self.col0;
            for (cell, &v) in cells[at..at + self.cols].iter_mut().zip(row) {
                if cell.is_nan() || v < *cell {
                    *cell = v;
                }
            }
        }
    }
}

/// Whether v at (r, j) of a strip is a minimum in its 3×3 neighbourhood, for the strip's own
/// matrix and for the reverse pair's, where a neighbour at (dr, dj) sits at (dj, dr). Ties go
/// to the first in each matrix's row-major order, so a flat valley yields one candidate, not
/// many. One pass over the neighbours answers both.
fn local_min(strip: &[f32], nb: usize, v: f32, r: usize, j: usize) -> [bool; 2] {
    let rows = strip.len() / nb;
    let [mut own, mut reverse] = [true, true];
    for dr in -1isize..=1 {
        let rr = r as isize + dr;
        if rr < 0 || rr >= rows as isize {
            continue;
        }
        let row = &strip[rr as usize * nb..(rr as usize + 1) * nb];
        for dj in -1isize..=1 {
            let jj = j as isize + dj;
            if (dr == 0 && dj == 0) || jj < 0 || jj >= nb as isize {
                continue;
            }
            let w = row[jj as usize];
            // NaN compares false both ways: never beats v.
            if w < v {
                return [false, false];
            }
            if w == v {
                own &= !(dr < 0 || (dr == 0 && dj < 0));
                reverse &= !(dj < 0 || (dj == 0 && dr < 0));
                if !(own || reverse) {
                    return [false, false];
                }
            }
        }
    }
    [own, reverse]
}
