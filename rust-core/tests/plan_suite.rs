//! The planner on paths nobody tuned it for (`plan::suite`, a few of its seeded paths; the
//! benchmark runs fifty), the same walk on any number of threads, and the reachable-set bound
//! changing the expansions, never the walk.

mod common;
use common::*;
use walkreach::graph::Silent;
use walkreach::plan::{self, suite, FloorPath, Plan, PlanGraph, PlanParams, Reach};
use walkreach::{Motion, Skeleton};

/// Targets of issue 10: mean deviation and max deviation over the walk (cm).
const MEAN_CM: f64 = 10.0;
const MAX_CM: f64 = 50.0;

/// The search graph of clips `ms` on `s` (the motion graph at 5 cm).
fn graph(s: &Skeleton, ms: &[Motion]) -> PlanGraph {
    let (an, mg) = graph_of(s, ms);
    PlanGraph::new(&an, &mg)
}

fn plan_on(g: &PlanGraph, reach: &Reach, points: &[(f64, f64)], p: &PlanParams) -> Plan {
    let path = FloorPath::new(points).unwrap();
    plan::plan_with(g, reach, &path, p, None, &mut Silent).unwrap()
}

fn fits(p: &Plan) -> bool {
    p.mean_deviation_cm <= MEAN_CM && p.max_deviation_cm <= MAX_CM && p.notes.is_empty()
}

/// One path of each kind (seed 1): on CMU 16_11 … 16_32, every one within the targets.
#[test]
fn random_drawn_paths_on_cmu_walks_stay_within_the_targets() {
    let Some(dir) = cmu_or_skip("random_drawn_paths_on_cmu_walks_stay_within_the_targets") else {
        return;
    };
    let (s, ms) = cmu_walks(&dir, 11..=32);
    let g = graph(&s, &ms);
    let p = PlanParams::default();
    let reach = Reach::new(&g, p.horizon_frames());
    for sp in suite::suite(suite::Kind::ALL.len(), 1) {
        let r = plan_on(&g, &reach, &sp.points, &p);
        assert!(
            fits(&r),
            "{}: mean {:.1} cm, max {:.1} cm, {:?}",
            sp.name,
            r.mean_deviation_cm,
            r.max_deviation_cm,
            r.notes
        );
    }
}

/// One path of each kind (seed 1) on the default library: within the targets, or beyond the
/// library, where exact branch and bound misses them too (its corners: the library turns
/// 90° in two steps or veers 60° over 3 s, and nothing between).
#[test]
fn random_drawn_paths_on_the_default_library_stay_within_the_targets_or_beyond_the_library() {
    let (s, ms) = default_library();
    let g = graph(&s, &ms);
    let p = PlanParams::default();
    let reach = Reach::new(&g, p.horizon_frames());
    let mut beyond = 0;
    for sp in suite::suite(suite::Kind::ALL.len(), 1) {
        let r = plan_on(&g, &reach, &sp.points, &p);
        if fits(&r) {
            continue;
        }
        let exact = plan_on(&g, &reach, &sp.points, &p.clone().exact());
        assert!(
            !fits(&exact),
            "{}: the default search missed the targets (mean {:.1}, max {:.1} cm) where exact \
             met them (mean {:.1}, max {:.1} cm)",
            sp.name,
            r.mean_deviation_cm,
            r.max_deviation_cm,
            exact.mean_deviation_cm,
            exact.max_deviation_cm
        );
        beyond += 1;
    }
    // Most paths a person draws are within the library.
    assert!(beyond <= 1, "{beyond} of 5 paths beyond the library");
}

/// The options the thread and worker tests plan with: the default search, exact branch and
/// bound, and the default search with a task cap so small that most horizons stop at it (a
/// capped task run under an older line than its own is run again: without that, the walks
/// differ).
fn modes() -> [PlanParams; 3] {
    [
        PlanParams::default(),
        PlanParams::default().exact(),
        PlanParams {
            task_cap: 40,
            ..PlanParams::default()
        },
    ]
}

/// Where the small cap of [`modes`] must have stopped horizons (or the test shows nothing).
fn check_capped(p: &PlanParams, plan: &walkreach::plan::Plan) {
    if p.task_cap == 40 {
        assert!(
            plan.stats.guarantee.capped > 0,
            "no horizon reached the cap"
        );
    }
}

/// The walk is bit-identical whether the search runs on one thread or several, exact, with
/// the default tolerance and with the task cap.
#[test]
fn the_walk_is_the_same_on_one_thread_and_on_several() {
    let (s, ms) = default_library();
    let g = graph(&s, &ms);
    let corner = [(0.0, 0.0), (0.0, 4.0), (4.0, 4.0)];
    let curve = suite::path(suite::Kind::Curve, 2).points;
    for p in modes() {
        let reach = Reach::new(&g, p.horizon_frames());
        for points in [&corner[..], &curve[..]] {
            let one = plan_on(
                &g,
                &reach,
                points,
                &PlanParams {
                    threads: 1,
                    ..p.clone()
                },
            );
            for threads in [2, 3] {
                let many = plan_on(
                    &g,
                    &reach,
                    points,
                    &PlanParams {
                        threads,
                        ..p.clone()
                    },
                );
                assert_eq!(one.edges, many.edges, "{threads} threads");
                assert_eq!(one.f.to_bits(), many.f.to_bits(), "{threads} threads");
                assert_eq!(one.stats.guarantee, many.stats.guarantee);
                assert_eq!(many.stats.threads, threads);
                check_capped(&p, &many);
            }
        }
    }
}

/// A plan run a wave at a time, its tasks sent as bytes to workers that got the search graph
/// and the plan as bytes (as the page's worker pool does) and run there last task first, is
/// the walk `plan_with` finds, bit for bit, for any wave width.
#[test]
fn a_session_whose_tasks_run_elsewhere_finds_the_same_walk() {
    let (s, ms) = default_library();
    let g = graph(&s, &ms);
    // The worker's side: the graph from bytes, its own tables.
    let remote = PlanGraph::from_bytes(&g.to_bytes().unwrap()).unwrap();
    assert_eq!(remote.edges.len(), g.edges.len());
    let corner = [(0.0, 0.0), (0.0, 4.0), (4.0, 4.0)];
    let curve = suite::path(suite::Kind::Curve, 2).points;
    for p in modes() {
        let reach = Reach::new(&g, p.horizon_frames());
        let remote_reach = Reach::new(&remote, p.horizon_frames());
        for points in [&corner[..], &curve[..]] {
            let one = plan_on(&g, &reach, points, &p);
            for width in [1, 2, 5] {
                let p = PlanParams {
                    threads: width,
                    ..p.clone()
                };
                let path = FloorPath::new(points).unwrap();
                let mut session = plan::Session::new(&g, path, &p, &mut Silent).unwrap();
                let worker =
                    plan::Worker::from_bytes(&remote, &session.worker().to_bytes().unwrap())
                        .unwrap();
                let mut waves = 0;
                while let Some(wave) = session.next(&g, &reach, &mut Silent) {
                    assert!(wave.len() <= width);
                    let wave = plan::Wave::from_bytes(&wave.to_bytes().unwrap()).unwrap();
                    let mut found: Vec<_> = (0..wave.len())
                        .rev()
                        .map(|i| {
                            worker
                                .run(&remote, &remote_reach, &wave, i)
                                .to_bytes()
                                .unwrap()
                        })
                        .collect();
                    found.reverse();
                    session.feed(
                        found
                            .iter()
                            .map(|b| plan::Found::from_bytes(b).unwrap())
                            .collect(),
                    );
                    waves += 1;
                }
                let many = session.finish(&g, &reach, &mut Silent);
                assert!(waves > 1);
                assert_eq!(one.edges, many.edges, "width {width}");
                assert_eq!(one.f.to_bits(), many.f.to_bits(), "width {width}");
                assert_eq!(one.stats.guarantee, many.stats.guarantee);
                check_capped(&p, &many);
                assert_eq!(many.stats.threads, width);
                if width == 1 {
                    assert_eq!(one.stats.expanded, many.stats.expanded);
                }
            }
        }
    }
}

/// Bytes that are not a wave, a result or a graph are refused with a message, not a panic.
#[test]
fn worker_bytes_that_are_not_a_plan_are_refused() {
    for bytes in [&b""[..], &[0xff; 7][..], &[3, 1, 2][..]] {
        let e = plan::Wave::from_bytes(bytes).unwrap_err().to_string();
        assert!(e.starts_with("the planner's wave could not be read"), "{e}");
        assert!(plan::Found::from_bytes(bytes).is_err());
        assert!(PlanGraph::from_bytes(bytes).is_err());
    }
}

/// A graph, a wave and a task result that decode but are not of this graph (an index past
/// the end: found by scripts/fuzz-wasm.mjs) are refused in words before anything is searched.
#[test]
fn worker_bytes_that_decode_but_do_not_fit_the_graph_are_refused() {
    let (s, ms) = default_library();
    let g = graph(&s, &ms);
    let mut bent = g.clone();
    bent.edges[0].to = g.out.len() + 90;
    let e = PlanGraph::from_bytes(&bent.to_bytes().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("edge 0 does not join two of its"), "{e}");
    let mut bent = g.clone();
    bent.out[0].push(g.edges.len() + 5);
    let e = PlanGraph::from_bytes(&bent.to_bytes().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("node 0 lists edge"), "{e}");
    let mut bent = g.clone();
    bent.edges[1].track[0].0 = f64::NAN;
    let e = PlanGraph::from_bytes(&bent.to_bytes().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("not finite"), "{e}");
    // A wave planned on the graph, read by a worker of a smaller one: its tasks' walks and
    // nodes are past that graph's.
    let p = PlanParams {
        threads: 2,
        ..modes()[0].clone()
    };
    let reach = Reach::new(&g, p.horizon_frames());
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 4.0), (4.0, 4.0)]).unwrap();
    let mut session = plan::Session::new(&g, path, &p, &mut Silent).unwrap();
    let wave = session.next(&g, &reach, &mut Silent).unwrap();
    // One node with one edge that loops on it.
    let mut small = PlanGraph {
        edges: g.edges[..1].to_vec(),
        out: vec![vec![0]],
        starts: vec![0],
    };
    small.edges[0].from = 0;
    small.edges[0].to = 0;
    let worker = plan::Worker::from_bytes(&small, &session.worker().to_bytes().unwrap()).unwrap();
    let e = worker
        .wave_from_bytes(&small, &wave.to_bytes().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("is not a walk on this graph"), "{e}");
    // On its own graph the same wave reads, and its results too.
    let worker = plan::Worker::from_bytes(&g, &session.worker().to_bytes().unwrap()).unwrap();
    let wave = worker
        .wave_from_bytes(&g, &wave.to_bytes().unwrap())
        .unwrap();
    let found = worker.run(&g, &reach, &wave, 0).to_bytes().unwrap();
    assert!(worker.found_from_bytes(&g, &found).is_ok());
}

/// Exact search with the reachable-set bound finds the walks it finds without it, with far
/// fewer expansions (a 2 s horizon: without the bound a 3 s one takes minutes).
#[test]
fn the_reach_bound_changes_expansions_not_walks() {
    let (s, ms) = default_library();
    let g = graph(&s, &ms);
    // (To the path's end: without the bound, exact search toward an arrival runs into its
    // expansion cap.)
    let p = PlanParams {
        horizon_s: 2.0,
        arrive: false,
        ..PlanParams::default().exact()
    };
    let reach = Reach::new(&g, p.horizon_frames());
    for sp in [
        suite::path(suite::Kind::S, 3),
        suite::path(suite::Kind::Spiral, 2),
    ] {
        let with = plan_on(&g, &reach, &sp.points, &p);
        let without = plan_on(
            &g,
            &reach,
            &sp.points,
            &PlanParams {
                reach_bound: false,
                ..p.clone()
            },
        );
        assert!(without.notes.is_empty(), "{}: {:?}", sp.name, without.notes);
        assert_eq!(with.edges, without.edges, "{}", sp.name);
        assert_eq!(with.f.to_bits(), without.f.to_bits());
        assert!(
            with.stats.expanded * 4 < without.stats.expanded,
            "{}: {} vs {} expansions",
            sp.name,
            with.stats.expanded,
            without.stats.expanded
        );
    }
}

/// The suite is what its seeds make, path for path (so a benchmark's numbers can be rerun).
#[test]
fn the_suite_is_deterministic_and_drawn_like() {
    let a = suite::suite(50, 1);
    assert_eq!(a, suite::suite(50, 1));
    assert_eq!(a.len(), 50);
    for sp in &a {
        let path = FloorPath::new(&sp.points).unwrap();
        assert!(
            (4.0..=30.0).contains(&path.length()),
            "{}: {:.1} m",
            sp.name,
            path.length()
        );
        assert_eq!(sp.points[0], (0.0, 0.0));
    }
    for kind in suite::Kind::ALL {
        assert_eq!(a.iter().filter(|p| p.kind == kind).count(), 10);
    }
}
