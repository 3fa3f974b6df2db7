//! Footskate cleanup on planned walks: feet held where they land, on the README's paths and on
//! seeded paths nobody tuned for, on the default library and (when present) CMU's walks.
#![allow(clippy::disallowed_methods)] // native-only test code: the standard library's math is fine here

mod common;

use common::{cmu_or_skip, cmu_walks, default_library, paths, WalkLibrary};
use walkreach::graph::Silent;
use walkreach::plan::{self, suite, FloorPath, PlanParams, Synthesized};
use walkreach::quality::{FootPoints, Skate};
use walkreach::{fk, LocalPoses, Skeleton};

impl WalkLibrary {
    fn walk(&self, pts: &[(f64, f64)], held: bool) -> (plan::Plan, Synthesized) {
        let path = FloorPath::new(pts).unwrap();
        let p = PlanParams {
            fps: self.an.params.fps,
            ..PlanParams::default()
        };
        let r = plan::plan(&self.pg, &path, &p, &mut Silent).unwrap();
        let feet = held.then_some(&self.feet);
        let w = plan::synthesize_walk(&self.an, &self.mg, &self.pg, &r, &self.s, feet);
        (r, w)
    }
}

/// The largest frame-to-frame turn of any joint (radians) in `lp`.
fn largest_jump(lp: &LocalPoses) -> f64 {
    largest_jump_at(lp).0
}

/// [`largest_jump`], with its frame and joint.
fn largest_jump_at(lp: &LocalPoses) -> (f64, usize, usize) {
    let j = lp.joints;
    (1..lp.frames)
        .flat_map(|f| (1..j).map(move |k| (f, k)))
        .map(|(f, k)| {
            (
                lp.local[f * j + k].angle_between(lp.local[(f - 1) * j + k]),
                f,
                k,
            )
        })
        .fold((0.0, 0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

/// Each dof of every bone of `lp` (AMC values: radians) against its limits: the largest excess over
/// frames and dofs, counted only where `raw` (the same walk, feet not held) is inside.
fn limit_excess(s: &Skeleton, lp: &LocalPoses, raw: &LocalPoses) -> f64 {
    let (m, r) = (fk::to_motion(s, lp, "w"), fk::to_motion(s, raw, "r"));
    let offsets = s.channel_offsets();
    let mut worst = 0.0f64;
    for f in 0..m.frames.min(r.frames) {
        for (b, bone) in s.bones.iter().enumerate() {
            for (k, &(lo, hi)) in bone.limits.iter().enumerate().take(bone.dofs.len()) {
                let at = offsets[b] + k;
                let (was, v) = (r.frame(f)[at], m.frame(f)[at]);
                let (lo, hi) = (lo.min(was), hi.max(was));
                worst = worst.max(lo - v).max(v - hi);
            }
        }
    }
    worst
}

/// Over the frames of the held plants where the foot is flat and still (each of heel, ball and
/// toe tip within 5 mm of its lowest, none moving up or down by a millimetre), the largest
/// horizontal step of the foot (the centroid of those three points), m.
fn flat_plant_step(s: &Skeleton, w: &Synthesized) -> f64 {
    let p = fk::forward(s, &w.motion);
    let feet = FootPoints::of(s).unwrap();
    let plants = w.plants.as_ref().unwrap();
    let mut worst = 0.0f64;
    for (runs, points) in [(&plants.left, feet.left), (&plants.right, feet.right)] {
        let floor = points.map(|j| {
            (0..p.frames)
                .map(|f| p.position(f, j).y)
                .fold(f32::INFINITY, f32::min)
        });
        let centroid = |f: usize| {
            points
                .iter()
                .map(|&j| p.position(f, j).as_dvec3())
                .sum::<glam::DVec3>()
                / 3.0
        };
        for r in runs {
            for f in r.start..r.end - 1 {
                let flat = points.iter().zip(floor).all(|(&j, lo)| {
                    let (a, b) = (p.position(f, j), p.position(f + 1, j));
                    a.y - lo < 0.005 && (b.y - a.y).abs() < 0.001
                });
                if flat {
                    let d = centroid(f + 1) - centroid(f);
                    worst = worst.max(d.x.hypot(d.z));
                }
            }
        }
    }
    worst
}

/// The median and worst skate over a library's paths.
#[derive(Debug)]
struct Stats {
    median_speed: f64,
    worst_speed: f64,
    median_share: f64,
    worst_share: f64,
}

impl Stats {
    fn of(v: &[Skate]) -> Stats {
        let speeds: Vec<f64> = v.iter().map(|s| s.contact_speed_cm_s).collect();
        let shares: Vec<f64> = v.iter().map(|s| s.sliding_share).collect();
        Stats {
            worst_speed: speeds.iter().copied().fold(0.0, f64::max),
            worst_share: shares.iter().copied().fold(0.0, f64::max),
            median_speed: median(speeds),
            median_share: median(shares),
        }
    }
}

impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "median {:.2} cm/s, {:.1} %; worst {:.2} cm/s, {:.1} %",
            self.median_speed,
            100.0 * self.median_share,
            self.worst_speed,
            100.0 * self.worst_share
        )
    }
}

struct Summary {
    /// Paths on which, as played, a flat planted foot steps more than a millimetre.
    raw_steps: usize,
    held: Stats,
    raw: Stats,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Walks every path with the feet held and not: checks what must hold of every walk, and
/// returns the held walks' skate.
fn check_library(name: &str, lib: &WalkLibrary, n: usize) -> Summary {
    let source_jump = lib
        .an
        .clips
        .iter()
        .map(|c| largest_jump(&c.local))
        .fold(0.0, f64::max);
    let mut held: Vec<Skate> = Vec::new();
    let mut raw: Vec<Skate> = Vec::new();
    let mut raw_steps = 0;
    for (path, pts) in paths(n) {
        let (plan, w) = lib.walk(&pts, true);
        let (_, as_played) = lib.walk(&pts, false);
        let (sk, rsk) = (w.skate.unwrap(), w.raw_skate.unwrap());
        println!(
            "{name} {path}: held {:.2} cm/s, {:.1} %; as played {:.2} cm/s, {:.1} %; {:?}",
            sk.contact_speed_cm_s,
            100.0 * sk.sliding_share,
            rsk.contact_speed_cm_s,
            100.0 * rsk.sliding_share,
            w.cleanup.unwrap()
        );
        // (A walk that ends at a double support ends where the motion shown has one: held
        // feet may put it a frame or two from where the graph's do.)
        if w.motion.frames == as_played.motion.frames {
            assert_eq!(
                rsk,
                as_played.skate.unwrap(),
                "{path}: the same walk measured twice"
            );
        }
        // Held feet slide in no more frames than the graph's, on every path (beyond one frame
        // in fifty, on captured walks that hardly slide as played).
        assert!(
            sk.sliding_share <= rsk.sliding_share.max(0.02),
            "{name} {path}: {sk:?} against {rsk:?}"
        );
        raw.push(rsk);
        // The root's path on the floor, which the planner fitted, is kept to the bit.
        for (a, b) in w.motion.root.iter().zip(&as_played.motion.root) {
            assert_eq!(
                (a.x, a.z),
                (b.x, b.z),
                "{path}: the root moved on the floor"
            );
            assert!(
                b.y - a.y >= 0.0 && b.y - a.y < 0.05,
                "{path}: root lowered {}",
                b.y - a.y
            );
        }
        // The motion ends where the plan does, or at the double support nearest it.
        let shift = match w.ending {
            plan::Ending::DoubleSupport { shift } => shift,
            _ => 0,
        };
        assert_eq!(plan.frames as i64 + shift, w.motion.frames as i64);
        // Limits, and no joint jumping more in a frame than the clips ever do.
        let excess = limit_excess(&lib.s, &w.motion, &as_played.motion);
        assert!(
            excess < 1e-6,
            "{name} {path}: a dof {excess} rad past its limit"
        );
        // No joint turns more in a frame than the clips ever do, and the cleanup adds at most a
        // degree to the walk's largest turn as played (on CMU's walks, whose clips turn a toe
        // through 179° in a frame, the first says little; the second catches a leg flipping
        // between two fits: the thigh's twist or an overstretched knee, 30–40° in a frame).
        let (jump, at, joint) = largest_jump_at(&w.motion);
        let played = largest_jump(&as_played.motion);
        assert!(
            jump <= source_jump && jump <= played + 1f64.to_radians(),
            "{name} {path}: {} turns {:.2}° at frame {at}; the clips at most {:.2}°, the walk \
             as played {:.2}°",
            lib.s.joint_names()[joint],
            jump.to_degrees(),
            source_jump.to_degrees(),
            played.to_degrees()
        );
        // A flat planted foot stays put to the millimetre.
        let step = flat_plant_step(&lib.s, &w);
        assert!(
            step < 0.001,
            "{name} {path}: a flat planted foot steps {step} m"
        );
        let mut plants = w.plants.clone().unwrap();
        plants.truncate(as_played.motion.frames);
        let raw_with_plants = Synthesized {
            plants: Some(plants),
            ..as_played.clone()
        };
        if flat_plant_step(&lib.s, &raw_with_plants) > 0.001 {
            raw_steps += 1;
        }
        held.push(sk);
    }
    println!(
        "{name}: as played, a flat planted foot steps over 1 mm on {raw_steps} of {} paths",
        held.len()
    );
    Summary {
        raw_steps,
        held: Stats::of(&held),
        raw: Stats::of(&raw),
    }
}

#[test]
fn held_feet_on_the_default_library() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let sum = check_library("default", &lib, 20);
    println!(
        "default library, held: {}; as played: {}",
        sum.held, sum.raw
    );
    // As played, the blends make flat planted feet step on most paths (so the millimetre check
    // above means something); held, the feet skate half as much and slide a fifth as often.
    assert!(sum.raw_steps * 2 > 24, "{} paths", sum.raw_steps);
    assert!(
        sum.held.median_speed <= 2.0 && sum.held.worst_speed <= 2.5,
        "{}",
        sum.held
    );
    assert!(
        sum.held.median_share <= 0.07 && sum.held.worst_share <= 0.09,
        "{}",
        sum.held
    );
    assert!(
        sum.raw.median_speed >= 3.0 && sum.raw.median_share >= 0.2,
        "{}",
        sum.raw
    );
}

#[test]
fn held_feet_on_cmu_walks() {
    let Some(dir) = cmu_or_skip("held_feet_on_cmu_walks") else {
        return;
    };
    let (s, ms) = cmu_walks(&dir, 11..=32);
    let lib = WalkLibrary::of(s, &ms);
    let sum = check_library("cmu", &lib, 10);
    println!("CMU 16_11–32, held: {}; as played: {}", sum.held, sum.raw);
    // Captured walks blend with less skate; held, the worst walk skates less and the feet slide
    // in fewer frames (the median contact speed is about the same: see the README).
    assert!(
        sum.held.worst_speed < sum.raw.worst_speed,
        "{} against {}",
        sum.held,
        sum.raw
    );
    assert!(
        sum.held.median_share <= sum.raw.median_share,
        "{} against {}",
        sum.held,
        sum.raw
    );
    assert!(
        sum.held.worst_share < sum.raw.worst_share,
        "{} against {}",
        sum.held,
        sum.raw
    );
}

#[test]
fn cleanup_is_deterministic() {
    let (s, ms) = default_library();
    let lib = WalkLibrary::of(s, &ms);
    let pts = suite::path(suite::Kind::ALL[1], 5).points;
    assert_eq!(lib.walk(&pts, true).1, lib.walk(&pts, true).1);
}

/// The closed-form leg: solved for where it is, nothing moves; for an ankle moved a few
/// centimetres, the ankle gets there and the foot keeps its world rotation, exactly.
#[test]
fn a_leg_reaches_its_target_in_closed_form() {
    use glam::{DQuat, DVec3};
    use walkreach::footskate::leg::{Leg, LegGoal};
    let (s, ms) = default_library();
    let walk = ms.iter().find(|m| m.name == "walk_normal").unwrap();
    let lp = fk::local_poses(&s, walk);
    let j = lp.joints;
    for side in ["l", "r"] {
        let joint = |b: &str| s.joint_index(&format!("{side}{b}")).unwrap();
        let leg = Leg {
            femur: joint("femur"),
            tibia: joint("tibia"),
            foot: joint("foot"),
        };
        for f in (0..lp.frames).step_by(7) {
            let (mut g, mut p) = (vec![DQuat::IDENTITY; j], vec![DVec3::ZERO; j]);
            let local = &lp.local[f * j..(f + 1) * j];
            fk::world_frame(&s, lp.root[f], local, &mut g, &mut p);
            let mut same = local.to_vec();
            leg.solve(
                &s,
                &mut same,
                &g,
                &p,
                &LegGoal::new(p[leg.tibia], g[leg.foot]),
            );
            for k in [leg.femur, leg.tibia, leg.foot] {
                assert!(same[k].angle_between(local[k]) < 1e-6, "{side} frame {f}");
            }
            let target = p[leg.tibia] + DVec3::new(0.03, 0.0, -0.02);
            let mut moved = local.to_vec();
            let fit = leg.solve(&s, &mut moved, &g, &p, &LegGoal::new(target, g[leg.foot]));
            if fit.limited || fit.short {
                continue;
            }
            let (mut g2, mut p2) = (g.clone(), p.clone());
            fk::world_frame(&s, lp.root[f], &moved, &mut g2, &mut p2);
            assert!(p2[leg.tibia].distance(target) < 1e-6, "{side} frame {f}");
            assert!(
                g2[leg.foot].angle_between(g[leg.foot]) < 1e-4,
                "{side} frame {f}"
            );
        }
    }
}
