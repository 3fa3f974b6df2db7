//! One cell of the distance matrix, explained (issue 13 §1; `docs/algorithms.md` §2): the two
//! windows' point clouds as captured, the floor motion that aligns B's window to A's, and the
//! terms of the closed form that give D, for a view that shows the formula beside what it
//! computes.

use super::distance::{explained, Cloud, DistanceTerms};
use super::{Analysis, GraphError};
use serde::Serialize;

/// D(i, j) between graph clips `a` and `b`, with what it is made of.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct DistanceCell {
    /// Graph clips (as the pair view numbers them) and the window pair: A's frames
    /// i … i+k−1 against B's j−k+1 … j.
    pub a: usize,
    pub b: usize,
    pub i: usize,
    pub j: usize,
    pub k: usize,
    /// The RMS distance √(D / W) (cm).
    pub rms_cm: f64,
    /// The floor motion applied to B's window: rotation θ (radians) about +Y, then (x0, z0) (m).
    pub theta: f64,
    pub x0: f64,
    pub z0: f64,
    pub terms: DistanceTerms,
    /// Per joint.
    pub weights: Vec<f64>,
    pub joints: usize,
    /// The windows' points as captured: k frames × joints × (x, y, z) (m, Y up), A's then B's.
    pub a_points: Vec<f32>,
    pub b_points: Vec<f32>,
}

impl DistanceCell {
    /// The cell (`i`, `j`) of the pair (`a`, `b`) of `an`'s clips.
    pub fn of(
        an: &Analysis,
        a: usize,
        b: usize,
        i: usize,
        j: usize,
    ) -> Result<DistanceCell, GraphError> {
        let bad = |what: String| GraphError::BadParameter { what };
        let (Some(ca), Some(cb)) = (an.clips.get(a), an.clips.get(b)) else {
            return Err(bad(format!(
                "the graph has {} clips, not a clip {}",
                an.clips.len(),
                a.max(b)
            )));
        };
        let k = an.params.window;
        let (na, nb) = (ca.poses.frames, cb.poses.frames);
        if na < k || i > na - k || j + 1 < k || j >= nb {
            return Err(bad(format!(
                "no window pair at ({i}, {j}): A's window starts at frame 0 … {} of '{}', B's ends at frame {} … {} of '{}' (window {k})",
                na.saturating_sub(k),
                ca.name,
                k - 1,
                nb.saturating_sub(1),
                cb.name
            )));
        }
        let (cloud_a, cloud_b) = (
            Cloud::new(&ca.poses, &an.weights),
            Cloud::new(&cb.poses, &an.weights),
        );
        let (terms, rms, t) = explained(&cloud_a, &cloud_b, k, an.weights.iter().sum(), i, j);
        let joints = ca.poses.joints;
        let window = |p: &crate::Poses, from: usize| -> Vec<f32> {
            p.positions[from * joints..(from + k) * joints]
                .iter()
                .flat_map(|q| [q.x, q.y, q.z])
                .collect()
        };
        Ok(DistanceCell {
            a,
            b,
            i,
            j,
            k,
            rms_cm: rms * 100.0,
            theta: t.theta,
            x0: t.x0,
            z0: t.z0,
            terms,
            weights: an.weights.clone(),
            joints,
            a_points: window(&ca.poses, i),
            b_points: window(&cb.poses, j + 1 - k),
        })
    }
}
