//! FABRIK on a bare chain of points (Aristidou & Lasenby 2011), without joint constraints.
//! The skeleton's arm ([`super::ArmChain`]) runs the same two passes with the model's
//! constraints; this form is the reference the analytic tests check.

use super::rot::unit_or;
use super::{IkOptions, Outcome, ReachStatus};
use crate::num::Det;
use glam::DVec3;

/// Joint positions P1 … Pn and segment lengths d1 … dn−1 (`lengths[i] = |P(i+1) − P(i)|`,
/// fixed when the chain is made). P1 (`points[0]`) is the root and stays where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    points: Vec<DVec3>,
    lengths: Vec<f64>,
    reach: f64,
    /// The chain before the current solve: reverted to when a solve goes wrong, and the
    /// source of fallback directions when points coincide. Reused, so solving allocates
    /// nothing.
    previous: Vec<DVec3>,
}

/// Why a chain could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainError {
    #[error("a chain needs at least one point")]
    Empty,
    #[error("point {0} of the chain is not a finite position")]
    NotFinite(usize),
}

impl Chain {
    /// A chain through `points` (the first is the root); segment lengths are the distances
    /// between consecutive points.
    pub fn new(points: Vec<DVec3>) -> Result<Chain, ChainError> {
        if points.is_empty() {
            return Err(ChainError::Empty);
        }
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(ChainError::NotFinite(i));
        }
        let lengths: Vec<f64> = points.windows(2).map(|w| w[0].distance(w[1])).collect();
        let reach = lengths.iter().sum();
        Ok(Chain {
            previous: points.clone(),
            points,
            lengths,
            reach,
        })
    }

    pub fn points(&self) -> &[DVec3] {
        &self.points
    }
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }
    /// Σd: the farthest the end can be from the root.
    pub fn reach(&self) -> f64 {
        self.reach
    }
    pub fn root(&self) -> DVec3 {
        self.points[0]
    }
    pub fn end(&self) -> DVec3 {
        *self.points.last().unwrap_or(&DVec3::ZERO)
    }

    /// Moves the chain so its end reaches `target` (or straightens toward it when it is
    /// farther than [`Chain::reach`]). The root does not move; the lengths are kept.
    pub fn solve(&mut self, target: DVec3, options: &IkOptions) -> Outcome {
        let n = self.points.len();
        if !target.is_finite() {
            return Outcome::invalid_target(0);
        }
        self.previous.copy_from_slice(&self.points);
        let root = self.points[0];
        let to_target = target - root;
        let distance = to_target.length();
        // Fallback direction when points coincide: toward the target, else +x.
        let toward = unit_or(to_target, DVec3::X);
        if distance > self.reach {
            // Unreachable: every segment points at the target, the chain lies on the line.
            for i in 0..n - 1 {
                let dir = unit_or(target - self.points[i], toward);
                self.points[i + 1] = self.points[i] + self.lengths[i] * dir;
            }
            return Outcome {
                status: ReachStatus::Unreachable,
                iterations: 0,
                polish_steps: 0,
                error_m: self.end().distance(target),
            };
        }
        let mut error = self.end().distance(target);
        if error < options.tolerance_m {
            return Outcome {
                status: ReachStatus::Converged,
                iterations: 0,
                polish_steps: 0,
                error_m: error,
            };
        }
        self.unfold_if_straight(target);
        let mut stalls = 0;
        let mut iterations = 0;
        let status = loop {
            if iterations >= options.max_iterations {
                break ReachStatus::Capped;
            }
            iterations += 1;
            // Forward pass: the end on the target, each point pulled toward its old place.
            self.points[n - 1] = target;
            for i in (0..n - 1).rev() {
                let fallback = unit_or(self.previous[i] - self.previous[i + 1], -toward);
                let dir = unit_or(self.points[i] - self.points[i + 1], fallback);
                self.points[i] = self.points[i + 1] + self.lengths[i] * dir;
            }
            // Backward pass: the root back in place, each point pulled toward the forward
            // pass's position.
            self.points[0] = root;
            for i in 0..n - 1 {
                let fallback = unit_or(self.previous[i + 1] - self.previous[i], toward);
                let dir = unit_or(self.points[i + 1] - self.points[i], fallback);
                self.points[i + 1] = self.points[i] + self.lengths[i] * dir;
            }
            let e = self.end().distance(target);
            if e < options.tolerance_m {
                break ReachStatus::Converged;
            }
            // No progress: the error shrank by less than the stall fraction.
            if e > error * (1.0 - options.stall_fraction) {
                stalls += 1;
            } else {
                stalls = 0;
            }
            error = e.min(error);
            if stalls >= options.stall_iterations {
                break ReachStatus::Stalled;
            }
        };
        if !self.points.iter().all(|p| p.is_finite()) {
            // Cannot happen with finite inputs; never hand back NaN positions.
            self.points.copy_from_slice(&self.previous);
            return Outcome::invalid_target(iterations);
        }
        Outcome {
            status,
            iterations,
            polish_steps: 0,
            error_m: self.end().distance(target),
        }
    }

    /// A straight chain whose target lies on its own line never bends: every pass keeps all
    /// points on the line (the 2011 paper's degenerate case). Bend the second point a little
    /// off the line, in a fixed direction so the result is reproducible.
    fn unfold_if_straight(&mut self, target: DVec3) {
        let n = self.points.len();
        if n < 3 {
            return;
        }
        let root = self.points[0];
        let axis = unit_or(self.end() - root, unit_or(target - root, DVec3::X));
        let off_line = |p: DVec3| (p - root).reject_from_normalized(axis).length();
        let scale = self.reach.max(1e-9);
        let straight = self.points.iter().all(|p| off_line(*p) < 1e-9 * scale)
            && off_line(target) < 1e-9 * scale;
        if straight {
            let side = axis.any_orthonormal_vector();
            let k = 1;
            let d = self.lengths[0];
            let dir = (axis * 0.2f64.dcos() + side * 0.2f64.dsin()).normalize();
            self.points[k] = root + d * dir;
            for i in k..n - 1 {
                self.points[i + 1] = self.points[i] + self.lengths[i] * axis;
            }
        }
    }
}
