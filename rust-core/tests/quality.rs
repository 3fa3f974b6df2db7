//! Motion quality on real clips: foot plants found where a person stands on each foot.

mod common;

use common::{cmu_or_skip, cmu_walks, default_library};
use std::ops::Range;
use walkreach::quality::{self, FootPoints, PlantParams, Plants};
use walkreach::{fk, Motion, Skeleton};

fn plants_of(s: &Skeleton, m: &Motion) -> (Plants, usize) {
    let p = fk::forward(s, &fk::resample(&fk::local_poses(s, m), 30.0));
    let feet = FootPoints::of(s).unwrap();
    (
        quality::plants(&p, &feet, &PlantParams::default()),
        p.frames,
    )
}

/// A walk's plants: the feet take turns (each plant of one foot begins between two of the
/// other's), every plant not cut by the clip's ends lasts `stance` seconds, and consecutive
/// such plants of the two feet overlap (double support) by at most a third of a plant.
fn check_walk(name: &str, plants: &Plants, frames: usize, stance: Range<f64>, steps: Range<usize>) {
    let whole = |r: &&Range<usize>| r.start > 0 && r.end < frames;
    for (side, own) in [("left", &plants.left), ("right", &plants.right)] {
        assert!(
            steps.contains(&own.len()),
            "{name} {side}: {} plants",
            own.len()
        );
        for r in own.iter().filter(whole) {
            let s = r.len() as f64 / 30.0;
            assert!(
                stance.contains(&s),
                "{name} {side}: a plant of {s:.2} s ({r:?})"
            );
        }
    }
    let mut all: Vec<(Range<usize>, char)> = plants
        .left
        .iter()
        .map(|r| (r.clone(), 'L'))
        .chain(plants.right.iter().map(|r| (r.clone(), 'R')))
        .collect();
    all.sort_by_key(|(r, _)| r.start);
    for w in all.windows(2) {
        let ((a, fa), (b, fb)) = (&w[0], &w[1]);
        assert_ne!(fa, fb, "{name}: two {fa} plants in a row: {a:?} then {b:?}");
        // (Both feet stand at a clip's ends where it starts or stops standing.)
        if [a, b].iter().all(whole) {
            let overlap = a.end.saturating_sub(b.start);
            assert!(
                overlap * 3 <= b.len().max(a.len()),
                "{name}: {a:?} and {b:?} overlap by {overlap}"
            );
        }
    }
}

#[test]
fn the_default_librarys_walks_plant_each_foot_once_a_cycle() {
    let (s, ms) = default_library();
    for m in &ms {
        let (plants, frames) = plants_of(&s, m);
        match m.name.as_str() {
            // Standing: each foot planted all along.
            "idle" => {
                assert_eq!(plants.left, vec![0..frames], "idle");
                assert_eq!(plants.right, vec![0..frames], "idle");
            }
            // 6 s of walking at 0.9–1.7 m/s: five to seven steps a foot, stance 0.4–0.9 s.
            "walk_slow" | "walk_normal" | "walk_fast" | "veer_left" | "veer_right"
            | "turn_left_90" | "turn_right_90" => {
                check_walk(&m.name, &plants, frames, 0.4..0.9, 5..8)
            }
            // Start and stop stand for a while: a long plant at one end.
            "start" | "stop" => {
                let longest = plants
                    .left
                    .iter()
                    .chain(&plants.right)
                    .map(|r| r.len())
                    .max()
                    .unwrap();
                assert!(
                    longest as f64 / 30.0 > 1.0,
                    "{}: longest plant {longest} frames",
                    m.name
                );
            }
            other => panic!("a clip this test does not know: {other}"),
        }
    }
}

#[test]
fn cmu_walks_plant_each_foot_once_a_cycle() {
    let Some(dir) = cmu_or_skip("cmu_walks_plant_each_foot_once_a_cycle") else {
        return;
    };
    // 16_11 … 16_32: subject 16's walks (16_21 … 16_30 brisker: stances of 0.2–0.6 s).
    let (s, ms) = cmu_walks(&dir, 11..=32);
    for m in &ms {
        let (plants, frames) = plants_of(&s, m);
        check_walk(&m.name, &plants, frames, 0.15..1.1, 1..8);
    }
}
