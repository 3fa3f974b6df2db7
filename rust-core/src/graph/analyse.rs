//! Step 1 of the build ([`analyse`]): the clips checked and brought to the working rate, FK,
//! point clouds, then the distance pass. [`Prepared`] holds everything up to the pass, so a
//! caller may run the pass's batches elsewhere (the page's workers) and [`Prepared::finish`]
//! with their results: the same [`Analysis`], to the bit.

use super::distance::Cloud;
use super::pass::{BatchResult, DistancePass, PassResult};
use super::{Analysis, GraphClip, GraphError, GraphParams, Observer, Timings};
use crate::fk::{self, LocalPoses, Poses};
use crate::{Motion, Skeleton};

/// Step 1 up to the distance pass: the clips at the working rate, their FK and point clouds.
pub struct Prepared {
    params: GraphParams,
    weights: Vec<f64>,
    clips: Vec<GraphClip>,
    notes: Vec<String>,
    pass: DistancePass,
    /// When it began (the observer's clock), and how long FK took.
    t0: f64,
    fk_ms: f64,
}

/// Step 1: distances and their local minima for `clips` (all on one skeleton).
pub fn analyse(
    clips: &[(&Skeleton, &Motion)],
    params: &GraphParams,
    obs: &mut dyn Observer,
) -> Result<Analysis, GraphError> {
    Ok(Prepared::new(clips, params, obs)?.run(obs))
}

impl Prepared {
    /// Checks the clips and parameters, resamples, runs FK and makes the point clouds.
    pub fn new(
        clips: &[(&Skeleton, &Motion)],
        params: &GraphParams,
        obs: &mut dyn Observer,
    ) -> Result<Prepared, GraphError> {
        let t0 = obs.now_ms();
        let bad = |what: String| Err(GraphError::BadParameter { what });
        if clips.is_empty() {
            return Err(GraphError::NoClips);
        }
        if !(params.fps.is_finite() && params.fps > 0.0 && params.fps <= 240.0) {
            return bad(format!(
                "the working rate must be above 0 and at most 240 fps, not {}",
                params.fps
            ));
        }
        if params.window < 2 || params.window > 600 {
            return bad(format!(
                "the window must be 2 to 600 frames, not {}",
                params.window
            ));
        }
        if !(params.min_jump_s.is_finite() && params.min_jump_s >= 0.0) {
            return bad(format!(
                "the minimum jump must be 0 s or more, not {}",
                params.min_jump_s
            ));
        }
        let (skel0, m0) = clips[0];
        for (s, m) in &clips[1..] {
            if !same_skeleton(skel0, s) {
                return Err(GraphError::DifferentSkeletons {
                    a: m0.name.clone(),
                    b: m.name.clone(),
                    sa: skel0.file.clone(),
                    sb: s.file.clone(),
                });
            }
        }
        let joints = skel0.joint_count();
        let weights = match &params.weights {
            None => vec![1.0; joints],
            Some(w) if w.len() != joints => {
                return bad(format!(
                    "{} joint weights given, the skeleton has {joints} joints",
                    w.len()
                ))
            }
            Some(w) if w.iter().any(|v| !v.is_finite() || *v < 0.0) => {
                return bad("joint weights must be finite and 0 or more".into())
            }
            Some(w) => w.clone(),
        };
        let weight_sum: f64 = weights.iter().sum();
        if weight_sum <= 0.0 {
            return Err(GraphError::ZeroWeights);
        }
        let k = params.window;

        // FK at the working rate.
        let mut graph_clips = Vec::new();
        let mut notes = Vec::new();
        let mut offset = 0;
        for (n, (s, m)) in clips.iter().enumerate() {
            // Resampled up from a low capture rate, a short clip could ask for more poses than
            // the readers let any file hold (crate::limits): refused before it is resampled.
            let resampled = (m.frames as f64 * params.fps / m.fps).ceil();
            if let Some((found, limit)) = crate::limits::pose_cells_exceeded(
                resampled.min(usize::MAX as f64) as usize,
                joints,
            ) {
                return bad(format!(
                    "clip '{}' at {} fps is {found} at the working rate {} fps; walkreach holds                      at most {limit}",
                    m.name, m.fps, params.fps
                ));
            }
            let (local, poses) = prepare(s, m, params.fps);
            if local.frames < k + 2 {
                notes.push(format!(
                    "clip '{}' left out: {} frames at {} fps is shorter than the window of {k} frames",
                    m.name, local.frames, params.fps
                ));
                continue;
            }
            graph_clips.push(GraphClip {
                name: m.name.clone(),
                source: n,
                local,
                poses,
                offset,
            });
            offset += graph_clips.last().unwrap().local.frames;
            obs.progress("fk", (n + 1) as f64 / clips.len() as f64);
        }
        if graph_clips.is_empty() {
            return Err(GraphError::AllTooShort {
                window: k,
                seconds: k as f64 / params.fps,
            });
        }
        let clouds: Vec<Cloud> = graph_clips
            .iter()
            .map(|c| Cloud::new(&c.poses, &weights))
            .collect();
        let t_fk = obs.now_ms();
        let offsets: Vec<usize> = graph_clips.iter().map(|c| c.offset).collect();
        let min_jump = (params.min_jump_s * params.fps).round() as isize;
        let pass = DistancePass::new(clouds, offsets, weights.clone(), k, min_jump, params.naive);
        Ok(Prepared {
            params: params.clone(),
            weights,
            clips: graph_clips,
            notes,
            pass,
            t0,
            fk_ms: t_fk - t0,
        })
    }

    /// The analysis with the whole pass run here (on every thread where there are threads).
    pub fn run(self, obs: &mut dyn Observer) -> Analysis {
        let pass = self.pass.run(obs);
        self.finish_with(pass, obs)
    }

    /// The distance pass, to run here batch by batch.
    pub fn pass(&self) -> &DistancePass {
        &self.pass
    }

    /// The pass for another worker ([`DistancePass::from_bytes`] makes it there).
    pub fn pass_bytes(&self) -> Result<Vec<u8>, GraphError> {
        let poses: Vec<&Poses> = self.clips.iter().map(|c| &c.poses).collect();
        self.pass.to_bytes(&poses)
    }

    /// Adds a note to the analysis (how the build went, in words).
    pub fn note(&mut self, text: String) {
        self.notes.push(text);
    }

    /// The analysis from every batch's result (any order), `wall_ms` the pass's wall time.
    pub fn finish(
        self,
        results: Vec<BatchResult>,
        wall_ms: f64,
        obs: &mut dyn Observer,
    ) -> Result<Analysis, GraphError> {
        let pass = self.pass.merge(results, wall_ms)?;
        Ok(self.finish_with(pass, obs))
    }

    fn finish_with(self, pass: PassResult, obs: &mut dyn Observer) -> Analysis {
        let t_end = obs.now_ms();
        Analysis {
            params: self.params,
            weights: self.weights,
            clips: self.clips,
            notes: self.notes,
            minima: pass.minima,
            overview: pass.overview,
            timings: Timings {
                fk: self.fk_ms,
                distance: pass.distance_ms,
                minima: pass.minima_ms,
                total: t_end - self.t0,
                ..Timings::default()
            },
        }
    }
}

/// Resamples to the working rate and runs FK.
fn prepare(skeleton: &Skeleton, motion: &Motion, fps: f64) -> (LocalPoses, Poses) {
    let lp = fk::local_poses(skeleton, motion);
    let lp = if (lp.fps - fps).abs() < 1e-9 {
        lp
    } else {
        fk::resample(&lp, fps)
    };
    let poses = fk::forward(skeleton, &lp);
    (lp, poses)
}

fn same_skeleton(a: &Skeleton, b: &Skeleton) -> bool {
    a.joint_count() == b.joint_count()
        && a.bones.iter().zip(&b.bones).all(|(x, y)| {
            x.name == y.name
                && x.parent == y.parent
                && (x.length - y.length).abs() < 1e-9
                && (x.direction - y.direction).length() < 1e-9
        })
}
