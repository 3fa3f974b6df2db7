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
//! The strips are independent, so they run in batches: on every core where the build has
//! threads ([`crate::par`]), and in the page on several workers, each holding the pass made
//! again from its [`PassInput`] bytes and answering batches with [`BatchResult`] bytes.
//! Minima are sorted and overview cells min-merged, so the result is bit-identical on any
//! number of threads or workers.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §3–§4.

use super::distance::{self, Cloud};
use super::{Candidate, GraphError, Observer, Overview, MAX_THRESHOLD_CM, OVERVIEW_MAX, STRIP};
use crate::fk::Poses;
use crate::par;
use crate::wire::{decode, encode};
use serde::{Deserialize, Serialize};

/// The distance pass over a set of clips: its inputs, cut into units (strips of rows) and
/// batches of units.
pub struct DistancePass {
    clouds: Vec<Cloud>,
    /// First frame of each clip in the concatenated numbering.
    offsets: Vec<usize>,
    weights: Vec<f64>,
    k: usize,
    /// Within one clip, a jump shorter than this (frames) is trivial.
    min_jump: isize,
    naive: bool,
    units: Vec<Unit>,
    /// Units `batches[b]` make batch b.
    batches: Vec<std::ops::Range<usize>>,
    /// Frames per overview cell, and cells a side.
    scale: f64,
    size: usize,
}

/// What another worker needs to make the same [`DistancePass`]: each clip's joint positions
/// (its cloud is made from them there, to the bit as here) and the pass's settings.
#[derive(Serialize, Deserialize)]
pub struct PassInput {
    /// Per clip: frames, joints, then x, y, z per joint per frame.
    clips: Vec<(usize, usize, Vec<f32>)>,
    offsets: Vec<usize>,
    weights: Vec<f64>,
    k: usize,
    min_jump: isize,
    naive: bool,
}

/// One batch's minima and overview cells, with the time its units took (ms, their own
/// clocks: a share of work, not wall time).
#[derive(Serialize, Deserialize)]
pub struct BatchResult {
    batch: usize,
    minima: Vec<Candidate>,
    cells: Vec<Cells>,
    distance_ms: f64,
    minima_ms: f64,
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
#[derive(Serialize, Deserialize)]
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

/// Entries of D in a batch: about a million, small enough for a progress report every few
/// tenths of a second and for the page's workers to share the pass evenly. The cut does not
/// depend on the threads, so a pass made again elsewhere has the same batches.
const BATCH_ENTRIES: usize = 1 << 20;

impl PassInput {
    pub fn to_bytes(&self) -> Result<Vec<u8>, GraphError> {
        encode("distance pass", self)
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<PassInput, GraphError> {
        decode("distance pass", bytes)
    }
}

impl BatchResult {
    pub fn to_bytes(&self) -> Result<Vec<u8>, GraphError> {
        encode("distance batch", self)
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<BatchResult, GraphError> {
        decode("distance batch", bytes)
    }

    /// The batch it answers.
    pub fn batch(&self) -> usize {
        self.batch
    }
}

impl DistancePass {
    pub(super) fn new(
        clouds: Vec<Cloud>,
        offsets: Vec<usize>,
        weights: Vec<f64>,
        k: usize,
        min_jump: isize,
        naive: bool,
    ) -> DistancePass {
        let total: usize = clouds.iter().map(|c| c.frames).sum();
        let scale = (total as f64 / OVERVIEW_MAX as f64).max(1.0);
        let size = ((total as f64 / scale).ceil() as usize).max(1);
        let mut units = Vec::new();
        for ai in 0..clouds.len() {
            for bi in ai..clouds.len() {
                let (na, nb) = (clouds[ai].frames, clouds[bi].frames);
                let rows = strip_rows(nb);
                let mut r0 = 0;
                while r0 < na {
                    let r1 = (r0 + rows).min(na);
                    units.push(Unit { ai, bi, r0, r1 });
                    r0 = r1;
                }
            }
        }
        let per_batch = BATCH_ENTRIES;
        let mut batches = Vec::new();
        let (mut start, mut work) = (0, 0);
        for (n, u) in units.iter().enumerate() {
            work += (u.r1 - u.r0) * clouds[u.bi].frames;
            if work >= per_batch || n + 1 == units.len() {
                batches.push(start..n + 1);
                (start, work) = (n + 1, 0);
            }
        }
        DistancePass {
            clouds,
            offsets,
            weights,
            k,
            min_jump,
            naive,
            units,
            batches,
            scale,
            size,
        }
    }

    /// The pass another worker makes from [`PassInput`] bytes: its clouds made from the same
    /// positions, so every batch it runs gives what this one would.
    pub fn from_bytes(bytes: &[u8]) -> Result<DistancePass, GraphError> {
        let input = PassInput::from_bytes(bytes)?;
        let wire = |why: &str| GraphError::Wire {
            what: "distance pass",
            why: why.into(),
        };
        if input.offsets.len() != input.clips.len() {
            return Err(wire("one offset per clip"));
        }
        let mut clouds = Vec::with_capacity(input.clips.len());
        for (frames, joints, xyz) in &input.clips {
            if xyz.len() != frames * joints * 3 || *joints != input.weights.len() {
                return Err(wire("positions and weights do not match the clip's size"));
            }
            let poses = Poses {
                fps: 0.0,
                frames: *frames,
                joints: *joints,
                positions: xyz
                    .chunks_exact(3)
                    .map(|p| glam::Vec3::new(p[0], p[1], p[2]))
                    .collect(),
                rotations: Vec::new(),
            };
            clouds.push(Cloud::new(&poses, &input.weights));
        }
        Ok(DistancePass::new(
            clouds,
            input.offsets,
            input.weights,
            input.k,
            input.min_jump,
            input.naive,
        ))
    }

    /// The pass for another worker ([`DistancePass::from_bytes`]): `poses`, each clip's at the
    /// working rate (the clouds were made from them), and this pass's settings.
    pub(super) fn to_bytes(&self, poses: &[&Poses]) -> Result<Vec<u8>, GraphError> {
        let clips = poses
            .iter()
            .map(|p| {
                let xyz = p.positions.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
                (p.frames, p.joints, xyz)
            })
            .collect();
        PassInput {
            clips,
            offsets: self.offsets.clone(),
            weights: self.weights.clone(),
            k: self.k,
            min_jump: self.min_jump,
            naive: self.naive,
        }
        .to_bytes()
    }

    /// Batches of the pass (each a few strips; run them anywhere, in any order).
    pub fn batches(&self) -> usize {
        self.batches.len()
    }

    /// Entries of D in batch `b` (for progress in proportion to work).
    pub fn batch_entries(&self, b: usize) -> usize {
        self.units[self.batches[b].clone()]
            .iter()
            .map(|u| self.entries(u))
            .sum()
    }

    fn entries(&self, u: &Unit) -> usize {
        (u.r1 - u.r0) * self.clouds[u.bi].frames
    }

    /// Batch `b`: its strips on every thread where there are threads.
    pub fn run_batch(&self, b: usize, obs: &mut dyn Observer) -> BatchResult {
        self.run_batches(b..b + 1, obs)
            .pop()
            .expect("one batch run")
    }

    /// Batches `bs`, their strips all on every thread at once where there are threads.
    fn run_batches(&self, bs: std::ops::Range<usize>, obs: &mut dyn Observer) -> Vec<BatchResult> {
        let first = self.batches[bs.start].start;
        let units = &self.units[first..self.batches[bs.end - 1].end];
        let mut found = par::map_clocked(units, obs, |u, clock| {
            let t0 = clock();
            let strip = self.strip(u);
            let t1 = clock();
            let (m, c) = self.minima(&strip);
            (m, c, t1 - t0, clock() - t1)
        })
        .into_iter();
        bs.map(|batch| {
            let mut result = BatchResult {
                batch,
                minima: Vec::new(),
                cells: Vec::new(),
                distance_ms: 0.0,
                minima_ms: 0.0,
            };
            for (m, c, dt, mt) in found.by_ref().take(self.batches[batch].len()) {
                result.minima.extend(m);
                result.cells.extend(c);
                result.distance_ms += dt;
                result.minima_ms += mt;
            }
            result
        })
        .collect()
    }

    /// The whole pass from its batches' results (any order, each batch once), `wall_ms` the
    /// wall time they took, split between distance and minima in proportion to their work.
    pub(super) fn merge(
        &self,
        results: Vec<BatchResult>,
        wall_ms: f64,
    ) -> Result<PassResult, GraphError> {
        let mut seen = vec![false; self.batches.len()];
        for r in &results {
            match seen.get_mut(r.batch) {
                Some(s) if !*s => *s = true,
                _ => {
                    return Err(GraphError::Wire {
                        what: "distance batch",
                        why: format!("batch {} is not one of this pass's or came twice", r.batch),
                    })
                }
            }
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(GraphError::Wire {
                what: "distance pass",
                why: format!("batch {missing} has no result"),
            });
        }
        // A batch's result may come from another worker's bytes: each part must fit this pass
        // before it is merged (a block inside the overview, a minimum between real frames).
        for r in &results {
            let bad = |why: String| GraphError::Wire {
                what: "distance batch",
                why: format!("batch {}: {why}", r.batch),
            };
            for c in &r.cells {
                let rows = c.values.len().checked_div(c.cols).unwrap_or(0);
                let fits = c.cols > 0
                    && c.values.len() % c.cols == 0
                    && c.col0.checked_add(c.cols).is_some_and(|e| e <= self.size)
                    && c.row0.checked_add(rows).is_some_and(|e| e <= self.size);
                if !fits {
                    return Err(bad(format!(
                        "a block of overview cells ({} values, {} columns at row {}, column {}) \
                         does not fit the {} × {} overview",
                        c.values.len(),
                        c.cols,
                        c.row0,
                        c.col0,
                        self.size,
                        self.size
                    )));
                }
            }
            for m in &r.minima {
                let frames = |c: usize| self.clouds.get(c).map(|x| x.frames);
                let fits = frames(m.from).is_some_and(|n| m.i < n)
                    && frames(m.to).is_some_and(|n| m.j < n)
                    && m.rms.is_finite()
                    && m.rms >= 0.0
                    && [m.transform.theta, m.transform.x0, m.transform.z0]
                        .iter()
                        .all(|v| v.is_finite());
                if !fits {
                    return Err(bad(format!(
                        "a minimum (clip {} frame {} → clip {} frame {}) is not between frames \
                         of this pass's clips, or its distance or alignment is not finite",
                        m.from, m.i, m.to, m.j
                    )));
                }
            }
        }
        let mut cells = vec![f32::NAN; self.size * self.size];
        let (mut d, mut m) = (0.0, 0.0);
        let mut minima = Vec::with_capacity(results.iter().map(|r| r.minima.len()).sum());
        for r in results {
            for c in &r.cells {
                c.merge_into(&mut cells, self.size);
            }
            minima.extend(r.minima);
            (d, m) = (d + r.distance_ms, m + r.minima_ms);
        }
        // Strip order puts B → A minima (found from A → B strips) out of place, and batches
        // may come in any order: one sort puts every minimum in place.
        minima.sort_unstable_by_key(|c| (c.from, c.i, c.to, c.j));
        let share = if d + m > 0.0 { d / (d + m) } else { 1.0 };
        Ok(PassResult {
            minima,
            overview: Overview {
                size: self.size,
                scale: self.scale,
                cells,
            },
            distance_ms: wall_ms * share,
            minima_ms: wall_ms * (1.0 - share),
        })
    }

    /// The whole pass here, batch by batch, reporting progress.
    pub(super) fn run(&self, obs: &mut dyn Observer) -> PassResult {
        let ts = obs.now_ms();
        let all = self
            .units
            .iter()
            .map(|u| self.entries(u))
            .sum::<usize>()
            .max(1);
        let mut done = 0;
        let mut results = Vec::with_capacity(self.batches.len());
        // A batch a thread at a time.
        let step = par::threads();
        for b0 in (0..self.batches.len()).step_by(step) {
            let bs = b0..(b0 + step).min(self.batches.len());
            done += bs.clone().map(|b| self.batch_entries(b)).sum::<usize>();
            results.extend(self.run_batches(bs, obs));
            obs.progress("distance", done as f64 / all as f64);
        }
        let wall = obs.now_ms() - ts;
        self.merge(results, wall)
            .expect("every batch run here once")
    }

    fn strip(&self, u: &Unit) -> Strip {
        let (a, b) = (&self.clouds[u.ai], &self.clouds[u.bi]);
        let (s0, s1) = (u.r0.saturating_sub(1), (u.r1 + 1).min(a.frames));
        let n = (s1 - s0) * b.frames;
        let mut dist = vec![0f32; n];
        let weight_sum: f64 = self.weights.iter().sum();
        let products = if self.naive {
            distance::naive_rows(a, b, self.k, &self.weights, s0..s1, &mut dist);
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
    fn minima(&self, s: &Strip) -> (Vec<Candidate>, Vec<Cells>) {
        let (scale, size) = (self.scale, self.size);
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
                    let (_, rms, transform) = distance::aligned(a, b, k, weight_sum, i, j, w);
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
                    let (_, rms, transform) = distance::aligned(b, a, k, weight_sum, ri, rj, w);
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
