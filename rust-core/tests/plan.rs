//! The locomotion planner: branch and bound against exhaustive search, f = Σ g, the
//! synthesized walk's continuity and export, determinism, and bad paths.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use walkreach::graph::distance::FloorTransform;
use walkreach::graph::Silent;
use walkreach::plan::{
    self, FloorPath, Horizon, PlanEdge, PlanError, PlanGraph, PlanParams, Target, Tolerance,
};
use walkreach::{fk, parse_amc};

/// A goal for tests: an edge that ends within `radius` of `at` completes the walk, unless it
/// ends below `refuse_below_z` (a placement that "fails", counted in `refused`).
#[derive(Debug)]
struct NearPoint {
    at: (f64, f64),
    radius: f64,
    refuse_below_z: f64,
    refused: AtomicUsize,
}

impl NearPoint {
    fn end(g: &PlanGraph, e: usize, place: &FloorTransform) -> (f64, f64) {
        let &(x, z) = g.edges[e].track.last().unwrap();
        place.apply(x, z)
    }
}

impl plan::Goal for NearPoint {
    fn reached(&self, g: &PlanGraph, e: usize, place: &FloorTransform, _: f64) -> bool {
        let p = NearPoint::end(g, e, place);
        if plan::dist(p, self.at) > self.radius {
            return false;
        }
        if p.1 < self.refuse_below_z {
            self.refused.fetch_add(1, Relaxed);
            return false;
        }
        true
    }
    fn may_stop(&self, g: &PlanGraph, e: usize, place: &FloorTransform, _: f64) -> bool {
        plan::dist(NearPoint::end(g, e, place), self.at) <= self.radius
    }
    fn region(&self) -> plan::GoalRegion {
        plan::GoalRegion {
            centre: self.at,
            radius: self.radius,
            standing: false,
        }
    }
}

/// A hand-built graph: `n` nodes, edges with straight tracks of `len` frames turning by
/// `turn` radians per edge, `step` metres a frame.
fn toy_graph(spec: &[(usize, usize, usize, f64, f64)]) -> PlanGraph {
    let nodes = spec.iter().map(|e| e.0.max(e.1)).max().unwrap_or(0) + 1;
    let mut edges = Vec::new();
    let mut out = vec![Vec::new(); nodes];
    for &(from, to, len, turn, step) in spec {
        // Frames walk along +z from the origin; the edge hands over turned by `turn`, with its
        // successor starting one step ahead of the last frame.
        let track: Vec<(f64, f64)> = (0..len).map(|f| (0.0, f as f64 * step)).collect();
        let end = len as f64 * step;
        // The successor's (0, 0) goes to (0, end); its +z turns by `turn`.
        let after = FloorTransform {
            theta: turn,
            x0: 0.0,
            z0: end,
        };
        out[from].push(edges.len());
        edges.push(PlanEdge::new(from, to, track, 0.0, after, Vec::new()));
    }
    let starts = (0..edges.len()).collect();
    PlanGraph { edges, out, starts }
}

prop_compose! {
    fn small_graph()(n in 2usize..5, raw in proptest::collection::vec((0usize..5, 0usize..5, 1usize..5, -0.6f64..0.6, prop_oneof![1 => Just(0.0), 4 => 0.02f64..0.08]), 3..9)) -> PlanGraph {
        let spec: Vec<_> = raw.iter().map(|&(a, b, l, t, s)| (a % n, b % n, l, t, s)).collect();
        toy_graph(&spec)
    }
}

prop_compose! {
    fn small_path()(pts in proptest::collection::vec((-1.0f64..1.0, 0.1f64..1.0), 1..4)) -> FloorPath {
        let mut p = vec![(0.0, 0.0)];
        let mut z = 0.0;
        for (x, dz) in pts {
            z += dz;
            p.push((x * 0.5, z));
        }
        FloorPath::new(&p).unwrap()
    }
}

/// Over the first horizon, exact branch and bound finds a walk exactly as good as exhaustive
/// search, and the default search one within its stated guarantee: at most tolerance × frames
/// (or the share of the best) worse, or where a task stopped at `task_cap`, the slack the
/// search stated.
fn within_guarantee(
    g: &PlanGraph,
    t: &Target,
    limit: usize,
    tol: Tolerance,
    task_cap: u64,
) -> Result<(), TestCaseError> {
    let h = Horizon::frames(limit);
    let ex = exhaustive_first_horizon(g, t, h);
    let bb = plan::first_horizon(g, t, h, tol, task_cap);
    match (ex, bb) {
        (None, None) => {}
        (Some((fe, _)), Some((fb, _, slack))) => {
            let allowed = match slack {
                Some(s) => s,
                None => (tol.per_frame * limit as f64).max(tol.relative * fe),
            };
            prop_assert!(
                fb >= fe - 1e-9 && fb <= fe + allowed + 1e-9,
                "exhaustive {fe}, search {fb}, allowed {allowed}"
            )
        }
        (a, b) => prop_assert!(false, "one found a walk, the other not: {a:?} / {b:?}"),
    }
    Ok(())
}

fn same_best_walk(g: &PlanGraph, t: &Target, limit: usize) -> Result<(), TestCaseError> {
    within_guarantee(g, t, limit, Tolerance::EXACT, u64::MAX)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// On small graphs (some edges standing still), branch and bound finds a walk exactly as
    /// good as exhaustive search, by eq. 2 alone and with the pace floor and the no-stopping
    /// rule.
    #[test]
    fn branch_and_bound_matches_exhaustive_search(g in small_graph(), path in small_path(), limit in 2usize..12, pace in prop_oneof![Just(0.0), 0.0f64..0.1], stand in prop_oneof![Just(0.0), Just(0.01)]) {
        let t = Target { path: &path, pace, stand, goal: None, start: None };
        same_best_walk(&g, &t, limit)?;
    }

    /// The default search (a tolerance per frame, or a share of f) is never better than the
    /// best walk and never worse than its guarantee allows.
    #[test]
    fn the_default_search_is_within_its_guarantee(g in small_graph(), path in small_path(), limit in 2usize..12, pace in prop_oneof![Just(0.0), 0.0f64..0.1], per_frame in prop_oneof![Just(0.0), 0.0f64..0.05], relative in prop_oneof![Just(0.0), 0.0f64..0.3]) {
        let t = Target { path: &path, pace, stand: 0.01, goal: None, start: None };
        within_guarantee(&g, &t, limit, Tolerance { per_frame, relative }, u64::MAX)?;
    }

    /// With tasks stopped at a small cap (so that horizons end early), the default search is
    /// still never worse than the guarantee it states for the horizon, and never better than
    /// the best walk.
    #[test]
    fn a_horizon_stopped_at_the_task_cap_is_within_its_stated_guarantee(g in small_graph(), path in small_path(), limit in 2usize..12, pace in prop_oneof![Just(0.0), 0.0f64..0.1], per_frame in prop_oneof![Just(0.0), 0.0f64..0.05], task_cap in 0u64..6) {
        let t = Target { path: &path, pace, stand: 0.01, goal: None, start: None };
        within_guarantee(&g, &t, limit, Tolerance { per_frame, relative: 0.0 }, task_cap)?;
    }

    /// With a goal (a walk is complete where an edge ends within `radius` of a point, and may
    /// stop there), branch and bound still finds a walk exactly as good as exhaustive search.
    #[test]
    fn branch_and_bound_matches_exhaustive_search_toward_a_goal(g in small_graph(), path in small_path(), limit in 2usize..12, gx in -1.0f64..1.0, gz in 0.0f64..1.5, radius in 0.05f64..0.6) {
        let goal = NearPoint { at: (gx, gz), radius, refuse_below_z: f64::NEG_INFINITY, refused: AtomicUsize::new(0) };
        let t = Target { path: &path, pace: 0.01, stand: 0.01, goal: Some(&goal), start: None };
        same_best_walk(&g, &t, limit)?;
    }

    /// The search's cursor lookup of path points gives `at`'s points to the bit, so what the
    /// search scores is what `evaluate` reports.
    #[test]
    fn the_path_cursor_matches_random_access(path in small_path(), mut ss in proptest::collection::vec(-0.5f64..4.0, 1..40)) {
        ss.sort_by(f64::total_cmp);
        let mut seg = 1;
        for s in ss {
            let (p, next) = path.at_from(s, seg);
            prop_assert_eq!(p, path.at(s), "at arc length {}", s);
            seg = next;
        }
    }

    /// A floor transform applied through its applier, and composed with it, is bit-identical
    /// to applying and composing it directly.
    #[test]
    fn the_floor_applier_is_the_transform(theta in -7.0f64..7.0, x0 in -9.0f64..9.0, z0 in -9.0f64..9.0, x in -9.0f64..9.0, z in -9.0f64..9.0, inner in -7.0f64..7.0) {
        let t = FloorTransform { theta, x0, z0 };
        let a = t.applier();
        prop_assert_eq!(a.apply(x, z), t.apply(x, z));
        let s = FloorTransform { theta: inner, x0: x, z0: z };
        prop_assert_eq!(s.then_applied(&t, &a), s.then(&t));
    }
}

#[test]
fn a_straight_toy_graph_follows_a_straight_path_exactly() {
    let g = toy_graph(&[(0, 0, 3, 0.0, 0.05)]);
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 2.0)]).unwrap();
    let p = plan::plan(&g, &path, &PlanParams::default(), &mut Silent).unwrap();
    // Only the last frame may pass the path's end (by less than a step), and it is
    // measured against the end point.
    assert!(p.max_deviation_cm <= 5.0 + 1e-9, "{}", p.max_deviation_cm);
    assert!(
        p.mean_deviation_cm * p.frames as f64 <= 5.0 + 1e-9,
        "{}",
        p.mean_deviation_cm
    );
    assert!(p.arc_length >= 2.0 - 1e-9 && p.frames <= 42);
}

#[test]
fn bad_paths_get_words() {
    let g = toy_graph(&[(0, 0, 3, 0.0, 0.05)]);
    assert_eq!(FloorPath::new(&[]).unwrap_err(), PlanError::Empty);
    assert_eq!(
        FloorPath::new(&[(1.0, 1.0)]).unwrap_err(),
        PlanError::OnePoint
    );
    assert_eq!(
        FloorPath::new(&[(1.0, 1.0), (1.0, 1.0)]).unwrap_err(),
        PlanError::OnePoint
    );
    assert!(matches!(
        FloorPath::new(&[(0.0, 0.0), (f64::NAN, 1.0)]).unwrap_err(),
        PlanError::NotFinite { index: 1, .. }
    ));
    let e = FloorPath::new(&[(0.0, 0.0), (0.0, 5000.0)]).unwrap_err();
    assert!(e.to_string().contains("5000 m long"), "{e}");
    // A self-crossing path is fine: arc length parameterises it.
    let cross = FloorPath::new(&[(0.0, 0.0), (0.0, 1.0), (1.0, 0.5), (-1.0, 0.5)]).unwrap();
    assert!(plan::plan(&g, &cross, &PlanParams::default(), &mut Silent).is_ok());
    let empty = PlanGraph {
        edges: Vec::new(),
        out: Vec::new(),
        starts: Vec::new(),
    };
    assert_eq!(
        plan::plan(&empty, &cross, &PlanParams::default(), &mut Silent).unwrap_err(),
        PlanError::NoGraph
    );
    for bad in [
        PlanParams {
            horizon_s: 0.0,
            ..PlanParams::default()
        },
        PlanParams {
            commit_s: 5.0,
            ..PlanParams::default()
        },
        PlanParams {
            fps: f64::NAN,
            ..PlanParams::default()
        },
    ] {
        assert!(matches!(
            plan::plan(&g, &cross, &bad, &mut Silent).unwrap_err(),
            PlanError::BadParameter { .. }
        ));
    }
}

#[test]
fn caps_return_the_best_walk_with_a_note() {
    let g = toy_graph(&[
        (0, 0, 2, 0.3, 0.05),
        (0, 0, 2, -0.3, 0.05),
        (0, 0, 2, 0.0, 0.05),
    ]);
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 3.0), (3.0, 3.0)]).unwrap();
    let p = plan::plan(
        &g,
        &path,
        &PlanParams {
            max_expansions: 50,
            ..PlanParams::default()
        },
        &mut Silent,
    )
    .unwrap();
    assert!(
        p.notes.iter().any(|n| n.contains("capped")),
        "{:?}",
        p.notes
    );
    assert!(!p.edges.is_empty());
}

#[test]
fn a_planned_walk_scores_f_as_the_sum_of_g_is_continuous_and_exports() {
    let Some(dir) = cmu_or_skip("a_planned_walk_scores_f") else {
        return;
    };
    let (s, ms) = cmu_walks(&dir, 11..=32);
    let (an, mg) = graph_of(&s, &ms);
    let g = PlanGraph::new(&an, &mg);
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 4.0), (4.0, 4.0)]).unwrap();
    let p = plan::plan(&g, &path, &PlanParams::default(), &mut Silent).unwrap();
    // f recomputed frame by frame from the synthesized motion equals the plan's f: each
    // frame against the path's point at max(arc, previous + pace).
    let m = plan::synthesize(&an, &mg, &g, &p);
    assert_eq!(m.frames, p.frames);
    let pace = PlanParams::default().min_speed / 30.0;
    let (mut arc, mut f, mut last, mut ahead) = (0.0, 0.0, path.points[0], f64::NEG_INFINITY);
    for r in &m.root {
        arc += (r.x - last.0).hypot(r.z - last.1);
        last = (r.x, r.z);
        ahead = f64::max(arc, ahead + pace);
        let q = path.at(ahead);
        f += (r.x - q.0).hypot(r.z - q.1);
    }
    assert!((f - p.f).abs() < 1e-6 * p.f.max(1.0), "f {} vs Σg {f}", p.f);
    // It starts at the path's start, facing along it, and ends at its end.
    assert!((m.root[0].x).hypot(m.root[0].z) < 1e-6);
    let h = plan::heading_of(m.local[0]);
    assert!(h.abs() < 1e-6, "heading {h}");
    assert!(p.arc_length >= path.length() - 1e-9);
    // Continuous: no root step beyond the data's largest.
    let data_max = an
        .clips
        .iter()
        .flat_map(|c| c.local.root.windows(2).map(|w| (w[1] - w[0]).length()))
        .fold(0.0, f64::max);
    let walk_max = m
        .root
        .windows(2)
        .map(|w| (w[1] - w[0]).length())
        .fold(0.0, f64::max);
    assert!(walk_max <= data_max * 1.0001, "{walk_max} > {data_max}");
    // Exported as AMC and read back, the root path is the same.
    let motion = fk::to_motion(&s, &m, "walk");
    let text = walkreach::write_amc(&s, &motion);
    let back = parse_amc("walk.amc", &text, &s, 30.0).unwrap();
    let lp = fk::local_poses(&s, &back);
    let worst = lp
        .root
        .iter()
        .zip(&m.root)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    assert!(worst < 1e-5, "{worst}");
    // Deterministic.
    let p2 = plan::plan(&g, &path, &PlanParams::default(), &mut Silent).unwrap();
    assert_eq!(p.edges, p2.edges);
    assert_eq!(p.f.to_bits(), p2.f.to_bits());
}

/// Regression: one-frame edges whose only steps are between edges. The bound on the cost to
/// come once took its largest step from inside tracks only, and cut the best walk.
#[test]
fn steps_between_one_frame_edges_bound_the_search() {
    let g = toy_graph(&[
        (0, 0, 1, -0.5872981924809925, 0.05521027916635871),
        (2, 1, 1, 0.0, 0.02),
        (0, 2, 1, 0.0, 0.04346611643085787),
    ]);
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 0.2553881931836123)]).unwrap();
    let t = Target::exact(&path);
    let ex = exhaustive_first_horizon(&g, &t, Horizon::frames(7)).unwrap();
    let bb = plan::first_horizon(&g, &t, Horizon::frames(7), Tolerance::EXACT, u64::MAX).unwrap();
    assert!(
        (ex.0 - bb.0).abs() < 1e-12,
        "exhaustive {} vs branch and bound {}",
        ex.0,
        bb.0
    );
}

/// A toy graph with a standing loop and a walking loop at one node.
fn stand_or_walk() -> PlanGraph {
    toy_graph(&[(0, 0, 10, 0.0, 0.0), (0, 0, 10, 0.0, 0.04)])
}

#[test]
fn eq_2_alone_would_stand_still_the_pace_floor_walks() {
    let g = stand_or_walk();
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 2.0)]).unwrap();
    // Eq. 2 alone: standing on the path's first point costs nothing, so every horizon stands.
    let exact = PlanParams {
        min_speed: 0.0,
        max_expansions: 5_000,
        ..PlanParams::default()
    };
    let p = plan::plan(&g, &path, &exact, &mut Silent).unwrap();
    assert!(p.arc_length < 0.5, "eq. 2 alone walked {} m", p.arc_length);
    // With the pace floor the walk sets off at once: 2 m at 4 cm a frame is 50 frames.
    let to_the_end = PlanParams {
        arrive: false,
        ..PlanParams::default()
    };
    let p = plan::plan(&g, &path, &to_the_end, &mut Silent).unwrap();
    assert!(p.arc_length >= 2.0, "{}", p.arc_length);
    assert!(p.frames <= 51, "{} frames", p.frames);
    // Arriving, it walks the 2 m and then stands (the standing loop's 10 frames), at the end.
    let p = plan::plan(&g, &path, &PlanParams::default(), &mut Silent).unwrap();
    let a = p.arrived.expect("the walk arrives");
    assert!(a.stand.distance < 0.04 + 1e-9, "{:?}", a.stand);
    assert_eq!(p.frames, 60);
    assert_eq!(p.edges.last(), Some(&0), "{:?}", p.edges);
}

/// A walk arrives only facing the way the path ends: where no stand does, it is planned to
/// the path's end, with a note. Toy edges all head along +z.
#[test]
fn a_walk_arrives_only_facing_the_way_the_path_ends() {
    let g = stand_or_walk();
    // Ends heading +z, then turned 90° (the last 0.5 m along +x).
    for (pts, arrives) in [
        (vec![(0.0, 0.0), (0.0, 2.0)], true),
        (vec![(0.0, 0.0), (0.0, 2.0), (0.6, 2.0)], false),
    ] {
        let path = FloorPath::new(&pts).unwrap();
        let p = plan::plan(&g, &path, &PlanParams::default(), &mut Silent).unwrap();
        assert_eq!(p.arrived.is_some(), arrives, "{pts:?}: {:?}", p.notes);
        if !arrives {
            assert_eq!(p.notes, vec![plan::NO_STAND.to_string()]);
            assert!(p.arc_length >= 2.0);
        }
    }
}

/// The default library (made by the project's synthesizer) has idle, start and stop clips:
/// a straight path is walked at walking pace, without stopping on the way.
#[test]
fn the_default_library_walks_a_line_without_dawdling() {
    let (s, ms) = default_library();
    let (an, mg) = graph_of(&s, &ms);
    let g = PlanGraph::new(&an, &mg);
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 6.0)]).unwrap();
    let p = plan::plan(&g, &path, &PlanParams::default(), &mut Silent).unwrap();
    assert!(p.notes.is_empty(), "{:?}", p.notes);
    // Slower than the slow walk (0.9 m/s) over the whole path would be dawdling.
    let seconds = p.frames as f64 / 30.0;
    assert!(seconds <= 6.0 / 0.9, "{seconds:.1} s for 6 m");
    assert!(p.mean_deviation_cm <= 15.0, "mean {}", p.mean_deviation_cm);
    assert!(p.max_deviation_cm <= 50.0, "max {}", p.max_deviation_cm);
}

/// A walk that comes to a stand near the path's end has arrived: it does not stand on, waiting
/// for a cap. Node 0 walks 1 m and slows to a stand (node 1, which only stands).
#[test]
fn a_stand_near_the_end_ends_the_walk() {
    let mut track: Vec<(f64, f64)> = (0..25).map(|f| (0.0, f as f64 * 0.04)).collect();
    let mut z = 0.96;
    for k in (0..8).rev() {
        z += 0.005 * k as f64;
        track.push((0.0, z));
    }
    let stop = PlanEdge::new(
        0,
        1,
        track,
        0.0,
        FloorTransform {
            theta: 0.0,
            x0: 0.0,
            z0: z,
        },
        Vec::new(),
    );
    let stand = PlanEdge::new(
        1,
        1,
        vec![(0.0, 0.0); 10],
        0.0,
        FloorTransform::IDENTITY,
        Vec::new(),
    );
    assert!(stop.ends_standing(30.0));
    let g = PlanGraph {
        edges: vec![stop, stand],
        out: vec![vec![0], vec![1]],
        starts: vec![0],
    };
    // The stand is 1.1 m along a 1.3 m path: within 0.5 m of the end.
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 1.3)]).unwrap();
    let p = plan::plan(&g, &path, &PlanParams::default(), &mut Silent).unwrap();
    assert!(p.notes.is_empty(), "{:?}", p.notes);
    assert_eq!(p.edges, vec![0]);
    assert_eq!(p.frames, g.edges[0].track.len());
}

/// Toward a goal, a placement that fails does not end the walk: the search goes on to the
/// next, past the path's end if it must, and the walk ends at the first that is reached.
#[test]
fn toward_a_goal_the_search_goes_on_past_failed_placements() {
    // Edges of 5 frames, 4 cm a frame: each ends 20 cm further along +z.
    let g = toy_graph(&[(0, 0, 5, 0.0, 0.04)]);
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 2.0)]).unwrap();
    let p = PlanParams::default();
    // Placements within 1 m of (0, 2.2) succeed only from z = 2.0 on: those before fail.
    let goal = NearPoint {
        at: (0.0, 2.2),
        radius: 1.0,
        refuse_below_z: 2.0,
        refused: AtomicUsize::new(0),
    };
    let plan = plan::plan_to(&g, &path, &p, Some(&goal), &mut Silent).unwrap();
    assert!(plan.reached_goal, "{:?}", plan.notes);
    assert!(goal.refused.load(Relaxed) > 0, "no placement failed");
    // Edge ends come every 20 cm from 0.16 m: the first at or past z = 2.0 is at 2.16 m,
    // past the path's end, where the walk stops.
    let last = plan.frames as f64;
    assert_eq!(plan.frames % 5, 0);
    assert!(
        (last * 0.04 - 0.04 - 2.16).abs() < 1e-9,
        "ended at frame {last}"
    );
    // Without a goal the walk ends at the path's end.
    let plain = plan::plan(&g, &path, &p, &mut Silent).unwrap();
    assert!(!plain.reached_goal);
    assert!(plain.frames < plan.frames);
    // A goal nothing reaches: the walk gives up with a note instead of looping.
    let never = NearPoint {
        at: (0.0, 2.2),
        radius: 1.0,
        refuse_below_z: f64::INFINITY,
        refused: AtomicUsize::new(0),
    };
    let lost = plan::plan_to(&g, &path, &p, Some(&never), &mut Silent).unwrap();
    assert!(!lost.reached_goal);
    assert!(!lost.notes.is_empty(), "no note");
}
