//! The recorded search (issue 13 §3, §7): replayed, the trace gives the walk the search
//! returned and the counts it reported, horizon by horizon; recording changes nothing the
//! search does; the cap keeps a prefix of the full record and the counts whole.

mod common;
use common::*;
use walkreach::graph::Silent;
use walkreach::plan::trace::{Event, HorizonTrace, SearchTrace, ROOT};
use walkreach::plan::{self, suite, FloorPath, Plan, PlanGraph, PlanParams, Reach};

fn plan_on(g: &PlanGraph, reach: &Reach, points: &[(f64, f64)], p: &PlanParams) -> Plan {
    let path = FloorPath::new(points).unwrap();
    plan::plan_with(g, reach, &path, p, None, &mut Silent).unwrap()
}

/// The edges of walk `w` of a horizon's log, from the horizon's root.
fn edges_of(h: &HorizonTrace, w: u32) -> Vec<u32> {
    let mut out = Vec::new();
    let mut at = w;
    while at != ROOT {
        let walk = h.log.walks[at as usize];
        out.push(walk.edge);
        at = walk.parent;
    }
    out.reverse();
    out
}

/// Replays one horizon's events: the expansions and cuts they add up to, and the walk they
/// end with (the incumbent, or the kept dive where it is better), with its f.
fn replay(h: &HorizonTrace) -> (u64, u64, Option<(f64, Vec<u32>)>) {
    let (mut expanded, mut cut) = (0, 0);
    let mut best: Option<(f64, u32)> = None;
    let mut dive: Option<(f64, u32)> = None;
    for e in &h.log.events {
        expanded += e.expansions();
        cut += e.cuts();
        match *e {
            Event::Seed { first, count, f } if count > 0 => best = Some((f, first + count - 1)),
            Event::Best { walk, f } => {
                if let Some((u, _)) = best {
                    assert!(f < u, "an incumbent no better than the one before");
                }
                assert_eq!(h.log.walks[walk as usize].f, f, "the incumbent's f");
                best = Some((f, walk));
            }
            Event::Dive {
                first,
                count,
                f,
                kept: true,
                ..
            } if count > 0 => dive = Some((f, first + count - 1)),
            _ => {}
        }
    }
    let end = match (best, dive) {
        (Some(b), Some(d)) if d.0 < b.0 => Some(d),
        (None, Some(d)) => Some(d),
        (b, _) => b,
    };
    (expanded, cut, end.map(|(f, w)| (f, edges_of(h, w))))
}

/// Checks a complete trace against its plan.
fn check(name: &str, plan: &Plan, trace: &SearchTrace) {
    assert!(!trace.horizons.is_empty(), "{name}: no horizon recorded");
    let edges: Vec<u32> = plan.edges.iter().map(|&e| e as u32).collect();
    assert_eq!(trace.committed_walk(), edges, "{name}: the committed walk");
    let total: u64 = trace.horizons.iter().map(|h| h.expanded).sum();
    let cuts: u64 = trace.horizons.iter().map(|h| h.cut).sum();
    assert_eq!(total, plan.stats.expanded, "{name}: expansions");
    assert_eq!(cuts, plan.stats.cut, "{name}: cuts");
    for (i, h) in trace.horizons.iter().enumerate() {
        assert!(h.complete(), "{name}: horizon {i} not wholly recorded");
        let (expanded, cut, walk) = replay(h);
        assert_eq!(expanded, h.expanded, "{name}: horizon {i}'s expansions");
        assert_eq!(cut, h.cut, "{name}: horizon {i}'s cuts");
        let walk = walk.expect("a horizon that committed has a walk");
        assert_eq!(Some(walk.0), h.f, "{name}: horizon {i}'s f");
        assert_eq!(walk.1, h.walk, "{name}: horizon {i}'s walk");
        assert!(
            h.walk.starts_with(&h.committed) || h.committed.is_empty(),
            "{name}: horizon {i} committed what its walk does not start with"
        );
    }
}

/// Seeded paths of every kind, the default search and exact branch and bound: the trace
/// replays to the plan's walk and counts, and recording changes neither.
#[test]
fn the_trace_replays_to_the_walk_and_counts_of_the_search() {
    let (s, ms) = default_library();
    let (an, mg) = graph_of(&s, &ms);
    let g = PlanGraph::new(&an, &mg);
    let base = PlanParams::default();
    let reach = Reach::new(&g, base.horizon_frames());
    let modes = [
        ("default", base.clone()),
        (
            "exact",
            PlanParams {
                max_expansions: 200_000,
                ..base.clone().exact()
            },
        ),
    ];
    let mut horizons = 0;
    for sp in suite::suite(suite::Kind::ALL.len(), 3) {
        for (mode, p) in &modes {
            let name = format!("{} ({mode})", sp.name);
            let plain = plan_on(&g, &reach, &sp.points, p);
            let traced = PlanParams {
                trace_walks: u32::MAX,
                ..p.clone()
            };
            let r = plan_on(&g, &reach, &sp.points, &traced);
            assert!(plain.trace.is_none());
            assert_eq!(r.edges, plain.edges, "{name}: recording changed the walk");
            assert_eq!(r.f.to_bits(), plain.f.to_bits(), "{name}");
            assert_eq!(
                (r.stats.expanded, r.stats.cut, r.stats.committed_steps),
                (
                    plain.stats.expanded,
                    plain.stats.cut,
                    plain.stats.committed_steps
                ),
                "{name}: recording changed the search"
            );
            let trace = r.trace.as_deref().expect("a trace was asked for");
            check(&name, &r, trace);
            horizons += trace.horizons.len();
            // The same inputs, the same record.
            let again = plan_on(&g, &reach, &sp.points, &traced);
            assert!(
                again.trace.as_deref() == Some(trace),
                "{name}: not deterministic"
            );
        }
    }
    println!("{horizons} horizons replayed");
}

/// A cap on what is recorded: each horizon keeps at most that many walks, a prefix of the
/// whole record (every event up to the first that did not fit), and its counts whole.
#[test]
fn the_cap_keeps_a_prefix_and_the_counts() {
    let (s, ms) = default_library();
    let (an, mg) = graph_of(&s, &ms);
    let g = PlanGraph::new(&an, &mg);
    let p = PlanParams::default();
    let reach = Reach::new(&g, p.horizon_frames());
    let points = &suite::suite(2, 11)[1].points;
    let whole = plan_on(
        &g,
        &reach,
        points,
        &PlanParams {
            trace_walks: u32::MAX,
            ..p.clone()
        },
    );
    let cap = 60;
    let capped = plan_on(
        &g,
        &reach,
        points,
        &PlanParams {
            trace_walks: cap,
            ..p.clone()
        },
    );
    assert_eq!(capped.edges, whole.edges);
    let (a, b) = (whole.trace.unwrap(), *capped.trace.unwrap());
    assert_eq!(b.cap, cap);
    assert_eq!(a.horizons.len(), b.horizons.len());
    let mut cut_short = 0;
    for (i, (h, c)) in a.horizons.iter().zip(&b.horizons).enumerate() {
        assert!(c.log.walks.len() <= cap as usize, "horizon {i}");
        assert_eq!((c.expanded, c.cut), (h.expanded, h.cut), "horizon {i}");
        assert_eq!((&c.walk, &c.committed), (&h.walk, &h.committed));
        let (n, m) = (c.log.events.len(), c.log.walks.len());
        assert_eq!(c.log.events[..], h.log.events[..n], "horizon {i}'s events");
        assert_eq!(c.log.walks[..], h.log.walks[..m], "horizon {i}'s walks");
        if !c.complete() {
            cut_short += 1;
            // The first event left out is one that did not fit.
            let next = &h.log.events[n];
            let made = match *next {
                Event::Expand { count, .. }
                | Event::Seed { count, .. }
                | Event::Dive { count, .. } => count,
                _ => 0,
            };
            assert!(
                m + made as usize > cap as usize,
                "horizon {i} stopped early"
            );
        } else {
            assert_eq!(n, h.log.events.len(), "horizon {i} is whole");
        }
    }
    assert!(cut_short > 0, "the cap of {cap} walks cut no horizon short");
    // A recorded search runs one task at a time: the same record asked for on three threads.
    let three = plan_on(
        &g,
        &reach,
        points,
        &PlanParams {
            trace_walks: cap,
            threads: 3,
            ..p.clone()
        },
    );
    assert!(
        three.trace.as_deref() == Some(&b),
        "the record depends on the threads"
    );
    assert_eq!(three.stats.threads, 1);
}

/// The manipulation planner's search, recorded: the placements where FABRIK was tried are
/// marked on the walks that ended there, converged or not; the walk that reached ends at a
/// converged one, and the record replays to the walk kept.
#[test]
fn the_reach_search_records_where_fabrik_was_tried() {
    use glam::DVec3;
    use walkreach::reach::{self, ReachParams, ReachResult};
    let (s, ms) = default_library();
    let (an, mg) = graph_of(&s, &ms);
    let pg = PlanGraph::new(&an, &mg);
    let mut p = ReachParams::default();
    p.plan.trace_walks = u32::MAX;
    let tables = Reach::new(&pg, p.plan.horizon_frames());
    let target = DVec3::new(0.4, 1.0, 3.0);
    let r = reach::plan_reach(&s, &an, &mg, &pg, &tables, target, None, &p, &mut Silent).unwrap();
    assert_eq!(r.result, ReachResult::Reached, "{}", r.message);
    // Recording changes nothing the planner does: the same walk, placements and words.
    let plain = reach::plan_reach(
        &s,
        &an,
        &mg,
        &pg,
        &tables,
        target,
        None,
        &ReachParams::default(),
        &mut Silent,
    )
    .unwrap();
    assert_eq!(plain.walk.edges, r.walk.edges);
    assert_eq!(plain.message, r.message);
    assert_eq!(plain.candidates, r.candidates);
    assert_eq!(plain.tried, r.tried);
    let trace = r.walk.trace.as_deref().expect("a trace was asked for");
    check("reach", &r.walk, trace);
    let tried: Vec<_> = trace
        .horizons
        .iter()
        .flat_map(|h| h.log.walks.iter())
        .filter_map(|w| w.tried)
        .collect();
    assert!(tried.contains(&true), "no converged placement recorded");
    // The last horizon's walk ends where FABRIK converged.
    let last = trace.horizons.last().unwrap();
    let (_, _, walk) = replay(last);
    let end = last
        .log
        .walks
        .iter()
        .enumerate()
        .rev()
        .find(|(i, _)| edges_of(last, *i as u32) == walk.as_ref().unwrap().1)
        .map(|(_, w)| *w)
        .unwrap();
    assert_eq!(
        end.tried,
        Some(true),
        "the walk kept does not end at a converged placement"
    );
    // Plain walks try nothing.
    let plain = plan_on(
        &pg,
        &tables,
        &[(0.0, 0.0), (0.0, 3.0)],
        &PlanParams {
            trace_walks: u32::MAX,
            ..PlanParams::default()
        },
    );
    let none = plain
        .trace
        .unwrap()
        .horizons
        .iter()
        .flat_map(|h| h.log.walks.clone())
        .all(|w| w.tried.is_none());
    assert!(none);
}

/// The squared distance from `p` to the segment `a`–`b` (the test's own, with glam's vectors).
fn to_segment2(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    use glam::DVec2;
    let (p, a, b) = (DVec2::from(p), DVec2::from(a), DVec2::from(b));
    let along = b - a;
    if along == DVec2::ZERO {
        return p.distance_squared(a);
    }
    let t = ((p - a).dot(along) / along.length_squared()).clamp(0.0, 1.0);
    p.distance_squared(a + along * t)
}

/// Douglas–Peucker on lines made to have an answer: a straight line keeps its two ends, a
/// corner keeps its corner, a bump under the tolerance is dropped and one over it kept, and
/// every point dropped lies within the tolerance of the segment that replaced it.
#[test]
fn a_track_is_simplified_to_within_its_tolerance() {
    use walkreach::plan::trace::simplify;
    let mut keep = Vec::new();
    let straight: Vec<(f64, f64)> = (0..50)
        .map(|k| (k as f64 * 0.03, k as f64 * 0.01))
        .collect();
    simplify(&straight, 0.01, &mut keep);
    assert_eq!(keep, [0, 49]);
    let corner: Vec<(f64, f64)> = (0..=20)
        .map(|k| {
            if k <= 10 {
                (k as f64 * 0.1, 0.0)
            } else {
                (1.0, (k - 10) as f64 * 0.1)
            }
        })
        .collect();
    simplify(&corner, 0.01, &mut keep);
    assert_eq!(keep, [0, 10, 20]);
    let bump = |h: f64| -> Vec<(f64, f64)> {
        (0..=10)
            .map(|k| (k as f64 * 0.1, if k == 5 { h } else { 0.0 }))
            .collect()
    };
    simplify(&bump(0.009), 0.01, &mut keep);
    assert_eq!(keep, [0, 10]);
    simplify(&bump(0.011), 0.01, &mut keep);
    assert_eq!(keep, [0, 5, 10]);
    // 0, or not a number: only points exactly on the segment that replaces them go (the
    // flat's ends beside the bump are off the chord to its top; the rest are on the flat).
    simplify(&bump(0.011), 0.0, &mut keep);
    assert_eq!(keep, [0, 4, 5, 6, 10]);
    simplify(&bump(0.011), f64::NAN, &mut keep);
    assert_eq!(keep, [0, 4, 5, 6, 10]);
    for short in [&[][..], &[(1.0, 2.0)][..], &[(1.0, 2.0), (1.0, 2.0)][..]] {
        simplify(short, 0.01, &mut keep);
        assert_eq!(keep, (0..short.len()).collect::<Vec<_>>());
    }
    // Seeded wiggly lines: each dropped point is within the tolerance of its kept segment.
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..200 {
        let n = 2 + (next() * 300.0) as usize;
        let tol = 0.001 + next() * 0.05;
        let (mut x, mut z, mut heading) = (0.0, 0.0, 0.0_f64);
        let line: Vec<(f64, f64)> = (0..n)
            .map(|_| {
                heading += (next() - 0.5) * 0.6;
                x += 0.04 * libm::cos(heading);
                z += 0.04 * libm::sin(heading);
                (x, z)
            })
            .collect();
        simplify(&line, tol, &mut keep);
        assert_eq!((keep[0], *keep.last().unwrap()), (0, n - 1));
        for pair in keep.windows(2) {
            for k in pair[0]..pair[1] {
                let d2 = to_segment2(line[k], line[pair[0]], line[pair[1]]);
                assert!(
                    d2 <= tol * tol,
                    "point {k} is {} m off, over {tol}",
                    d2.sqrt()
                );
            }
        }
    }
}

/// The walks a view draws: their tracks simplified to a centimetre keep each walk's numbers,
/// start and end where the full track does and stray from it by no more than the centimetre
/// (in f32, as the page gets them), and are far fewer points than a point a frame.
#[test]
fn recorded_walks_are_drawn_within_a_centimetre_with_far_fewer_points() {
    use walkreach::plan::trace::{walk_records, WALK};
    let (s, ms) = default_library();
    let (an, mg) = graph_of(&s, &ms);
    let g = PlanGraph::new(&an, &mg);
    let p = PlanParams {
        trace_walks: 20_000,
        ..PlanParams::default()
    };
    let reach = Reach::new(&g, p.horizon_frames());
    let (mut full_points, mut drawn_points, mut walks) = (0, 0, 0);
    for sp in suite::suite(suite::Kind::ALL.len(), 5) {
        let plan = plan_on(&g, &reach, &sp.points, &p);
        for h in &plan.trace.unwrap().horizons {
            let range = 0..h.log.walks.len();
            let (full_r, full) = walk_records(&g, &h.log, range.clone(), 0.0);
            let (drawn_r, drawn) = walk_records(&g, &h.log, range, 0.01);
            for w in 0..h.log.walks.len() {
                let (a, b) = (&full_r[w * WALK..][..WALK], &drawn_r[w * WALK..][..WALK]);
                assert_eq!(
                    [a[0], a[1], a[2], a[5]],
                    [b[0], b[1], b[2], b[5]],
                    "{}: walk {w}",
                    sp.name
                );
                let pts = |r: &[f64], v: &[f32]| -> Vec<(f64, f64)> {
                    (r[3] as usize..(r[3] + r[4]) as usize)
                        .map(|k| (v[2 * k] as f64, v[2 * k + 1] as f64))
                        .collect()
                };
                let (f, d) = (pts(a, &full), pts(b, &drawn));
                assert!(d.len() >= 2.min(f.len()) && d.len() <= f.len());
                assert_eq!(
                    (d.first(), d.last()),
                    (f.first(), f.last()),
                    "{}: walk {w}'s ends",
                    sp.name
                );
                for q in &f {
                    let near = d
                        .windows(2)
                        .map(|s| to_segment2(*q, s[0], s[1]))
                        .fold(f64::INFINITY, f64::min);
                    let near = if d.len() == 1 {
                        to_segment2(*q, d[0], d[0])
                    } else {
                        near
                    };
                    // f32 coordinates a few metres from the origin: ~1 µm of rounding.
                    assert!(
                        near.sqrt() <= 0.01 + 1e-5,
                        "{}: walk {w} strays {} m",
                        sp.name,
                        near.sqrt()
                    );
                }
            }
            full_points += full.len() / 2;
            drawn_points += drawn.len() / 2;
            walks += h.log.walks.len();
        }
    }
    println!("{walks} walks: {full_points} points a frame, {drawn_points} within 1 cm");
    assert!(walks > 10_000);
    assert!(
        drawn_points * 2 < full_points,
        "{drawn_points} of {full_points} points kept"
    );
    assert!(
        drawn_points < walks * 3,
        "{drawn_points} points for {walks} walks"
    );
}
