//! A walk's state and the playing of edges: the one place a frame is scored.

use super::{dist, FloorPath, PlanEdge, PlanGraph, Target};
use crate::graph::distance::{FloorApplier, FloorTransform};

/// Where a walk stands after its last edge.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct State {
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
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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
    step_placed(g, t, st, &st.place.applier(), e, h, f64::INFINITY)
}

/// [`step`] with `st`'s placement's sine and cosine already taken (`place`: one per parent,
/// shared by its children), giving up once f reaches `cap`: such a walk is cut anyway, so the
/// rest of its frames need not be scored (the returned f is then only known to be ≥ cap).
pub(super) fn step_placed(
    g: &PlanGraph,
    t: &Target,
    st: &State,
    place: &FloorApplier,
    e: usize,
    h: Horizon,
    cap: f64,
) -> State {
    let edge = &g.edges[e];
    let mut s = *st;
    let len = t.path.length();
    let mut whole = true;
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
            Some(goal) => {
                s.done = goal.reached(g, e, &st.place, s.ahead);
                if s.done {
                    s.f += goal.owed(g, e, &st.place);
                }
            }
            None => s.done |= t.stops_here(edge, s.arc),
        }
    }
    s.place = edge.after.then_applied(&st.place, place);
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

/// The state before a walk's first edge `e`: placed where `t`'s walk continues another (the
/// end of its last edge), or else with the edge's first frame on the path's start, facing it.
pub(super) fn start_state(g: &PlanGraph, t: &Target, e: usize) -> State {
    State::at_start(g.edges[e].from, start_of(g, t, e), t.path)
}

/// Where a walk's first edge `e` is placed (see [`start_state`]).
pub(super) fn start_of(g: &PlanGraph, t: &Target, e: usize) -> FloorTransform {
    match &t.start {
        Some(c) => c.place(g),
        None => start_place(g, t.path, e),
    }
}

/// Where a walk goes on from another (a scene's next task, issue 14): after edge `after` of the
/// same graph, itself placed by `place`. The walk's first edge is one that leaves the node
/// `after` ends at, placed where `after` leaves the root.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Continue {
    pub after: usize,
    pub place: FloorTransform,
}

impl Continue {
    /// Where the walk `edges`, its first edge placed by `start`, ends: its last edge and that
    /// edge's place (each next edge is placed by the one before, as a walk plays them). `None`
    /// for no edges.
    pub fn after_walk(g: &PlanGraph, edges: &[usize], start: FloorTransform) -> Option<Continue> {
        let (&after, before) = edges.split_last()?;
        Some(Continue {
            after,
            place: before
                .iter()
                .fold(start, |place, &e| g.edges[e].after.then(&place)),
        })
    }

    /// The edges such a walk may start with.
    pub fn edges<'g>(&self, g: &'g PlanGraph) -> &'g [usize] {
        &g.out[g.edges[self.after].to]
    }

    /// Where its first edge is placed.
    pub fn place(&self, g: &PlanGraph) -> FloorTransform {
        g.edges[self.after].after.then(&self.place)
    }

    /// The heading the character faces when the walk goes on (atan2(dx, dz), as a path's).
    pub fn facing(&self, g: &PlanGraph) -> f64 {
        g.edges[self.after].end_heading + self.place.theta
    }

    /// The floor point where the root is when the walk goes on (the last edge's end).
    pub fn root(&self, g: &PlanGraph) -> (f64, f64) {
        let e = &g.edges[self.after];
        let (x, z) = *e.track.last().unwrap_or(&(0.0, 0.0));
        self.place.apply(x, z)
    }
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
