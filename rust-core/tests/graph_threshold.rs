//! A graph at the first try (issue 12 §4): where the threshold asked for keeps under a fifth of
//! the frames, the smallest threshold that keeps half is chosen, and it is the smallest.

mod common;
use common::*;
use walkreach::graph::{analyse, Analysis, GraphParams, Silent, ThresholdReason};
use walkreach::{Motion, Skeleton};

fn analysis(s: &Skeleton, ms: &[Motion]) -> Analysis {
    let clips: Vec<_> = ms.iter().map(|m| (s, m)).collect();
    analyse(&clips, &GraphParams::default(), &mut Silent).unwrap()
}

/// What must hold of a raised choice: it keeps half, the grid step below it does not, and the
/// graph built there keeps what the choice counted.
fn check_raised(an: &Analysis, asked: f64) -> f64 {
    let c = an.choose_threshold(asked);
    let ThresholdReason::Raised {
        asked_cm,
        asked_kept,
    } = c.reason
    else {
        panic!("{c:?}");
    };
    assert_eq!(asked_cm, asked);
    assert_eq!(asked_kept, an.kept_frames(asked));
    assert!((asked_kept as f64) < 0.2 * c.frames as f64, "{c}");
    assert!(c.kept_frames as f64 >= 0.5 * c.frames as f64, "{c}");
    assert!(
        (an.kept_frames(c.threshold_cm - 0.1) as f64) < 0.5 * c.frames as f64,
        "{c}: 0.1 cm less keeps half too"
    );
    let mg = an.graph(c.threshold_cm, &mut Silent).unwrap();
    assert_eq!(mg.stats.frames_after, c.kept_frames);
    assert_eq!(mg.stats.frames, c.frames);
    println!("{c}");
    c.threshold_cm
}

#[test]
fn a_threshold_that_keeps_enough_is_kept() {
    let (s, ms) = default_library();
    let an = analysis(&s, &ms);
    let c = an.choose_threshold(5.0);
    assert_eq!(c.reason, ThresholdReason::Asked);
    assert_eq!(c.threshold_cm, 5.0);
    let mg = an.graph(5.0, &mut Silent).unwrap();
    assert_eq!(c.kept_frames, mg.stats.frames_after);
    assert!(!c.changed() && c.has_graph());
}

#[test]
fn too_low_a_threshold_is_raised_to_the_smallest_that_keeps_half() {
    let (s, ms) = default_library();
    let an = analysis(&s, &ms);
    let t = check_raised(&an, 0.2);
    assert!(t > 0.2 && t <= 5.0, "{t}");
    // Deterministic, and the same from any threshold too low.
    assert_eq!(an.choose_threshold(0.2), an.choose_threshold(0.2));
    assert_eq!(check_raised(&an, 0.1), t);
}

#[test]
fn cmu_running_clips_get_a_graph_at_the_first_try() {
    let Some(dir) = cmu_or_skip("cmu_running_clips_get_a_graph_at_the_first_try") else {
        return;
    };
    // The case a user met: 14 running clips, whose transitions under 5 cm keep a sliver.
    let s = walkreach::parse_asf("16.asf", &read(&dir, "16.asf")).unwrap();
    let ms: Vec<Motion> = (35..=48)
        .map(|n| {
            let f = format!("16_{n}.amc");
            walkreach::parse_amc(&f, &read(&dir, &f), &s, 120.0).unwrap()
        })
        .collect();
    let an = analysis(&s, &ms);
    assert!(an.kept_frames(5.0) * 5 < an.frames());
    check_raised(&an, 5.0);
}
