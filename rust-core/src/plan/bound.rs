//! A lower bound on the deviation a walk has still to pay, from where the motion graph can take
//! the root (its reachable sets) and where the path can put the compared point.
//!
//! Branch and bound cuts a walk when its f plus a lower bound on what the rest of the horizon
//! must add reaches the best walk's f. The bound this module computes is admissible (never
//! above the true least cost of any way on), so cutting with it loses nothing.
//!
//! **The reachable sets.** For every node n of the [`PlanGraph`] and every frame j = 1 … F of
//! whatever walk leaves it, [`Reach`] holds the support function of the set of root floor
//! positions the walk can be at: h(n, j, u) = max over walks from n of u · (p_j − o_n), where
//! p_j is frame j (frame 1 is the first frame of the next edge) in n's own coordinates, o_n is
//! n's first frame and u runs over [`DIRECTIONS`] unit directions. One dynamic programme over j
//! fills it: an edge's own frames give h directly; past its end, the successor's h, turned by
//! the edge's floor rotation and moved by its translation. A turned direction falls between two
//! sampled ones, and the value there is bounded by the corner of the two half-planes those give
//! (h(u) ≤ (h(u₁)·sin(φ₂−φ) + h(u₂)·sin(φ−φ₁)) / sin(φ₂−φ₁)), so the table only ever
//! over-states reach. Beside it, the least and most floor arc a walk can cover by frame j.
//!
//! **The bound.** A walk at node n, placed by P, with compared arc s* = `ahead` and arc `arc`:
//! frame j's compared arc lies in [lo_j, hi_j], with lo_j = max(arc + least arc to j,
//! lo_{j−1} + pace) and hi_j = max(arc + first step + most arc to j, hi_{j−1} + pace) (the
//! pace floor of [`super::Target`]), so its compared point lies on that piece of the path.
//! Across and along the tangent line at the piece's middle, the piece spans two intervals; the
//! reachable set, placed by P, spans the intervals its support function gives. The gaps between
//! them, if any, are lower bounds on the frame's deviation across and along the line, and
//! √(gap² + gap²) on the deviation itself. A second, longitudinal bound uses that a root can
//! not gain on its compared point along the path's tangent at the present compared point q₀
//! more than the path bends away from that tangent (the root's progress along a line is at
//! most its arc, the compared point's at least its arc less the path's bending): a walk that
//! lags its compared point keeps the lag on a straight path. The frame's bound is the larger
//! of the two, and the walk's is their sum over the frames it will surely still count.
//!
//! Cost: the tables take nodes × F × out-edges × [`DIRECTIONS`] operations once per graph and
//! horizon; a bound takes a few operations per frame and stops as soon as it reaches what the
//! caller needs to cut.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §11.

use super::{FloorPath, GoalRegion, PlanGraph, STOP_NEAR_END};
use crate::graph::distance::FloorTransform;
use crate::num::Det;
use std::f64::consts::TAU;

/// Directions the support functions are sampled at (a multiple of 4, so that a direction, its
/// opposite and its two normals share one interpolation).
pub const DIRECTIONS: usize = 32;
const STEP: f64 = TAU / DIRECTIONS as f64;

/// The reachable sets of a [`PlanGraph`] over the next `frames` frames of any walk, and the arc
/// a walk can cover in them.
#[derive(Debug, Clone)]
pub struct Reach {
    frames: usize,
    /// h[(n·(frames+1) + j)·DIRECTIONS + k], rounded up to f32.
    support: Vec<f32>,
    /// o_n: the first frame of node n's first out-edge, in n's coordinates.
    origin: Vec<(f64, f64)>,
    /// [n·(frames+1) + j]: least and most arc from frame 1 to frame j (rounded outward).
    arcs: Vec<(f32, f32)>,
    /// The longest step from a walk's last frame into the first frame of the next edge.
    first_step: f64,
    /// Nodes with no way out: no walk from them completes a horizon.
    dead_end: Vec<bool>,
    /// How far the first frames of a node's out-edges lie from its origin (m).
    spread: Vec<f64>,
    weights: Vec<(f64, f64)>,
}

/// The interpolation of a turned direction: direction k maps to the sampled directions
/// (k + shift) and (k + shift + 1), weighted w1 and w2.
#[derive(Debug, Clone, Copy)]
struct Turn {
    shift: usize,
    w1: f64,
    w2: f64,
}

impl Turn {
    /// For a heading φ (radians): the sampled directions around it and their weights.
    fn of(phi: f64) -> Turn {
        let x = phi.rem_euclid(TAU) / STEP;
        let k = x.floor();
        let (w1, w2) = wedge(x - k);
        Turn {
            shift: (k as usize) % DIRECTIONS,
            w1,
            w2,
        }
    }
}

/// The wedge weights (w1, w2) for a heading a fraction `frac` of the way from one sampled
/// direction to the next: h ≤ w1·h(k) + w2·h(k+1) (see the module docs).
fn wedge(frac: f64) -> (f64, f64) {
    (
        ((1.0 - frac) * STEP).dsin() / STEP.dsin(),
        (frac * STEP).dsin() / STEP.dsin(),
    )
}

fn round_up(v: f64) -> f32 {
    let f = v as f32;
    if (f as f64) < v {
        f.next_up()
    } else {
        f
    }
}

fn round_down(v: f64) -> f32 {
    let f = v as f32;
    if (f as f64) > v {
        f.next_down()
    } else {
        f
    }
}

impl Reach {
    /// The tables for walks of up to `frames` frames on `g`.
    pub fn new(g: &PlanGraph, frames: usize) -> Reach {
        let n = g.out.len();
        let w = frames + 1;
        let dirs: Vec<(f64, f64)> = (0..DIRECTIONS)
            .map(|k| (k as f64 * STEP).dsin_cos())
            .collect();
        let origin: Vec<(f64, f64)> = g
            .out
            .iter()
            .map(|o| o.first().map_or((0.0, 0.0), |&e| g.edges[e].track[0]))
            .collect();
        let dead_end = g.out.iter().map(|o| o.is_empty()).collect();
        // Per edge: how its successor's directions map into its own, and where the successor's
        // origin lands, seen from the edge's own node's origin.
        let turns: Vec<Turn> = g.edges.iter().map(|e| Turn::of(-e.after.theta)).collect();
        let offsets: Vec<(f64, f64)> = g
            .edges
            .iter()
            .map(|e| {
                let o = origin[e.to];
                let p = e.after.apply(o.0, o.1);
                (p.0 - origin[e.from].0, p.1 - origin[e.from].1)
            })
            .collect();
        // The step from an edge's last frame into each successor's first frame.
        let junctions: Vec<(f64, f64)> = (0..g.edges.len())
            .map(|e| {
                g.junctions(e).fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
                    (lo.min(d), hi.max(d))
                })
            })
            .collect();
        let first_step = junctions.iter().map(|j| j.1).fold(0.0, f64::max);
        let mut support = vec![f32::NEG_INFINITY; n * w * DIRECTIONS];
        let mut arcs = vec![(0.0f32, 0.0f32); n * w];
        let mut acc = [0.0f64; DIRECTIONS];
        for j in 1..=frames {
            for node in 0..n {
                let o = origin[node];
                acc.fill(f64::NEG_INFINITY);
                let (mut alo, mut ahi) = (f64::INFINITY, f64::NEG_INFINITY);
                for &ei in &g.out[node] {
                    let e = &g.edges[ei];
                    let len = e.track.len();
                    if j <= len {
                        let (dx, dz) = (e.track[j - 1].0 - o.0, e.track[j - 1].1 - o.1);
                        for (a, d) in acc.iter_mut().zip(&dirs) {
                            *a = a.max(d.0 * dx + d.1 * dz);
                        }
                        let s: f64 = e.steps[1..j].iter().sum();
                        alo = alo.min(s);
                        ahi = ahi.max(s);
                    } else {
                        let row = (e.to * w + (j - len)) * DIRECTIONS;
                        let from = &support[row..row + DIRECTIONS];
                        let Turn { shift, w1, w2 } = turns[ei];
                        let (ox, oz) = offsets[ei];
                        for (k, (a, d)) in acc.iter_mut().zip(&dirs).enumerate() {
                            let k1 = (k + shift) % DIRECTIONS;
                            let k2 = (k1 + 1) % DIRECTIONS;
                            let v = w1 * from[k1] as f64 + w2 * from[k2] as f64;
                            *a = a.max(v + d.0 * ox + d.1 * oz);
                        }
                        let (slo, shi) = arcs[e.to * w + (j - len)];
                        alo = alo.min(e.length + junctions[ei].0 + slo as f64);
                        ahi = ahi.max(e.length + junctions[ei].1 + shi as f64);
                    }
                }
                let row = (node * w + j) * DIRECTIONS;
                for (s, &a) in support[row..row + DIRECTIONS].iter_mut().zip(&acc) {
                    *s = round_up(a);
                }
                arcs[node * w + j] = (round_down(alo), round_up(ahi));
            }
        }
        let spread = g
            .out
            .iter()
            .zip(&origin)
            .map(|(o, &c)| {
                o.iter()
                    .map(|&e| super::dist(g.edges[e].track[0], c))
                    .fold(0.0, f64::max)
            })
            .collect();
        Reach {
            frames,
            support,
            spread,
            weights: wedge_weights(),
            origin,
            arcs,
            first_step,
            dead_end,
        }
    }

    /// Bytes the tables take.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.support[..])
            + size_of_val(&self.arcs[..])
            + size_of_val(&self.origin[..])
            + size_of_val(&self.spread[..])
            + size_of_val(&self.dead_end[..])
            + size_of_val(&self.weights[..])
    }
}

/// What the bound needs of a walk's state.
#[derive(Debug, Clone, Copy)]
pub(super) struct At<'a> {
    pub node: usize,
    pub place: &'a FloorTransform,
    /// The root's last position and arc, its compared arc s* and the path segment of s*.
    pub last: (f64, f64),
    pub arc: f64,
    pub ahead: f64,
    pub seg: usize,
    /// Frames still to count in the horizon.
    pub frames: usize,
}

/// The path as the bound reads it: each segment's unit tangent and its heading in units of the
/// support functions' sampling step.
#[derive(Debug, Clone)]
pub(super) struct PathFrame {
    /// [k]: the segment ending at point k (0: a copy of 1).
    tangent: Vec<(f64, f64)>,
    heading: Vec<f64>,
}

impl PathFrame {
    pub fn new(path: &FloorPath) -> PathFrame {
        let mut tangent: Vec<(f64, f64)> = std::iter::once((0.0, 1.0))
            .chain(path.points.windows(2).map(|w| {
                let l = super::dist(w[0], w[1]);
                ((w[1].0 - w[0].0) / l, (w[1].1 - w[0].1) / l)
            }))
            .collect();
        tangent[0] = tangent[1];
        let heading = tangent
            .iter()
            .map(|t| t.0.datan2(t.1) * DIRECTIONS as f64 / TAU)
            .collect();
        PathFrame { tangent, heading }
    }
}

/// Steps of the interpolation table between two sampled directions.
const SUBSTEPS: usize = 1024;

/// [`wedge`] at the fractions i/SUBSTEPS.
fn wedge_weights() -> Vec<(f64, f64)> {
    (0..=SUBSTEPS)
        .map(|i| wedge(i as f64 / SUBSTEPS as f64))
        .collect()
}

/// Upper bounds on the support function of row `sup` at a local heading and at the headings a
/// quarter, a half and three quarters of a turn on from it: the wedge of the two sampled
/// directions around each (`k`, the one below, and the tabulated weights of the fraction
/// between), plus `slack` (what rounding the fraction to the table can add).
#[inline]
fn supports(sup: &[f32; DIRECTIONS], k: usize, (w1, w2): (f64, f64), slack: f64) -> [f64; 4] {
    const MASK: usize = DIRECTIONS - 1;
    let quarter = DIRECTIONS / 4;
    let at = |q: usize| {
        let k1 = (k + q * quarter) & MASK;
        let k2 = (k1 + 1) & MASK;
        w1 * sup[k1] as f64 + w2 * sup[k2] as f64 + slack
    };
    [at(0), at(1), at(2), at(3)]
}

/// max and min of two numbers that are not NaN (one instruction each, unlike f64::max).
#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Where and when walks may end (after which their frames no longer count).
#[derive(Debug, Clone)]
pub(super) struct Ends {
    /// A walk ends once its arc reaches this (the path's length; ∞ toward a goal).
    path_end: f64,
    /// A walk that comes to a stand once its arc has reached this ends there (the path's
    /// length less [`STOP_NEAR_END`]; ∞ if no edge ends standing or toward a goal).
    stand_end: f64,
    /// Per node: the fewest frames to the end of an edge that ends standing (u32::MAX: none).
    pub(super) soonest_stand: Vec<u32>,
    /// Toward a goal: where it can be reached.
    goal: Option<GoalRegion>,
}

impl Ends {
    /// For walks on `g` along `path`; `stand`: the target's standing step (m per frame),
    /// `goal`: where a walk toward a goal can end instead (at edge ends only).
    pub fn new(g: &PlanGraph, path: &FloorPath, stand: f64, goal: Option<GoalRegion>) -> Ends {
        let n = g.out.len();
        let mut soonest = vec![u32::MAX; n];
        if goal.is_none_or(|r| r.standing) {
            for e in g.edges.iter().filter(|e| e.end_step < stand) {
                soonest[e.from] = soonest[e.from].min(e.track.len() as u32);
            }
            // Fewest frames to a standing end, by relaxing every edge until nothing changes.
            let mut changed = true;
            while changed {
                changed = false;
                for e in &g.edges {
                    let via = soonest[e.to].saturating_add(e.track.len() as u32);
                    if via < soonest[e.from] {
                        soonest[e.from] = via;
                        changed = true;
                    }
                }
            }
        }
        let can_stand = soonest.iter().any(|&s| s < u32::MAX);
        Ends {
            path_end: if goal.is_some() {
                f64::INFINITY
            } else {
                path.length()
            },
            stand_end: if goal.is_some() || !can_stand {
                f64::INFINITY
            } else {
                path.length() - STOP_NEAR_END
            },
            soonest_stand: soonest,
            goal,
        }
    }

    /// Whether frame j (≥ 2) of a walk at node `node` surely still counts, when by frame j − 1
    /// its arc is at most `arc`, and it had `to_goal` (m) to go to the goal's region.
    #[inline]
    fn counts(&self, node: usize, j: usize, arc: f64, travelled: f64, to_goal: f64) -> bool {
        match self.goal {
            // Toward a goal: not yet in its region, or (if it must stand) not yet stopped.
            Some(g) => travelled < to_goal || (g.standing && j as u32 <= self.soonest_stand[node]),
            None => {
                arc < self.path_end
                    && (arc < self.stand_end || j as u32 <= self.soonest_stand[node])
            }
        }
    }

    /// How far a walk whose root is at `p` must go before it can end at the goal (0 without one).
    pub(super) fn to_goal(&self, p: (f64, f64)) -> f64 {
        self.goal
            .map_or(0.0, |g| super::dist(p, g.centre) - g.radius)
    }
}

/// A lower bound on the deviation still to come for a walk at `at`, or a number ≥ `enough`
/// as soon as the bound reaches it (the caller cuts either way). `pace` is the pace floor (m
/// per frame); only frames that `ends` says surely count are summed.
pub(super) fn bound(
    r: &Reach,
    path: &FloorPath,
    pf: &PathFrame,
    at: At,
    pace: f64,
    ends: &Ends,
    enough: f64,
) -> f64 {
    if r.dead_end[at.node] {
        // A dead end: no walk from here completes the horizon.
        return f64::INFINITY;
    }
    let frames = at.frames.min(r.frames);
    if frames == 0 {
        return 0.0;
    }
    let w = r.frames + 1;
    let n = path.points.len();
    let length = path.length();
    let o = r.origin[at.node];
    let anchor = at.place.apply(o.0, o.1);
    let theta = at.place.theta * DIRECTIONS as f64 / TAU;
    let to_goal = ends.to_goal(at.last);
    // The lag's line: the tangent at the present compared point q₀ (any unit vector serves).
    let (q0, seg0) = path.at_from(at.ahead, at.seg);
    let seg0 = seg0.clamp(1, n - 1);
    let t0 = pf.tangent[seg0];
    let lag0 = t0.0 * (q0.0 - at.last.0) + t0.1 * (q0.1 - at.last.1) - (at.ahead - at.arc);
    // Cursors into the path (each end of the window, its middle, the lag's end) only move on.
    let (mut lo_seg, mut mid_seg, mut hi_seg) = (seg0, seg0, seg0);
    let (mut lo, mut hi) = (at.ahead, at.ahead);
    let (mut turn_seg, mut turn) = (usize::MAX, (0, (1.0, 0.0)));
    let mut lb = 0.0;
    for j in 1..=frames {
        let (alo, ahi) = r.arcs[at.node * w + j];
        if j > 1 {
            let travelled = r.first_step + r.arcs[at.node * w + j - 1].1 as f64;
            if !ends.counts(at.node, j, at.arc + travelled, travelled, to_goal) {
                break;
            }
        }
        lo = max(at.arc + alo as f64, lo + pace);
        hi = max(at.arc + r.first_step + ahi as f64, hi + pace);
        let row = (at.node * w + j) * DIRECTIONS;
        let sup: &[f32; DIRECTIONS] = r.support[row..row + DIRECTIONS]
            .try_into()
            .expect("a row of the table");
        // 1. The piece of path the compared point is on, against the reachable set, across and
        //    along the tangent at the piece's middle.
        let (plo, phi) = (min(lo, length), min(hi, length));
        let (p_lo, k_lo) = path.at_from(plo, lo_seg);
        lo_seg = k_lo;
        let (p_hi, k_hi) = path.at_from(phi, hi_seg.max(lo_seg));
        hi_seg = k_hi;
        // The segment of the piece's middle, and a point on its line (its start).
        let mid = 0.5 * (plo + phi);
        mid_seg = mid_seg.max(lo_seg);
        while mid_seg < n - 1 && path.cum[mid_seg] <= mid {
            mid_seg += 1;
        }
        let ks = mid_seg.clamp(1, n - 1);
        let m = path.points[ks - 1];
        let t = pf.tangent[ks];
        let nn = (t.1, -t.0);
        let project = |p: (f64, f64)| {
            let (dx, dz) = (p.0 - m.0, p.1 - m.1);
            (nn.0 * dx + nn.1 * dz, t.0 * dx + t.1 * dz)
        };
        let (u0, v0) = project(p_lo);
        let (u1, v1) = project(p_hi);
        let (mut nlo, mut nhi, mut tlo, mut thi) =
            (min(u0, u1), max(u0, u1), min(v0, v1), max(v0, v1));
        let mut k = lo_seg;
        while k < n && path.cum[k] < phi {
            let (u, v) = project(path.points[k]);
            nlo = min(nlo, u);
            nhi = max(nhi, u);
            tlo = min(tlo, v);
            thi = max(thi, v);
            k += 1;
        }
        if ks != turn_seg {
            let x = (pf.heading[ks] - theta).rem_euclid(DIRECTIONS as f64);
            let k = x as usize;
            turn = (
                k,
                r.weights[((x - k as f64) * SUBSTEPS as f64 + 0.5) as usize],
            );
            turn_seg = ks;
        }
        // The set lies within first step + most arc of o_n's first out-frame, which lies within
        // `spread` of o_n.
        let radius = r.spread[at.node] + r.first_step + ahi as f64;
        let slack = radius * (0.5 / SUBSTEPS as f64) * STEP;
        let [st_pos, sn_pos, st_neg, sn_neg] = supports(sup, turn.0, turn.1, slack);
        let (ax, az) = (anchor.0 - m.0, anchor.1 - m.1);
        let (an, at_) = (nn.0 * ax + nn.1 * az, t.0 * ax + t.1 * az);
        // The reachable set spans [an − sn_neg, an + sn_pos] across the line and
        // [at − st_neg, at + st_pos] along it; the piece spans [nlo, nhi] and [tlo, thi].
        let across = max(max(an - sn_neg - nhi, nlo - an - sn_pos), 0.0);
        let along = max(max(at_ - st_neg - thi, tlo - at_ - st_pos), 0.0);
        let piece = if across == 0.0 {
            along
        } else if along == 0.0 {
            across
        } else {
            (across * across + along * along).sqrt()
        };
        // 2. The lag along t₀, less what the path can bend away from it by s* ≤ hi (its
        //    arc beyond q₀ less its progress along t₀: the excess, which only grows).
        let proj = t0.0 * (p_hi.0 - q0.0) + t0.1 * (p_hi.1 - q0.1);
        let lag = lag0 - ((hi - at.ahead) - proj);
        lb += max(piece, lag);
        if lb >= enough {
            return lb;
        }
    }
    lb
}
