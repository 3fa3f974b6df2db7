//! One cell of the distance matrix, explained (issue 13 §1): at every local minimum of the
//! default library, the cell's alignment is the one the distance stage found for that pair;
//! its terms give D by the closed form; and B's points moved by that alignment are, summed
//! point by point, that D (the brute-force oracle). Bad cells are refused in words.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use walkreach::graph::cell::DistanceCell;

#[test]
fn a_cell_shows_the_distance_stages_alignment_and_its_terms_add_up() {
    let (s, ms) = default_library();
    let (an, _) = graph_of(&s, &ms);
    assert!(an.minima.len() > 50);
    // Every 7th minimum, across every pair of clips.
    for c in an.minima.iter().step_by(7) {
        let cell = DistanceCell::of(&an, c.from, c.to, c.i, c.j).unwrap();
        let name = format!("({}, {}) of ({}, {})", c.i, c.j, c.from, c.to);
        // The distance stage's alignment and RMS (its sums are added in another order: equal
        // to rounding).
        assert!(
            (cell.theta - c.transform.theta).abs() < 1e-9,
            "{name}: θ {} vs {}",
            cell.theta,
            c.transform.theta
        );
        assert!((cell.x0 - c.transform.x0).abs() < 1e-9, "{name}: x0");
        assert!((cell.z0 - c.transform.z0).abs() < 1e-9, "{name}: z0");
        assert!(
            (cell.rms_cm - c.rms * 100.0).abs() < 1e-6,
            "{name}: rms {} vs {}",
            cell.rms_cm,
            c.rms * 100.0
        );
        // The closed form from its terms.
        let t = cell.terms;
        let d = (t.y + t.sa + t.sb - 2.0 * (t.big_a * t.big_a + t.big_b * t.big_b).sqrt()).max(0.0);
        assert_eq!(d, t.d, "{name}");
        assert!(
            ((t.d / t.w).sqrt() * 100.0 - cell.rms_cm).abs() < 1e-9,
            "{name}"
        );
        assert!(
            (t.big_a.atan2(t.big_b) - cell.theta).abs() < 1e-12,
            "{name}: θ = atan2(A, B)"
        );
        // The brute force: every point of B's window moved, the weighted squares summed.
        let (sn, cs) = cell.theta.sin_cos();
        let mut sum = 0.0;
        for f in 0..cell.k {
            for q in 0..cell.joints {
                let o = (f * cell.joints + q) * 3;
                let a = &cell.a_points[o..o + 3];
                let b = &cell.b_points[o..o + 3];
                let (bx, by, bz) = (b[0] as f64, b[1] as f64, b[2] as f64);
                let x = bx * cs + bz * sn + cell.x0;
                let z = -bx * sn + bz * cs + cell.z0;
                let w = cell.weights[q];
                sum += w
                    * ((a[0] as f64 - x).powi(2)
                        + (a[1] as f64 - by).powi(2)
                        + (a[2] as f64 - z).powi(2));
            }
        }
        assert!(
            (sum - t.d).abs() <= 1e-6 * t.w.max(1.0),
            "{name}: brute force {sum} vs D {}",
            t.d
        );
    }
}

#[test]
fn a_cell_without_a_window_pair_is_refused_in_words() {
    let (s, ms) = default_library();
    let (an, _) = graph_of(&s, &ms);
    let k = an.params.window;
    let e = DistanceCell::of(&an, 0, 1, 0, k - 2)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no window pair at"), "{e}");
    let e = DistanceCell::of(&an, 0, 99, 0, k).unwrap_err().to_string();
    assert!(e.contains("not a clip 99"), "{e}");
}
