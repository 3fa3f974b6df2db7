//! One horizon of the search: the state of a walk, playing an edge, and depth-first branch and
//! bound over the walks of a horizon (with the exhaustive oracle the tests compare it with).

use super::{dist, FloorPath, PlanEdge, PlanGraph, SearchStats, Target};
use crate::graph::distance::FloorTransform;

/// A lower bound on the g still to come for a walk at deviation `d` with up to
/// `frames` counted frames left and `remaining` metres of path: each frame the root moves at
/// most `step` and its compared point at most `shrink − step`, so the deviation shrinks by at
/// most `shrink` a frame, and the walk cannot finish the path in fewer than remaining/step
/// frames.
fn remaining_bound(d: f64, frames: usize, remaining: f64, step: f64, shrink: f64) -> f64 {
    let r = (frames as f64).min((remaining / step).floor()).max(0.0);
    let m = r.min((d / shrink).floor());
    m * d - shrink * m * (m + 1.0) / 2.0
}
/// Where a walk stands after its last edge.
#[derive(Debug, Clone, Copy)]
pub(super) struct State {
    pub(super) node: usize,
    pub(super) place: FloorTransform,
    pub(super) last: (f64, f64),
    pub(super) arc: f64,
    /// The compared arc length s* of the last frame (see [`Target`]).
    pub(super) ahead: f64,
    /// The path segment of `ahead` (a cursor for [`FloorPath::at_from`]).
    pub(super) seg: usize,
    /// The last edge ended standing.
    pub(super) standing: bool,
    pub(super) frames: usize,
    pub(super) f: f64,
    pub(super) done: bool,
}

/// Where one search stops: a walk is complete when it has `frames` frames or reaches the
/// path's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Horizon {
    pub frames: usize,
}

impl Horizon {
    pub fn frames(frames: usize) -> Horizon {
        Horizon { frames }
    }

    pub(super) fn reached(&self, s: &State) -> bool {
        s.done || s.frames >= self.frames
    }
}

/// Plays edge `e` from `st`: adds g over its frames, counting frames only until the horizon
/// `h` is reached (and so only until the arc length reaches the path's length).
pub(super) fn step(g: &PlanGraph, t: &Target, st: &State, e: usize, h: Horizon) -> State {
    step_capped(g, t, st, e, h, f64::INFINITY)
}

/// [`step`] that gives up once f reaches `cap`: such a walk is cut anyway, so the rest of
/// its frames need not be scored (the returned f is then only known to be ≥ cap).
pub(super) fn step_capped(
    g: &PlanGraph,
    t: &Target,
    st: &State,
    e: usize,
    h: Horizon,
    cap: f64,
) -> State {
    let edge = &g.edges[e];
    let mut s = *st;
    let len = t.path.length();
    let mut whole = true;
    let place = st.place.applier();
    for (k, &(x, z)) in edge.track.iter().enumerate() {
        if h.reached(&s) {
            whole = false;
            break;
        }
        s.frame(t, edge, k, place.apply(x, z));
        if s.arc >= len && t.goal.is_none() {
            s.done = true;
        }
        if s.f >= cap {
            whole = false;
            break;
        }
    }
    s.standing = edge.end_step < t.stand;
    if whole {
        match t.goal {
            Some(goal) => s.done = goal.reached(g, e, &st.place),
            None => s.done |= t.stops_here(edge, s.arc),
        }
    }
    s.place = edge.after.then_applied(&st.place, &place);
    s.node = edge.to;
    s
}

/// The placement that puts edge `e`'s first frame at the path's start, facing along it.
pub(super) fn start_place(g: &PlanGraph, path: &FloorPath, e: usize) -> FloorTransform {
    let edge = &g.edges[e];
    let theta = path.start_heading() - edge.heading;
    let r = FloorTransform {
        theta,
        x0: 0.0,
        z0: 0.0,
    };
    let (x, z) = r.apply(edge.track[0].0, edge.track[0].1);
    let p0 = path.points[0];
    FloorTransform {
        theta,
        x0: p0.0 - x,
        z0: p0.1 - z,
    }
}

pub(super) fn start_state(g: &PlanGraph, path: &FloorPath, e: usize) -> State {
    State::at_start(g.edges[e].from, start_place(g, path, e), path)
}

impl State {
    /// Before a walk's first frame: at `node`, its first edge placed by `place`, at the path's
    /// start.
    pub(super) fn at_start(node: usize, place: FloorTransform, path: &FloorPath) -> State {
        State {
            node,
            place,
            last: path.points[0],
            arc: 0.0,
            ahead: f64::NEG_INFINITY,
            seg: 1,
            standing: false,
            frames: 0,
            f: 0.0,
            done: false,
        }
    }

    /// Plays frame `k` of `edge`, whose root is placed at `p`: the arc, the compared point and
    /// f move on. Returns the frame's g, |p′ − p| (the one place both the search and
    /// [`evaluate`] score a frame, so they agree to the bit).
    #[inline]
    pub(super) fn frame(&mut self, t: &Target, edge: &PlanEdge, k: usize, p: (f64, f64)) -> f64 {
        self.arc += if k == 0 {
            dist(p, self.last)
        } else {
            edge.steps[k]
        };
        self.last = p;
        self.frames += 1;
        self.ahead = t.advance(self.ahead, self.arc);
        let (q, seg) = t.path.at_from(self.ahead, self.seg);
        self.seg = seg;
        let d = dist(p, q);
        self.f += d;
        d
    }
}

/// The best walk of one horizon: edges from `from` (or from any start when `None`) until
/// the horizon `h` is reached. Iterative depth-first branch and bound.
pub(super) fn search_horizon(
    g: &PlanGraph,
    t: &Target,
    from: Option<(State, &[usize])>,
    h: Horizon,
    max_step: f64,
    stats: &mut SearchStats,
    budget: &mut dyn FnMut(&SearchStats) -> bool,
) -> Option<(Vec<usize>, State)> {
    // The children of every walk on the stack, in one pool: each level is a range of it,
    // sorted by g, with a cursor.
    type Child = (f64, usize, State);
    struct Level {
        start: usize,
        next: usize,
    }
    let by_g = |a: &Child, b: &Child| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let expand = |pool: &mut Vec<Child>, st: &State, edges: &[usize], h: Horizon, cap: f64| {
        let start = pool.len();
        for &e in edges {
            if t.allows(g, st, e) {
                let n = step_capped(g, t, st, e, h, cap);
                pool.push((n.f - st.f, e, n));
            }
        }
        pool[start..].sort_by(by_g);
        start
    };
    let mut pool: Vec<Child> = Vec::with_capacity(256);
    match from {
        Some((st, _)) => {
            expand(&mut pool, &st, &g.out[st.node], h, f64::INFINITY);
        }
        None => {
            for &e in &g.starts {
                let s0 = start_state(g, t.path, e);
                let n = step(g, t, &s0, e, h);
                pool.push((n.f, e, n));
            }
            pool.sort_by(by_g);
        }
    }
    stats.expanded += 1;
    let mut stack = vec![Level { start: 0, next: 0 }];
    let mut walk: Vec<usize> = Vec::new();
    // A first bound: the previous search's walk beyond what it committed (`seed`), played
    // on and finished greedily. Only a bound: the search below still looks at every walk.
    let mut best: Option<(f64, Vec<usize>, State)> = None;
    if let Some((st0, seed)) = from {
        let mut st = st0;
        let mut w = Vec::new();
        let mut ok = true;
        for &e in seed {
            if h.reached(&st) {
                break;
            }
            if g.edges[e].from != st.node || !t.allows(g, &st, e) {
                ok = false;
                break;
            }
            st = step(g, t, &st, e, h);
            w.push(e);
        }
        while ok && !h.reached(&st) {
            let next = g.out[st.node]
                .iter()
                .filter(|&&e| t.allows(g, &st, e))
                .map(|&e| (step(g, t, &st, e, h), e))
                .min_by(|a, b| a.0.f.total_cmp(&b.0.f).then(a.1.cmp(&b.1)));
            match next {
                Some((n, e)) => {
                    st = n;
                    w.push(e);
                }
                None => ok = false,
            }
        }
        if ok && !w.is_empty() {
            best = Some((st.f - st0.f, w, st));
        }
    }
    let base = from.map_or(0.0, |s| s.0.f);
    let path = t.path;
    let shrink = max_step + max_step.max(t.pace);
    while let Some(top) = stack.last_mut() {
        if top.next >= pool.len() {
            pool.truncate(top.start);
            stack.pop();
            walk.pop();
            continue;
        }
        let (_, e, child) = pool[top.next];
        top.next += 1;
        let bound = best.as_ref().map_or(f64::INFINITY, |b| b.0);
        if child.f - base >= bound {
            // Children are sorted by g: the rest of this level is no better.
            stats.cut += (pool.len() - top.next + 1) as u64;
            top.next = pool.len();
            continue;
        }
        let complete = h.reached(&child);
        if !complete && bound.is_finite() {
            let q = path.at_from(child.ahead, child.seg).0;
            let d = dist(child.last, q);
            let lb = remaining_bound(
                d,
                h.frames - child.frames,
                path.length() - child.arc,
                max_step,
                shrink,
            );
            if child.f - base + lb >= bound {
                stats.cut += 1;
                continue;
            }
        }
        if complete {
            let mut w = walk.clone();
            w.push(e);
            best = Some((child.f - base, w, child));
            continue;
        }
        if !budget(stats) {
            break;
        }
        let start = expand(&mut pool, &child, &g.out[child.node], h, base + bound);
        stats.expanded += 1;
        if pool.len() == start {
            continue;
        }
        walk.push(e);
        stack.push(Level { start, next: start });
    }
    best.map(|(_, w, st)| (w, st))
}
/// Exhaustive search of one horizon from the path's start (the test oracle for
/// branch and bound): the lowest f over every walk that completes horizon `h`.
pub fn exhaustive_first_horizon(
    g: &PlanGraph,
    t: &Target,
    h: Horizon,
) -> Option<(f64, Vec<usize>)> {
    let path = t.path;
    let mut best: Option<(f64, Vec<usize>)> = None;
    let mut stack: Vec<(State, Vec<usize>)> = g
        .starts
        .iter()
        .map(|&e| {
            let s0 = start_state(g, path, e);
            (step(g, t, &s0, e, h), vec![e])
        })
        .collect();
    while let Some((st, w)) = stack.pop() {
        if h.reached(&st) {
            if best
                .as_ref()
                .is_none_or(|b| st.f < b.0 || (st.f == b.0 && w < b.1))
            {
                best = Some((st.f, w));
            }
            continue;
        }
        for &e in g.out[st.node].iter().filter(|&&e| t.allows(g, &st, e)) {
            let mut w2 = w.clone();
            w2.push(e);
            stack.push((step(g, t, &st, e, h), w2));
        }
    }
    best
}

/// The first horizon's best walk by branch and bound (for the property test).
pub fn branch_and_bound_first_horizon(
    g: &PlanGraph,
    t: &Target,
    h: Horizon,
) -> Option<(f64, Vec<usize>)> {
    let mut stats = SearchStats::default();
    search_horizon(g, t, None, h, g.max_step(), &mut stats, &mut |_| true).map(|(w, st)| (st.f, w))
}
