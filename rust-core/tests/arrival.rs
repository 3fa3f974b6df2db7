//! Arrival: where the library can stand, a planned walk ends standing at the path's end, facing
//! the way it ends, its feet planted, its fit kept; where it cannot, the walk ends with both
//! feet on the floor. On the README's paths and seeded ones nobody tuned for, on the default
//! library and (when present) CMU's walks, which have no stop.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;

use common::{cmu_or_skip, cmu_walks, default_library, paths, WalkLibrary};
use walkreach::graph::Silent;
use walkreach::plan::{
    self, heading_of, turn_between, Ending, FloorPath, Plan, PlanParams, Synthesized,
    ARRIVE_FACING_DEG, STANDING_SPEED,
};
use walkreach::quality::{double_support, FootPoints};
use walkreach::{fk, Skeleton};

impl WalkLibrary {
    fn params(&self, arrive: bool) -> PlanParams {
        PlanParams {
            fps: self.an.params.fps,
            arrive,
            ..PlanParams::default()
        }
    }

    fn walk(&self, pts: &[(f64, f64)], arrive: bool) -> (Plan, Synthesized) {
        let path = FloorPath::new(pts).unwrap();
        let r = plan::plan(&self.pg, &path, &self.params(arrive), &mut Silent).unwrap();
        let w = plan::synthesize_walk(&self.an, &self.mg, &self.pg, &r, &self.s, Some(&self.feet));
        (r, w)
    }
}

/// What the motion itself says of its last frame: the root's floor distance from `end` (m),
/// its heading's turn from `heading` (degrees), its floor speed into the last frame (m/s), and
/// whether both feet are on the floor.
struct LastFrame {
    distance: f64,
    turned_deg: f64,
    speed: f64,
    both_down: bool,
}

fn last_frame(s: &Skeleton, w: &Synthesized, end: (f64, f64), heading: f64) -> LastFrame {
    let m = &w.motion;
    let n = m.frames;
    let (a, b) = (m.root[n - 2], m.root[n - 1]);
    let p = fk::forward(s, m);
    let feet = FootPoints::of(s).unwrap();
    LastFrame {
        distance: (b.x - end.0).hypot(b.z - end.1),
        turned_deg: turn_between(heading_of(m.local[(n - 1) * m.joints]), heading).to_degrees(),
        speed: (b.x - a.x).hypot(b.z - a.z) * m.fps,
        both_down: double_support(&p, &feet)[n - 1],
    }
}

/// Whether both feet's held plants hold the motion's last frame.
fn both_planted(w: &Synthesized) -> bool {
    let plants = w.plants.as_ref().unwrap();
    let last = w.motion.frames - 1;
    plants.left.iter().any(|r| r.contains(&last)) && plants.right.iter().any(|r| r.contains(&last))
}

#[test]
fn walks_on_the_default_library_arrive_standing_where_they_can() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let (mut arrived, mut fitting) = (0, 0);
    let mut bends = Vec::new();
    let all = paths(20);
    println!(
        "{:<16} {:>8} {:>7} {:>7} {:>9} {:>9} {:>8} {:>7}",
        "path", "end", "dist cm", "turn °", "mean cm", "max cm", "(before)", "expand"
    );
    for (name, pts) in &all {
        let path = FloorPath::new(pts).unwrap();
        let (r, w) = lib.walk(pts, true);
        let (before, _) = lib.walk(pts, false);
        let last = last_frame(&lib.s, &w, path.end(), path.end_heading());
        // The walk to the path's end within the planner's fit targets: one to arrive.
        let fits = before.mean_deviation_cm <= 10.0 && before.max_deviation_cm <= 50.0;
        fitting += fits as usize;
        println!(
            "{name:<16} {:>8} {:>7.1} {:>7.1} {:>9.1} {:>9.1} {:>4.1}/{:<4.1} {:>7}",
            match w.ending {
                Ending::Standing { .. } => "standing",
                Ending::DoubleSupport { .. } => "double",
                Ending::Goal => "goal",
                Ending::PathEnd => "path end",
            },
            last.distance * 100.0,
            last.turned_deg,
            r.mean_deviation_cm,
            r.max_deviation_cm,
            before.mean_deviation_cm,
            before.max_deviation_cm,
            r.stats.expanded
        );
        // The fit holds, arrived or not (the 50 cm; no overshoot bolted on), where
        // the walk to the path's end has it.
        assert!(
            r.max_deviation_cm <= 50.0_f64.max(before.max_deviation_cm),
            "{name}: max deviation {:.1} cm",
            r.max_deviation_cm
        );
        match (r.arrived, w.ending) {
            (
                Some(a),
                Ending::Standing {
                    moved_m,
                    turned_deg,
                    ..
                },
            ) => {
                arrived += 1;
                let st = a.stand;
                assert!(st.arrives(), "{name}: {st:?}");
                assert!(
                    (moved_m - st.distance).abs() < 1e-9,
                    "{name}: {moved_m} {st:?}"
                );
                assert!((turned_deg - st.turned.to_degrees()).abs() < 1e-9);
                assert!(turned_deg <= ARRIVE_FACING_DEG);
                bends.push((moved_m, turned_deg));
                assert!(r.mean_deviation_cm <= 10.0 && r.max_deviation_cm <= 50.0);
                // The motion's own last frame: at the end, facing along it, still.
                assert!(
                    last.distance < 1e-3,
                    "{name}: {:.1} cm from the end",
                    last.distance * 100.0
                );
                assert!(
                    (last.turned_deg - turned_deg).abs() < 1e-6,
                    "{name}: turned {:.1}°, planned {turned_deg:.1}°",
                    last.turned_deg
                );
                assert!(
                    last.speed < STANDING_SPEED,
                    "{name}: root at {:.2} m/s",
                    last.speed
                );
                assert!(
                    last.both_down && both_planted(&w),
                    "{name}: both feet are not planted at the stand"
                );
                assert!(r.notes.is_empty(), "{name}: {:?}", r.notes);
            }
            (None, Ending::DoubleSupport { shift }) => {
                assert!(
                    r.notes.iter().any(|n| n == plan::NO_STAND),
                    "{name}: {:?}",
                    r.notes
                );
                assert!(last.both_down, "{name}: ends mid-swing");
                let within = (plan::DOUBLE_SUPPORT_WITHIN_S * 30.0).round() as i64;
                assert!(shift.abs() <= within, "{name}: shifted {shift} frames");
            }
            (a, e) => panic!("{name}: arrived {a:?}, ending {e:?}"),
        }
    }
    println!(
        "arrived standing: {arrived} of {} ({fitting} walk to the path's end within the fit targets)",
        all.len()
    );
    let worst = bends
        .iter()
        .fold((0.0f64, 0.0f64), |w, b| (w.0.max(b.0), w.1.max(b.1)));
    println!(
        "the planned stands were bent up to {:.1} cm and {:.1}° onto the end",
        worst.0 * 100.0,
        worst.1
    );
    assert!(
        arrived * 10 >= fitting * 9,
        "only {arrived} of the {fitting} walks that fit arrive standing"
    );
}

#[test]
fn a_walk_asked_not_to_arrive_ends_where_it_reaches_the_path_end_at_a_double_support() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let (_, pts) = &paths(0)[0];
    let (r, w) = lib.walk(pts, false);
    assert!(r.arrived.is_none() && r.notes.is_empty(), "{:?}", r.notes);
    let path = FloorPath::new(pts).unwrap();
    let last = last_frame(&lib.s, &w, path.end(), path.end_heading());
    assert!(matches!(w.ending, Ending::DoubleSupport { .. }));
    assert!(last.both_down);
    // The walk as planned reaches the path's end at full speed.
    assert!(last.speed > 0.5, "{:.2} m/s", last.speed);
}

/// A 3 m leg, a 90° turn and a 3 m leg, drawn as the page resamples it (every 15 cm): the
/// library cannot stand there within the fit targets (it cannot follow the second leg closely
/// enough), so the walk falls back to the path's end.
fn corner_3_3() -> Vec<(f64, f64)> {
    let legs = [((0.0, 0.0), (0.0, 3.0)), ((0.0, 3.0), (3.0, 3.0))];
    let mut pts: Vec<(f64, f64)> = legs
        .iter()
        .flat_map(|&(a, b)| {
            (0..20).map(move |k| {
                (
                    a.0 + (b.0 - a.0) * k as f64 / 20.0,
                    a.1 + (b.1 - a.1) * k as f64 / 20.0,
                )
            })
        })
        .collect();
    pts.push((3.0, 3.0));
    pts
}

#[test]
fn a_walk_that_gives_up_arriving_keeps_what_it_walked_before_the_approach() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let pts = corner_3_3();
    let (fell_back, _) = lib.walk(&pts, true);
    let (plain, _) = lib.walk(&pts, false);
    assert!(fell_back.arrived.is_none());
    assert_eq!(fell_back.notes, vec![plan::NO_STAND.to_string()]);
    // The walk to the path's end, as if it had never tried to arrive …
    assert_eq!(fell_back.edges, plain.edges);
    assert_eq!(fell_back.f, plain.f);
    // … for the one approach that stood but strayed, and the approach searched again toward
    // the path's end: not two more tries, nor the whole path planned afresh (which took 2.7×
    // the plain walk's expansions, and in the page ran into its 10 s cap).
    let ratio = fell_back.stats.expanded as f64 / plain.stats.expanded as f64;
    println!(
        "fell back after {} expansions, the plain walk {} ({ratio:.2}×)",
        fell_back.stats.expanded, plain.stats.expanded
    );
    assert!(ratio < 1.5, "{ratio:.2}× the plain walk's expansions");
}

#[test]
fn walks_on_cmu_which_cannot_stand_end_with_both_feet_on_the_floor() {
    let Some(dir) = cmu_or_skip("walks_on_cmu_which_cannot_stand_end_with_both_feet_on_the_floor")
    else {
        return;
    };
    let (s, ms) = cmu_walks(&dir, 11..=32);
    let lib = WalkLibrary::of(s, &ms);
    assert!(!lib.pg.edges.iter().any(|e| e.ends_standing(30.0)));
    for (name, pts) in &paths(10) {
        let (r, w) = lib.walk(pts, true);
        let path = FloorPath::new(pts).unwrap();
        let last = last_frame(&lib.s, &w, path.end(), path.end_heading());
        assert!(
            r.arrived.is_none() && r.notes.is_empty(),
            "{name}: {:?}",
            r.notes
        );
        let Ending::DoubleSupport { shift } = w.ending else {
            panic!("{name}: {:?}", w.ending)
        };
        println!("{name:<16} both feet down {shift:+} frames from the path's end");
        assert!(last.both_down, "{name}: ends mid-swing");
        assert!(
            r.max_deviation_cm <= 50.0,
            "{name}: {:.1}",
            r.max_deviation_cm
        );
    }
}

#[test]
fn an_arriving_walk_is_the_same_to_the_bit_on_any_number_of_threads_and_in_waves() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    for (name, pts) in paths(2).iter().skip(1).take(3) {
        let path = FloorPath::new(pts).unwrap();
        let one = plan::plan(&lib.pg, &path, &lib.params(true), &mut Silent).unwrap();
        let three = plan::plan(
            &lib.pg,
            &path,
            &PlanParams {
                threads: 3,
                ..lib.params(true)
            },
            &mut Silent,
        )
        .unwrap();
        assert_eq!(one.edges, three.edges, "{name}");
        assert_eq!(one.f.to_bits(), three.f.to_bits(), "{name}");
        assert_eq!(one.arrived, three.arrived, "{name}");
        // A session of waves of 4 tasks, run here through bytes as the page's workers do.
        let reach = plan::Reach::new(&lib.pg, lib.params(true).horizon_frames());
        let p = PlanParams {
            threads: 4,
            ..lib.params(true)
        };
        let mut session = plan::Session::new(&lib.pg, path.clone(), &p, &mut Silent).unwrap();
        let worker =
            plan::Worker::from_bytes(&lib.pg, &session.worker().to_bytes().unwrap()).unwrap();
        while let Some(wave) = session.next(&lib.pg, &reach, &mut Silent) {
            let wave = plan::Wave::from_bytes(&wave.to_bytes().unwrap()).unwrap();
            let found = (0..wave.len())
                .map(|i| {
                    let f = worker.run(&lib.pg, &reach, &wave, i).to_bytes().unwrap();
                    plan::Found::from_bytes(&f).unwrap()
                })
                .collect();
            session.feed(found);
        }
        let waves = session.finish(&lib.pg, &reach, &mut Silent);
        assert_eq!(one.edges, waves.edges, "{name}");
        assert_eq!(one.arrived, waves.arrived, "{name}");
    }
}

#[test]
fn double_support_takes_the_share_of_a_gait_cycle_it_does_in_people() {
    // About a fifth of a normal walk's cycle, more when slower (Perry, "Gait Analysis").
    let (s, ms) = default_library();
    let feet = FootPoints::of(&s).unwrap();
    let share = |m: &walkreach::Motion| {
        let ds = double_support(&fk::forward(&s, &fk::local_poses(&s, m)), &feet);
        ds.iter().filter(|x| **x).count() as f64 / ds.len() as f64
    };
    let of = |name: &str| share(ms.iter().find(|m| m.name == name).unwrap());
    let (slow, normal, fast) = (of("walk_slow"), of("walk_normal"), of("walk_fast"));
    println!("double support: walk_slow {slow:.2}, walk_normal {normal:.2}, walk_fast {fast:.2}");
    assert!((0.15..=0.25).contains(&normal), "{normal}");
    assert!(slow > normal && normal > fast, "{slow} {normal} {fast}");
    assert_eq!(of("idle"), 1.0);
}
