//! A walk that goes on from another (issue 14 §1, the paper's coordination repeated): planned
//! with `PlanParams::start`, its first edge leaves where the last one's last edge ends, placed
//! there, so the two walks played one after the other are the one walk of all their edges.

mod common;
use common::*;
use walkreach::graph::Silent;
use walkreach::plan::{self, walk_edges, Continue, FloorPath, PlanParams};

#[test]
fn a_walk_goes_on_from_where_the_last_one_ended() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let g = &lib.pg;
    let paths = walkreach::plan::suite::suite(6, 3);
    let mut continued = 0;
    for pair in paths.chunks(2) {
        let (first, then) = (&pair[0], &pair[1]);
        let p = PlanParams::default();
        let a = plan::plan(g, &FloorPath::new(&first.points).unwrap(), &p, &mut Silent).unwrap();
        let c = Continue::after_walk(g, &a.edges, a.start).unwrap();
        let last = c.after;
        // The next path, moved to start where the character stands and turned to set off the
        // way it faces (turning round on the spot first is a question for the library).
        let (rx, rz) = c.root(g);
        let facing = g.edges[last].end_heading + c.place.theta;
        let turn = walkreach::graph::distance::FloorTransform {
            theta: facing - FloorPath::new(&then.points).unwrap().start_heading(),
            x0: 0.0,
            z0: 0.0,
        };
        let (x0, z0) = then.points[0];
        let points: Vec<(f64, f64)> = then
            .points
            .iter()
            .map(|&(x, z)| {
                let (x, z) = turn.apply(x - x0, z - z0);
                (x + rx, z + rz)
            })
            .collect();
        let path = FloorPath::new(&points).unwrap();
        let params = PlanParams {
            start: Some(c),
            ..PlanParams::default()
        };
        let b = plan::plan(g, &path, &params, &mut Silent).unwrap();
        let name = format!("{} then {}", first.name, then.name);
        assert!(
            c.edges(g).contains(&b.edges[0]),
            "{name}: {} does not follow {last}",
            b.edges[0]
        );
        assert_eq!(b.start, c.place(g), "{name}");
        // The same inputs, the same walk.
        assert_eq!(
            plan::plan(g, &path, &params, &mut Silent).unwrap().edges,
            b.edges,
            "{name}"
        );
        // It follows its own path as a walk from anywhere does.
        assert!(
            b.mean_deviation_cm < 15.0,
            "{name}: {} cm",
            b.mean_deviation_cm
        );
        // Played one after the other, the two are the walk of all their edges.
        let ma = lib.mg.play_from(&lib.an, &walk_edges(g, &a), a.start);
        let mb = lib.mg.play_from(&lib.an, &walk_edges(g, &b), b.start);
        let mut ab = a.clone();
        ab.edges.extend(&b.edges);
        let whole = lib.mg.play_from(&lib.an, &walk_edges(g, &ab), a.start);
        assert_eq!(whole.frames, ma.frames + mb.frames, "{name}");
        for (k, r) in ma.root.iter().chain(&mb.root).enumerate() {
            assert!(
                r.distance(whole.root[k]) < 1e-9,
                "{name}: root of frame {k}"
            );
        }
        for (k, q) in ma.local.iter().chain(&mb.local).enumerate() {
            assert!(q.abs_diff_eq(whole.local[k], 1e-9), "{name}: joint {k}");
        }
        continued += 1;
    }
    assert_eq!(continued, 3);
}

#[test]
fn a_walk_cannot_go_on_from_an_edge_the_graph_has_not() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let path = FloorPath::new(&[(0.0, 0.0), (0.0, 3.0)]).unwrap();
    let params = PlanParams {
        start: Some(Continue {
            after: lib.pg.edges.len(),
            place: walkreach::graph::distance::FloorTransform::IDENTITY,
        }),
        ..PlanParams::default()
    };
    let e = plan::plan(&lib.pg, &path, &params, &mut Silent).unwrap_err();
    assert!(e.to_string().contains("cannot go on from edge"), "{e}");
}
