//! Footskate cleanup (after Kovar, Schreiner & Gleicher 2002, "Footskate cleanup for motion
//! capture editing"): a planted foot stays where it landed.
//!
//! 1. **Plants in the sources.** Every clip of the graph has its foot plants found once
//!    ([`crate::quality::plants`]: heel, ball or toe tip on the floor and still).
//! 2. **Carried through the graph** ([`FootCleanup::walk_plants`]): a frame of a clip piece has
//!    its source frame's plants; a blended frame has those of the clip that weighs more in it
//!    (Kovar's blend weight α ≥ ½: the source, else the target). The carried runs are merged
//!    and filtered as detection does.
//! 3. **Held** ([`FootCleanup::clean`]): during a plant, the foot's contact points (heel, ball,
//!    toe tip, each weighted as the skate measure weighs it, by 2 − 2^(h/H) under H above its
//!    own lowest) would drift with the blends; the foot is moved back by that drift, frame by
//!    frame, so the weighted contact point stays where the foot landed. Between plants the
//!    offset eases (smoothstep: no jump, no jolt at either end) from the last plant's to the
//!    next one's, which starts at zero; after the last plant, to zero.
//! 4. **Legs in closed form** ([`leg`]): knee about its hinge, thigh onto the target, the foot
//!    keeping its world rotation, every dof within its limits. Where a leg cannot reach its
//!    target even straight, the root is lowered by what it lacks, spread smoothly over
//!    [`CleanParams::root_ease_s`] either side so the body does not bob.
//!
//! Only the legs and the root's height change: the root's path on the floor, which the
//! planner fitted to the path, is kept.
//!
//! The formulas and conventions, in words: `docs/algorithms.md` §14–§15.

pub mod leg;

use crate::fk::{world_frame, LocalPoses};
use crate::graph::{blend_weight, Analysis, Edge, MotionGraph};
use crate::num::Det;
use crate::quality::{self, FootPoints, PlantParams, Plants, QualityError, CONTACT_HEIGHT_M};
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};
use leg::{Before, FootAim, Leg, LegGoal};
use petgraph::graph::EdgeIndex;
use std::ops::Range;

/// Settings of the cleanup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CleanParams {
    /// Plant detection in the source clips, and the filtering of carried plants.
    pub plants: PlantParams,
    /// Half-width of the smooth bump a root lowering is spread over (s).
    pub root_ease_s: f64,
}

impl Default for CleanParams {
    fn default() -> Self {
        CleanParams {
            plants: PlantParams::default(),
            root_ease_s: 0.25,
        }
    }
}

/// What a cleanup did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CleanReport {
    /// Largest horizontal offset a foot was moved by (m).
    pub max_offset_m: f64,
    /// Largest lowering of the root (m).
    pub max_root_drop_m: f64,
    /// Leg solves (a frame's leg) where a dof was held at its limit.
    pub limited: usize,
    /// Leg solves whose target was beyond the straightened leg after the root lowering.
    pub short: usize,
}

/// A cleaned walk: its motion, the plants held in it, and what the cleanup did.
#[derive(Debug, Clone, PartialEq)]
pub struct Cleaned {
    pub motion: LocalPoses,
    pub plants: Plants,
    pub report: CleanReport,
}

/// The legs of a skeleton and the plants of a graph's clips: what cleanup needs.
#[derive(Debug, Clone, PartialEq)]
pub struct FootCleanup {
    pub params: CleanParams,
    legs: [Leg; 2],
    points: FootPoints,
    /// Per graph clip, per frame: whether the left and right foot are planted.
    source: Vec<Vec<[bool; 2]>>,
}

impl FootCleanup {
    /// Finds the legs of `s` and the plants of every clip of `analysis`. Fails on a skeleton
    /// without the leg bones ([`crate::roles`]).
    pub fn new(
        s: &Skeleton,
        analysis: &Analysis,
        params: CleanParams,
    ) -> Result<FootCleanup, QualityError> {
        let points = FootPoints::of(s)?;
        let legs = crate::roles::legs(s)?.map(|r| Leg {
            femur: r.femur,
            tibia: r.tibia,
            foot: r.foot,
        });
        let source = analysis
            .clips
            .iter()
            .map(|c| {
                let p = quality::plants(&c.poses, &points, &params.plants);
                flags(c.poses.frames, &p)
            })
            .collect();
        Ok(FootCleanup {
            params,
            legs,
            points,
            source,
        })
    }

    /// The plants of a walk (`edges`, played as [`MotionGraph::play`] plays them, cut to
    /// `frames`), carried from the source clips.
    pub fn walk_plants(
        &self,
        analysis: &Analysis,
        mg: &MotionGraph,
        edges: &[EdgeIndex],
        frames: usize,
    ) -> Plants {
        let flags = self.walk_flags(analysis, mg, edges, frames);
        self.plants_of(&flags, analysis.params.fps)
    }

    /// Per frame of a walk (as [`FootCleanup::walk_plants`]: at most `frames`, fewer where the
    /// edges play fewer), whether the left and right foot are planted, carried from the source
    /// clips before the runs are merged and filtered: a scene joins several walks' flags (and
    /// its reaches' frames) into one motion's, so that a plant across two tasks is one plant.
    pub fn walk_flags(
        &self,
        analysis: &Analysis,
        mg: &MotionGraph,
        edges: &[EdgeIndex],
        frames: usize,
    ) -> Vec<[bool; 2]> {
        let mut out: Vec<[bool; 2]> = Vec::with_capacity(frames);
        let k = analysis.params.window;
        for &e in edges {
            match mg.graph[e] {
                Edge::Clip { clip, start, end } => {
                    out.extend_from_slice(&self.source[clip][start..end]);
                }
                Edge::Transition { index } => {
                    let c = &mg.transitions[index].candidate;
                    let s = c.j + 1 - k;
                    for p in 0..k {
                        out.push(if blend_weight(p, k) >= 0.5 {
                            self.source[c.from][c.i + p]
                        } else {
                            self.source[c.to][s + p]
                        });
                    }
                }
            }
            if out.len() >= frames {
                break;
            }
        }
        out.truncate(frames);
        out
    }

    /// The plants of per-frame flags (left, right) at `fps`, their runs merged and filtered as
    /// detection does.
    pub fn plants_of(&self, flags: &[[bool; 2]], fps: f64) -> Plants {
        Plants {
            left: runs(flags, 0, fps, &self.params.plants),
            right: runs(flags, 1, fps, &self.params.plants),
        }
    }

    /// `motion` with its feet held through `plants` (see the module docs).
    pub fn clean(&self, s: &Skeleton, motion: &LocalPoses, plants: &Plants) -> Cleaned {
        let (n, j) = (motion.frames, motion.joints);
        let mut report = CleanReport::default();
        // The source's world frames.
        let mut g = vec![DQuat::IDENTITY; n * j];
        let mut p = vec![DVec3::ZERO; n * j];
        for f in 0..n {
            world_frame(
                s,
                motion.root[f],
                &motion.local[f * j..(f + 1) * j],
                &mut g[f * j..(f + 1) * j],
                &mut p[f * j..(f + 1) * j],
            );
        }
        let poses = Frames {
            p: &p,
            joints: j,
            fps: motion.fps,
        };
        let sides = [
            (&self.legs[0], &plants.left, &self.points.left),
            (&self.legs[1], &plants.right, &self.points.right),
        ];
        // Each foot's plants, held while it touches the floor; its offsets, and its ankle's
        // target.
        let held: Vec<Vec<Range<usize>>> = sides
            .iter()
            .map(|(_, runs, points)| in_contact(&poses, n, runs, points))
            .collect();
        let targets: Vec<Vec<DVec3>> = sides
            .iter()
            .zip(&held)
            .map(|((leg, _, points), runs)| {
                let offsets = holds(&poses, n, runs, points);
                (0..n)
                    .map(|f| {
                        report.max_offset_m = report.max_offset_m.max(offsets[f].length());
                        poses.at(f, leg.tibia) + offsets[f]
                    })
                    .collect()
            })
            .collect();
        // The root lowering each frame needs so that both legs reach, their knees bent no
        // less than the source's allows.
        let need: Vec<f64> = (0..n)
            .map(|f| {
                sides
                    .iter()
                    .zip(&targets)
                    .map(|((leg, _, _), t)| {
                        let hip = poses.at(f, s.bones[leg.femur - 1].parent);
                        let source = poses.at(f, leg.tibia).distance(hip);
                        drop_needed(hip, t[f], reach(s, leg, source))
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        let aims: Vec<Vec<f64>> = held.iter().map(|runs| local_shares(n, runs)).collect();
        let drop = smooth_envelope(
            &need,
            (self.params.root_ease_s * motion.fps).round() as usize,
        );
        let mut out = motion.clone();
        let mut befores: [Option<Before>; 2] = [None; 2];
        for f in 0..n {
            let d = DVec3::new(0.0, drop[f], 0.0);
            report.max_root_drop_m = report.max_root_drop_m.max(drop[f]);
            out.root[f] -= d;
            let lowered: Vec<DVec3> = p[f * j..(f + 1) * j].iter().map(|&x| x - d).collect();
            let local = &mut out.local[f * j..(f + 1) * j];
            let world = &g[f * j..(f + 1) * j];
            for ((((leg, _, _), t), share), before) in
                sides.iter().zip(&targets).zip(&aims).zip(&mut befores)
            {
                let goal = LegGoal {
                    ankle: t[f],
                    foot: FootAim {
                        world: world[leg.foot],
                        local_share: share[f],
                    },
                    before: *before,
                };
                let fit = leg.solve(s, local, world, &lowered, &goal);
                *before = Some(Before {
                    twist: fit.twist,
                    twist_step: TWIST_RATE / motion.fps,
                    tibia: local[leg.tibia],
                });
                report.limited += fit.limited as usize;
                report.short += fit.short as usize;
            }
        }
        Cleaned {
            motion: out,
            plants: Plants {
                left: held[0].clone(),
                right: held[1].clone(),
            },
            report,
        }
    }
}

/// Share of the leg's full length a target may be from the hip before the root is lowered:
/// keeps the knee off the straight-leg singularity.
const REACH: f64 = 0.999;

/// The fastest a leg's twist about its hip → ankle line may change (radians/s): 90°/s, 3° a
/// frame at 30 fps.
const TWIST_RATE: f64 = std::f64::consts::FRAC_PI_2;

/// How much straighter than the source's a held foot may make a bent knee (radians).
///
/// A plant held back by a blend's drift while the body walks on pulls its leg straight; where
/// that happened in push-off, with the source knee already bending for the swing (20–30°),
/// the leg was held at full reach and its knee snapped from straight to the source's flexion
/// as the foot left the floor (16° in a frame, more than any clip turns a joint). So the root
/// comes down until the knee is bent at least the source's flexion less this.
const STRAIGHTER: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// How far from the hip a held ankle may be (m): [`REACH`] of the leg's length, or less where
/// the source knee is bent (its hip–ankle distance `source`): the distance at the source's
/// flexion less [`STRAIGHTER`].
fn reach(s: &Skeleton, leg: &Leg, source: f64) -> f64 {
    let (a, b) = (s.bones[leg.femur - 1].length, s.bones[leg.tibia - 1].length);
    // Hip–ankle distance d at knee flexion θ: d² = a² + b² + 2ab·cos θ.
    let flexion = ((source * source - a * a - b * b) / (2.0 * a * b))
        .clamp(-1.0, 1.0)
        .dacos();
    let at = (a * a + b * b + 2.0 * a * b * (flexion - STRAIGHTER).max(0.0).dcos()).sqrt();
    at.min(leg.length(s) * REACH)
}

/// World joint points of a motion, frame-major.
struct Frames<'a> {
    p: &'a [DVec3],
    joints: usize,
    fps: f64,
}

impl Frames<'_> {
    fn at(&self, f: usize, joint: usize) -> DVec3 {
        self.p[f * self.joints + joint]
    }
}

/// The most a planted foot is moved back to where it landed (m) and turned back (radians):
/// past that the body has walked on without it (a long plant in a blend the leg cannot
/// follow) and the foot slides rather than tear the leg.
const MAX_OFFSET_M: f64 = 0.10;

/// A contact point still this close to its floor touches it (m): a plant lasts while one does.
const TOUCH_M: f64 = 0.01;
/// The most a plant is lengthened by at either end while its foot still touches (s × fps
/// frames: at 30 fps, 4 frames).
const TOUCH_FRAMES_AT_30: usize = 4;

/// Each point's lowest height over the motion: its floor.
fn floors(poses: &Frames, n: usize, points: &[usize; 3]) -> [f64; 3] {
    points.map(|j| {
        (0..n)
            .map(|f| poses.at(f, j).y)
            .fold(f64::INFINITY, f64::min)
    })
}

/// The plants `runs`, each lengthened at either end over the frames in which a contact point of
/// the foot still touches the floor (within [`TOUCH_M`], slower than [`SWEEP_M_S`]): a foot
/// that lands early or leaves late is held while it touches, never into another plant.
fn in_contact(
    poses: &Frames,
    n: usize,
    runs: &[Range<usize>],
    points: &[usize; 3],
) -> Vec<Range<usize>> {
    let floor = floors(poses, n, points);
    let touches = |f: usize| {
        points.iter().zip(floor).any(|(&j, lo)| {
            let (a, b) = (poses.at(f, j), poses.at((f + 1).min(n - 1), j));
            a.y - lo < TOUCH_M && (b.x - a.x).dhypot(b.z - a.z) * poses.fps < SWEEP_M_S
        })
    };
    let mut out: Vec<Range<usize>> = runs.to_vec();
    for k in 0..out.len() {
        let before = if k > 0 { out[k - 1].end } else { 0 };
        let after = out.get(k + 1).map_or(n, |r| r.start);
        let r = &mut out[k];
        for _ in 0..TOUCH_FRAMES_AT_30 {
            if r.start > before && touches(r.start - 1) {
                r.start -= 1;
            }
            if r.end < after && touches(r.end) {
                r.end += 1;
            }
        }
    }
    out
}

/// A foot's offset in every frame (see the module docs, step 3): during a plant its drift
/// undone, over its own frames and the step out of its last (a foot on the floor leaves it
/// before it moves on); between plants eased from one plant's offset to the next's (which
/// starts at none); after the last, eased to none.
fn holds(poses: &Frames, n: usize, runs: &[Range<usize>], points: &[usize; 3]) -> Vec<DVec3> {
    let floor = floors(poses, n, points);
    let mut out = vec![DVec3::ZERO; n];
    let mut last: Option<(usize, DVec3)> = None;
    for r in runs {
        if let Some((end, from)) = last {
            let span = (r.start - end) as f64;
            for (f, o) in out.iter_mut().enumerate().take(r.start).skip(end + 1) {
                *o = from * (1.0 - smoothstep((f - end) as f64 / span));
            }
        }
        let mut o = DVec3::ZERO;
        out[r.start] = o;
        let end = r.end.min(n - 1);
        for f in r.start..end {
            let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
            for (k, w) in hold_weights(poses, f, points, &floor)
                .into_iter()
                .enumerate()
            {
                let step = poses.at(f + 1, points[k]) - poses.at(f, points[k]);
                sum += w * DVec3::new(step.x, 0.0, step.z);
                weight += w;
            }
            // Normalised only over a foot on the floor: a point barely touching moves the foot
            // back by only its share of its step.
            o = (o - sum / weight.max(1.0)).clamp_length_max(MAX_OFFSET_M);
            out[f + 1] = o;
        }
        last = Some((end, o));
    }
    // After the last plant the offset eases to none as between plants, over the motion's
    // frames left or a swing's, whichever is longer (the motion may end before it is done).
    // Held instead, a foot swinging on from a plant held back by centimetres stretched its
    // leg straight, and the knee snapped through the last degrees (18° in a frame).
    if let Some((end, from)) = last {
        let span = ((n - 1).saturating_sub(end) as f64).max(SWING_S * poses.fps);
        for (f, o) in out.iter_mut().enumerate().skip(end + 1) {
            *o = from * (1.0 - smoothstep((f - end) as f64 / span));
        }
    }
    out
}

/// Per frame, how much a foot keeps its local rotation rather than its world one
/// ([`FootAim::local_share`]): none during its plants `runs`, rising to all by the middle of
/// each stretch between them (or after the last) and falling back by the next, on smoothsteps
/// in and out, so the ankle turns as in the source through the swing while the shank follows
/// the eased offset, and the foot comes down as the source put it.
fn local_shares(n: usize, runs: &[Range<usize>]) -> Vec<f64> {
    let mut out = vec![0.0; n];
    let mut gaps: Vec<(usize, usize)> = Vec::new();
    let mut from = None;
    for r in runs {
        if let Some(end) = from {
            gaps.push((end, r.start));
        }
        from = Some(r.end.min(n));
    }
    if let Some(end) = from {
        gaps.push((end, n + (n - end)));
    }
    for (a, b) in gaps {
        let half = (b - a) as f64 / 2.0;
        for (f, x) in out.iter_mut().enumerate().take(b.min(n)).skip(a) {
            let t = (f - a + 1) as f64 / half;
            let u = (b - f) as f64 / half;
            *x = smoothstep(t.min(u));
        }
    }
    out
}

/// A swing's length (s), the least a last plant's offset is eased over: about 40 % of a
/// normal walk's gait cycle (Perry, "Gait Analysis", ch. 1).
const SWING_S: f64 = 0.4;

/// A vertical speed that halves a contact point's say in the hold (m/s): a point rising or
/// sinking is the heel lifting or the toe coming down, not the pivot the foot turns on.
const STILL_M_S: f64 = 0.02;

/// A floor speed that halves a contact point's say (m/s): a heel sweeping in to land at 1–3 m/s
/// is not yet on the floor, while the drift of blends (a few cm/s) keeps nearly all its say.
const SWEEP_M_S: f64 = 0.5;

/// How much each of a foot's contact points (`points`, floors `floor`) at frame `f` says where
/// the foot is held, going into the next frame: its skate weight (how near the floor it is),
/// less as it moves fast along the floor (a heel sweeping in to land), and less as it moves up
/// or down *compared with the stillest of them* (the heel lifting while the ball stays is not
/// the pivot; a toe tip lifting off alone still is, so the foot leaves the floor before it
/// moves on).
fn hold_weights(poses: &Frames, f: usize, points: &[usize; 3], floor: &[f64; 3]) -> [f64; 3] {
    let motion = |k: usize| {
        let (a, b) = (poses.at(f, points[k]), poses.at(f + 1, points[k]));
        let v = (b.x - a.x).dhypot(b.z - a.z) * poses.fps;
        let still = 1.0 / (1.0 + ((b.y - a.y) * poses.fps / STILL_M_S).dpowi(2));
        let near = contact_weight(a.y - floor[k]) / (1.0 + (v / SWEEP_M_S).dpowi(4));
        (near, still)
    };
    let m = [motion(0), motion(1), motion(2)];
    let stillest = m
        .iter()
        .filter(|(near, _)| *near > 0.0)
        .map(|(_, still)| *still)
        .fold(0.0, f64::max);
    m.map(|(near, still)| {
        if stillest > 0.0 {
            near * still / stillest
        } else {
            0.0
        }
    })
}

/// The skate measure's weight of a point `h` above the floor: 2 − 2^(h/H) under H, else 0.
fn contact_weight(h: f64) -> f64 {
    if h < CONTACT_HEIGHT_M {
        2.0 - (h.max(0.0) / CONTACT_HEIGHT_M).dexp2()
    } else {
        0.0
    }
}

/// 3t² − 2t³ on [0, 1].
fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// How far the hip must come down for `target` to be within `reach` of it (0 if it is).
fn drop_needed(hip: DVec3, target: DVec3, reach: f64) -> f64 {
    let d = target - hip;
    let flat = d.x.dhypot(d.z);
    if d.length() <= reach {
        return 0.0;
    }
    let down = (reach * reach - flat * flat).max(0.0).sqrt();
    (-d.y - down).max(0.0)
}

/// The smallest smooth curve at or above `need`: each frame's need spread as a bump
/// ((1 + cos)/2) of half-width `w` frames, the curve their maximum.
fn smooth_envelope(need: &[f64], w: usize) -> Vec<f64> {
    let mut out = vec![0.0f64; need.len()];
    let w = w.max(1);
    for (k, &v) in need.iter().enumerate() {
        if v <= 0.0 {
            continue;
        }
        let lo = k.saturating_sub(w);
        let hi = (k + w).min(need.len() - 1);
        for (f, o) in out.iter_mut().enumerate().take(hi + 1).skip(lo) {
            let t = (f as f64 - k as f64).abs() / w as f64;
            let bump = 0.5 * (1.0 + (std::f64::consts::PI * t).dcos());
            *o = o.max(v * bump);
        }
    }
    out
}

/// Per-frame plant flags of `plants` over `frames` frames.
fn flags(frames: usize, plants: &Plants) -> Vec<[bool; 2]> {
    let mut out = vec![[false; 2]; frames];
    for (side, runs) in [&plants.left, &plants.right].into_iter().enumerate() {
        for r in runs {
            for x in &mut out[r.clone()] {
                x[side] = true;
            }
        }
    }
    out
}

/// The runs of one side's flags (see [`quality::plant_runs`]).
fn runs(flags: &[[bool; 2]], side: usize, fps: f64, o: &PlantParams) -> Vec<Range<usize>> {
    let planted: Vec<bool> = flags.iter().map(|x| x[side]).collect();
    quality::plant_runs(&planted, fps, o)
}
