//! The motion graph: distance against brute force and invariants, minima, blends, pruning,
//! continuity of walks, determinism, and the messages for bad input.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;
use common::*;
use walkreach::graph::distance::{self, Cloud, FloorTransform};
use walkreach::graph::{analyse, Analysis, Edge, GraphError, GraphParams, Silent};
use walkreach::{fk, parse_amc, parse_asf, Motion, Skeleton};

fn cmu_clips(dir: &std::path::Path, names: &[&str]) -> (Skeleton, Vec<Motion>) {
    let s = parse_asf("16.asf", &read(dir, "16.asf")).unwrap();
    let ms = names
        .iter()
        .map(|n| {
            parse_amc(
                &format!("{n}.amc"),
                &read(dir, &format!("{n}.amc")),
                &s,
                120.0,
            )
            .unwrap()
        })
        .collect();
    (s, ms)
}

fn cloud(s: &Skeleton, m: &Motion, fps: f64, weights: &[f64]) -> Cloud {
    let lp = fk::resample(&fk::local_poses(s, m), fps);
    Cloud::new(&fk::forward(s, &lp), weights)
}

fn full_block(a: &Cloud, b: &Cloud, k: usize, wsum: f64) -> Vec<f32> {
    let mut out = vec![0f32; a.frames * b.frames];
    distance::distance_block(a, b, k, wsum, 0..a.frames, &mut out);
    out
}

/// A clip moved on the floor by `t` (root position and rotation), as the graph places edges.
fn placed(lp: &walkreach::LocalPoses, t: &FloorTransform) -> walkreach::LocalPoses {
    let mut out = walkreach::LocalPoses {
        fps: lp.fps,
        frames: 0,
        joints: lp.joints,
        root: Vec::new(),
        local: Vec::new(),
    };
    walkreach::graph::append_placed(&mut out, lp, t);
    out
}

#[test]
fn fast_distance_equals_brute_force_on_real_clips() {
    let Some(dir) = cmu_or_skip("fast_distance_equals_brute_force") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_16", "16_21"]);
    let w: Vec<f64> = (0..s.joint_count())
        .map(|j| 0.5 + (j % 3) as f64 * 0.5)
        .collect();
    let wsum: f64 = w.iter().sum();
    let clouds: Vec<Cloud> = ms.iter().map(|m| cloud(&s, m, 30.0, &w)).collect();
    let mut worst = 0f32;
    let mut compared = 0;
    for a in &clouds {
        for b in &clouds {
            let fast = full_block(a, b, 10, wsum);
            let slow = distance::naive_block(a, b, 10, &w);
            for (f, n) in fast.iter().zip(&slow) {
                assert_eq!(f.is_nan(), n.is_nan());
                if f.is_finite() {
                    worst = worst.max((f - n).abs());
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 50_000, "{compared}");
    assert!(worst < 1e-4, "fast vs brute force differ by {worst} m RMS");
}

#[test]
fn strips_give_the_same_matrix_as_one_block() {
    let Some(dir) = cmu_or_skip("strips_give_the_same_matrix") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_16"]);
    let w = vec![1.0; s.joint_count()];
    let (a, b) = (cloud(&s, &ms[0], 30.0, &w), cloud(&s, &ms[1], 30.0, &w));
    let whole = full_block(&a, &b, 10, w.len() as f64);
    for (r0, r1) in [(0, 7), (7, 50), (50, a.frames)] {
        let mut part = vec![0f32; (r1 - r0) * b.frames];
        distance::distance_block(&a, &b, 10, w.len() as f64, r0..r1, &mut part);
        let expect = &whole[r0 * b.frames..r1 * b.frames];
        assert!(part
            .iter()
            .zip(expect)
            .all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}

#[test]
fn closed_form_is_the_minimum_and_its_transform_aligns() {
    let Some(dir) = cmu_or_skip("closed_form_is_the_minimum") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_22"]);
    let w = vec![1.0; s.joint_count()];
    let (a, b) = (cloud(&s, &ms[0], 30.0, &w), cloud(&s, &ms[1], 30.0, &w));
    let k = 10;
    let explicit = |t: &FloorTransform, i: usize, j: usize| {
        let mut sum = 0.0;
        for p in 0..k {
            for q in 0..a.joints {
                let (xa, ya, za) = a.position(i + p, q);
                let (xb, yb, zb) = b.position(j + 1 - k + p, q);
                let (xt, zt) = t.apply(xb, zb);
                sum += (xa - xt).powi(2) + (ya - yb).powi(2) + (za - zt).powi(2);
            }
        }
        (sum / (k * a.joints) as f64).sqrt()
    };
    for (i, j) in [(0, 9), (40, 60), (100, 30), (20, 70)] {
        let (_, rms, t) = distance::explained(&a, &b, k, w.len() as f64, i, j);
        assert!((explicit(&t, i, j) - rms).abs() < 1e-6);
        for d in [
            (0.01, 0.0, 0.0),
            (-0.01, 0.0, 0.0),
            (0.0, 0.01, 0.0),
            (0.0, 0.0, -0.01),
        ] {
            let p = FloorTransform {
                theta: t.theta + d.0,
                x0: t.x0 + d.1,
                z0: t.z0 + d.2,
            };
            assert!(
                explicit(&p, i, j) > rms,
                "({i},{j}) perturbed by {d:?} is not worse"
            );
        }
    }
}

#[test]
fn distance_is_unchanged_when_a_clip_moves_on_the_floor() {
    let Some(dir) = cmu_or_skip("distance_is_unchanged_when_a_clip_moves") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_16"]);
    let w = vec![1.0; s.joint_count()];
    let a = cloud(&s, &ms[0], 30.0, &w);
    let lp = fk::resample(&fk::local_poses(&s, &ms[1]), 30.0);
    let b = Cloud::new(&fk::forward(&s, &lp), &w);
    for (theta, dx, dz) in [
        (1.3, 5.0, -2.0),
        (-2.9, -40.0, 17.0),
        (std::f64::consts::PI, 0.3, 0.0),
    ] {
        let t = FloorTransform {
            theta,
            x0: dx,
            z0: dz,
        };
        let lm = placed(&lp, &t);
        let bm = Cloud::new(&fk::forward(&s, &lm), &w);
        let (d0, d1) = (full_block(&a, &b, 10, 31.0), full_block(&a, &bm, 10, 31.0));
        let worst = d0
            .iter()
            .zip(&d1)
            .filter(|(x, _)| x.is_finite())
            .map(|(x, y)| (x - y).abs())
            .fold(0f32, f32::max);
        assert!(worst < 1e-5, "moved by {t:?}: {worst}");
        // And moving A instead (the other side of the alignment).
        let d2 = full_block(&bm, &a, 10, 31.0);
        let d3 = full_block(&b, &a, 10, 31.0);
        let worst = d2
            .iter()
            .zip(&d3)
            .filter(|(x, _)| x.is_finite())
            .map(|(x, y)| (x - y).abs())
            .fold(0f32, f32::max);
        assert!(worst < 1e-5);
    }
}

#[test]
fn zero_on_own_diagonal_and_symmetric_windows_agree() {
    let Some(dir) = cmu_or_skip("zero_on_own_diagonal") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_16"]);
    let w = vec![1.0; s.joint_count()];
    let (a, b) = (cloud(&s, &ms[0], 30.0, &w), cloud(&s, &ms[1], 30.0, &w));
    let k = 10;
    let aa = full_block(&a, &a, k, 31.0);
    for i in 0..=a.frames - k {
        assert!(
            aa[i * a.frames + i + k - 1] < 1e-5,
            "D(i, i+k−1) of a clip with itself is 0"
        );
    }
    let (ab, ba) = (full_block(&a, &b, k, 31.0), full_block(&b, &a, k, 31.0));
    // D_AB(i, j) and D_BA(j−k+1, i+k−1) compare the same two windows.
    for i in (0..=a.frames - k).step_by(7) {
        for j in (k - 1..b.frames).step_by(5) {
            let x = ab[i * b.frames + j];
            let y = ba[(j + 1 - k) * a.frames + i + k - 1];
            assert!((x - y).abs() < 1e-5, "({i},{j}): {x} vs {y}");
        }
    }
    // NaN exactly where a window does not fit.
    assert!(
        ab[(a.frames - k + 1) * b.frames + 50].is_nan() && ab[3].is_nan() && ab[k - 1].is_finite()
    );
}

fn b8(dir: &std::path::Path) -> (Skeleton, Vec<Motion>) {
    cmu_clips(
        dir,
        &[
            "16_15", "16_16", "16_21", "16_22", "16_31", "16_32", "16_47", "16_58",
        ],
    )
}

fn analyse_all(s: &Skeleton, ms: &[Motion], p: &GraphParams) -> Result<Analysis, GraphError> {
    let clips: Vec<(&Skeleton, &Motion)> = ms.iter().map(|m| (s, m)).collect();
    analyse(&clips, p, &mut Silent)
}

#[test]
fn cmu_walks_make_a_well_connected_graph() {
    let Some(dir) = cmu_or_skip("cmu_walks_make_a_well_connected_graph") else {
        return;
    };
    let (s, ms) = b8(&dir);
    let an = analyse_all(&s, &ms, &GraphParams::default()).unwrap();
    let g = an
        .graph(GraphParams::default().threshold_cm, &mut Silent)
        .unwrap();
    let st = g.stats;
    println!("{st:?}");
    assert!(st.transitions_after >= 20, "{st:?}");
    assert!(
        st.nodes_after * 2 >= st.nodes_before,
        "pruning keeps most of the graph: {st:?}"
    );
    // Every kept node has a kept way out and a kept way in.
    for n in g.graph.node_indices().filter(|n| g.kept_nodes[n.index()]) {
        use petgraph::visit::EdgeRef;
        let out = g.graph.edges(n).any(|e| g.kept_edges[e.id().index()]);
        let inn = g
            .graph
            .edges_directed(n, petgraph::Direction::Incoming)
            .any(|e| g.kept_edges[e.id().index()]);
        assert!(out && inn);
    }
    // Raising the threshold never loses transitions.
    let g2 = an.graph(10.0, &mut Silent).unwrap();
    assert!(g2.stats.candidates > st.candidates);
    // No candidate within one clip jumps less than the minimum.
    for c in &an.minima {
        if c.from == c.to {
            assert!((c.j as isize - (c.i as isize + 9)).abs() >= 15);
        }
    }
}

/// Largest frame-to-frame change in the data: root step (m) and joint rotation (rad).
fn largest_steps(lp: &walkreach::LocalPoses) -> (f64, f64) {
    let mut root: f64 = 0.0;
    let mut rot: f64 = 0.0;
    for f in 1..lp.frames {
        root = root.max((lp.root[f] - lp.root[f - 1]).length());
        for j in 0..lp.joints {
            let (a, b) = (
                lp.local[(f - 1) * lp.joints + j],
                lp.local[f * lp.joints + j],
            );
            rot = rot.max(a.angle_between(b));
        }
    }
    (root, rot)
}

#[test]
fn any_walk_through_the_pruned_graph_plays_continuously() {
    let Some(dir) = cmu_or_skip("any_walk_plays_continuously") else {
        return;
    };
    let (s, ms) = b8(&dir);
    let an = analyse_all(&s, &ms, &GraphParams::default()).unwrap();
    let g = an
        .graph(GraphParams::default().threshold_cm, &mut Silent)
        .unwrap();
    let (mut root_max, mut rot_max) = (0f64, 0f64);
    for c in &an.clips {
        let (r, q) = largest_steps(&c.local);
        root_max = root_max.max(r);
        rot_max = rot_max.max(q);
    }
    use petgraph::visit::EdgeRef;
    let start = g
        .graph
        .node_indices()
        .find(|n| g.kept_nodes[n.index()])
        .unwrap();
    let mut seed = 12345u64;
    let mut transitions_walked = 0;
    for _walk in 0..20 {
        let mut n = start;
        let mut walk = Vec::new();
        for _ in 0..40 {
            let outs: Vec<_> = g
                .graph
                .edges(n)
                .filter(|e| g.kept_edges[e.id().index()])
                .collect();
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let e = outs[(seed >> 33) as usize % outs.len()];
            if matches!(e.weight(), Edge::Transition { .. }) {
                transitions_walked += 1;
            }
            walk.push(e.id());
            n = e.target();
        }
        let m = g.play(&an, &walk);
        let (r, q) = largest_steps(&m);
        assert!(
            r <= root_max * 1.0001,
            "root jumps {r} m > data's {root_max}"
        );
        assert!(
            q <= rot_max * 1.0001,
            "a joint turns {q} rad in one frame > data's {rot_max}"
        );
    }
    assert!(
        transitions_walked > 50,
        "the walks used transitions ({transitions_walked})"
    );
}

#[test]
fn the_graph_is_deterministic() {
    let Some(dir) = cmu_or_skip("the_graph_is_deterministic") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_16", "16_21"]);
    let run = || {
        let an = analyse_all(&s, &ms, &GraphParams::default()).unwrap();
        let g = an.graph(6.0, &mut Silent).unwrap();
        let mut bits: Vec<u64> = an
            .minima
            .iter()
            .flat_map(|c| {
                [
                    c.i as u64,
                    c.j as u64,
                    c.rms.to_bits(),
                    c.transform.theta.to_bits(),
                    c.transform.x0.to_bits(),
                ]
            })
            .collect();
        bits.extend(an.overview.cells.iter().map(|v| v.to_bits() as u64));
        bits.extend(g.transitions.iter().flat_map(|t| {
            an.blend(&t.candidate)
                .0
                .local
                .iter()
                .flat_map(|q| [q.x.to_bits(), q.w.to_bits()])
                .collect::<Vec<_>>()
        }));
        bits.extend(g.kept_edges.iter().map(|k| *k as u64));
        (bits, format!("{:?}", g.graph))
    };
    assert_eq!(run(), run());
}

#[test]
fn naive_option_builds_the_same_graph() {
    let Some(dir) = cmu_or_skip("naive_option_builds_the_same_graph") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_21"]);
    let fast = analyse_all(&s, &ms, &GraphParams::default()).unwrap();
    let slow = analyse_all(
        &s,
        &ms,
        &GraphParams {
            naive: true,
            ..GraphParams::default()
        },
    )
    .unwrap();
    let key = |a: &Analysis| {
        a.minima
            .iter()
            .map(|c| (c.from, c.i, c.to, c.j))
            .collect::<Vec<_>>()
    };
    assert_eq!(key(&fast), key(&slow));
}

// ---- bad input -------------------------------------------------------------------------

fn tiny() -> (Skeleton, Motion) {
    let s = parse_asf("tiny.asf", TINY_ASF).unwrap();
    let m = parse_amc("tiny.amc", TINY_AMC, &s, 120.0).unwrap();
    (s, m)
}

#[test]
fn bad_input_gets_words_not_panics() {
    let (s, m) = tiny();
    let p = GraphParams::default();
    assert_eq!(
        analyse(&[], &p, &mut Silent).unwrap_err(),
        GraphError::NoClips
    );
    let e = analyse(&[(&s, &m)], &p, &mut Silent).unwrap_err();
    assert!(
        matches!(e, GraphError::AllTooShort { window: 10, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("shorter than the window"), "{e}");
    let other = parse_asf(
        "other.asf",
        &TINY_ASF.replace(
            "length 10\n     axis 0 0 0 XYZ\n    dof rx",
            "length 11\n     axis 0 0 0 XYZ\n    dof rx",
        ),
    )
    .unwrap();
    let e = analyse(&[(&s, &m), (&other, &m)], &p, &mut Silent).unwrap_err();
    assert!(
        e.to_string()
            .contains("different skeletons (tiny.asf and other.asf)"),
        "{e}"
    );
    let zero = GraphParams {
        weights: Some(vec![0.0; 5]),
        ..p.clone()
    };
    assert_eq!(
        analyse(&[(&s, &m)], &zero, &mut Silent).unwrap_err(),
        GraphError::ZeroWeights
    );
    for bad in [
        GraphParams {
            fps: f64::NAN,
            ..p.clone()
        },
        GraphParams {
            window: 0,
            ..p.clone()
        },
        GraphParams {
            weights: Some(vec![1.0; 3]),
            ..p.clone()
        },
        GraphParams {
            weights: Some(vec![f64::NAN; 5]),
            ..p.clone()
        },
    ] {
        assert!(matches!(
            analyse(&[(&s, &m)], &bad, &mut Silent).unwrap_err(),
            GraphError::BadParameter { .. }
        ));
    }
}

#[test]
fn thresholds_with_no_transition_say_what_to_do() {
    let Some(dir) = cmu_or_skip("thresholds_with_no_transition") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15"]);
    let an = analyse_all(&s, &ms, &GraphParams::default()).unwrap();
    let e = an.graph(0.01, &mut Silent).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("no transitions under 0.01 cm: raise the threshold (the closest pair"),
        "{e}"
    );
    for t in [f64::NAN, -1.0, 0.0, 1e9] {
        assert!(matches!(
            an.graph(t, &mut Silent).unwrap_err(),
            GraphError::BadParameter { .. }
        ));
    }
    // One clip alone still loops on itself.
    let g = an.graph(8.0, &mut Silent).unwrap();
    assert!(g.stats.transitions_after >= 1, "{:?}", g.stats);
}

#[test]
fn short_clips_are_left_out_with_a_note() {
    let Some(dir) = cmu_or_skip("short_clips_are_left_out") else {
        return;
    };
    let (s, ms) = cmu_clips(&dir, &["16_15", "16_16"]);
    let (_, tiny_m) = tiny();
    let _ = tiny_m;
    let mut short = ms[1].clone();
    short.frames = 20; // 5 frames at 30 fps
    short.values.truncate(20 * short.channels);
    short.name = "short".into();
    let an = analyse(
        &[(&s, &ms[0]), (&s, &short)],
        &GraphParams::default(),
        &mut Silent,
    )
    .unwrap();
    assert_eq!(an.clips.len(), 1);
    assert!(
        an.notes[0].contains("clip 'short' left out"),
        "{:?}",
        an.notes
    );
}

#[test]
fn long_inputs_get_a_bounded_overview() {
    let Some(dir) = cmu_or_skip("long_inputs_get_a_bounded_overview") else {
        return;
    };
    let (s, ms) = cmu_clips(
        &dir,
        &[
            "16_15", "16_16", "16_21", "16_22", "16_31", "16_32", "16_47", "16_58", "16_11",
            "16_12", "16_13", "16_14",
        ],
    );
    let an = analyse_all(&s, &ms, &GraphParams::default()).unwrap();
    let frames: usize = an.clips.iter().map(|c| c.local.frames).sum();
    assert!(frames > 512);
    assert!(
        an.overview.size <= 512 && an.overview.cells.len() == an.overview.size * an.overview.size
    );
    assert!(an.overview.cells.iter().any(|v| v.is_finite()));
}

/// An edge's last frame is the last of its frames.
#[test]
fn an_edges_last_frame_is_the_last_of_its_frames() {
    let (s, ms) = default_library();
    let clips: Vec<(&walkreach::Skeleton, &walkreach::Motion)> =
        ms.iter().map(|m| (&s, m)).collect();
    let an = walkreach::graph::analyse(
        &clips,
        &walkreach::graph::GraphParams::default(),
        &mut walkreach::graph::Silent,
    )
    .unwrap();
    let mg = an.graph(5.0, &mut walkreach::graph::Silent).unwrap();
    let mut kinds = [0usize; 2];
    for e in mg.graph.edge_indices() {
        let all = mg.edge_frames(&an, e);
        let last = mg.edge_last_frame(&an, e);
        assert_eq!(last.frames, 1);
        assert_eq!(last.root[0], all.root[all.frames - 1]);
        assert_eq!(last.local[..], all.local[(all.frames - 1) * all.joints..]);
        kinds[usize::from(matches!(
            mg.graph[e],
            walkreach::graph::Edge::Transition { .. }
        ))] += 1;
    }
    assert!(kinds[0] > 0 && kinds[1] > 0, "{kinds:?}");
}

/// The pass computes each unordered clip pair once and reads the reverse order's minima off
/// the same strip (D_BA(j−k+1, i+k−1) = D_AB(i, j)). Against every ordered pair computed on its
/// own, with the 3×3 local-minimum rule applied to the whole matrix, no minimum under the cap is
/// lost or added, and each has the same distance and transform.
#[test]
fn minima_from_half_the_pairs_are_those_of_every_ordered_pair() {
    let (s, ms) = default_library();
    same_minima_as_every_ordered_pair(&s, &ms);
}

/// The same on clips whose last strip of rows has no full window (260 frames: strips of 256
/// rows, then 4 rows past na − k), in a library small enough that an overview cell is a frame.
#[test]
fn minima_of_clips_that_end_inside_a_strip() {
    let lib = walkreach::synth::long_library(30.0, 5);
    let cut = |m: &Motion, frames: usize| {
        let mut c = m.clone();
        c.frames = frames;
        c.values.truncate(frames * m.channels);
        c
    };
    let ms = vec![
        cut(&lib.clips[0].motion, 260),
        cut(&lib.clips[1].motion, 200),
    ];
    assert!(ms.iter().all(|m| m.fps == 30.0));
    same_minima_as_every_ordered_pair(&lib.skeleton, &ms);
}

fn same_minima_as_every_ordered_pair(s: &Skeleton, ms: &[Motion]) {
    let p = GraphParams::default();
    let clips: Vec<_> = ms.iter().map(|m| (s, m)).collect();
    let an = analyse(&clips, &p, &mut Silent).unwrap();
    let k = p.window;
    let w = vec![1.0; s.joint_count()];
    let clouds: Vec<Cloud> = an.clips.iter().map(|c| Cloud::new(&c.poses, &w)).collect();
    let min_jump = (p.min_jump_s * p.fps).round() as isize;
    let cap = (walkreach::graph::MAX_THRESHOLD_CM / 100.0) as f32;
    let mut expect = Vec::new();
    for (ai, a) in clouds.iter().enumerate() {
        for (bi, b) in clouds.iter().enumerate() {
            let d = full_block(a, b, k, w.len() as f64);
            let nb = b.frames;
            let at = |i: isize, j: isize| -> f32 {
                if i < 0 || j < 0 || i >= a.frames as isize || j >= nb as isize {
                    f32::NAN
                } else {
                    d[i as usize * nb + j as usize]
                }
            };
            for i in 0..a.frames as isize {
                for j in 0..nb as isize {
                    let v = at(i, j);
                    if v.is_nan()
                        || v >= cap
                        || (ai == bi && (j - (i + k as isize - 1)).abs() < min_jump)
                    {
                        continue;
                    }
                    let beaten = (-1..=1).any(|di| {
                        (-1..=1).any(|dj| {
                            let n = at(i + di, j + dj);
                            let earlier = di < 0 || (di == 0 && dj < 0);
                            (di, dj) != (0, 0) && (n < v || (earlier && n == v))
                        })
                    });
                    if !beaten {
                        expect.push((ai, i as usize, bi, j as usize));
                    }
                }
            }
        }
    }
    expect.sort_unstable();
    let got: Vec<_> = an.minima.iter().map(|c| (c.from, c.i, c.to, c.j)).collect();
    assert!(got.len() > 100, "{} minima", got.len());
    let lost: Vec<_> = expect
        .iter()
        .filter(|m| got.binary_search(m).is_err())
        .collect();
    let added: Vec<_> = got
        .iter()
        .filter(|m| expect.binary_search(m).is_err())
        .collect();
    assert!(
        lost.is_empty() && added.is_empty(),
        "{} minima lost (first {:?}), {} added (first {:?})",
        lost.len(),
        lost.first(),
        added.len(),
        added.first()
    );
    for c in &an.minima {
        let (_, rms, t) =
            distance::explained(&clouds[c.from], &clouds[c.to], k, w.len() as f64, c.i, c.j);
        assert!((rms - c.rms).abs() < 1e-9, "{c:?}: rms {rms}");
        assert!(
            (t.theta - c.transform.theta).abs() < 1e-9,
            "{c:?}: θ {}",
            t.theta
        );
        assert!((t.x0 - c.transform.x0).abs() < 1e-9 && (t.z0 - c.transform.z0).abs() < 1e-9);
    }
}

/// Pruning's step-through on the default library at a threshold low enough to leave dead ends
/// and other components: every node of the graph as built is kept, a dead end, in a sink or in
/// another component; the kept ones are the build's; the counts are the graph's.
#[test]
fn pruning_names_every_node_it_removes() {
    use walkreach::graph::prune::NodeRole;
    let (s, ms) = default_library();
    let clips: Vec<_> = ms.iter().map(|m| (&s, m)).collect();
    let an = analyse(&clips, &GraphParams::default(), &mut Silent).unwrap();
    for threshold in [1.0, 2.0, 5.0] {
        let g = an.graph(threshold, &mut Silent).unwrap();
        let p = &g.pruning;
        let c = p.counts;
        assert_eq!(p.kept(), g.kept_nodes);
        assert_eq!(c.kept, g.stats.nodes_after);
        assert_eq!(
            c.kept + c.dead_ends + c.sink_nodes + c.other_nodes,
            g.stats.nodes_before
        );
        assert_eq!(g.stats.pruning, c);
        for n in g.graph.node_indices() {
            let out = g.graph.edges(n).count();
            let role = p.role[n.index()];
            assert_eq!(
                role == NodeRole::DeadEnd as u8,
                out == 0 && !g.kept_nodes[n.index()]
            );
            assert_eq!(role == NodeRole::Kept as u8, g.kept_nodes[n.index()]);
        }
        // A clip's last node has no clip piece after it: at 1 cm some clips' ends are dead ends.
        if threshold == 1.0 {
            assert!(c.dead_ends > 0, "{c:?}");
        }
        println!("{threshold} cm: {c:?}");
    }
}
