//! The floor path a walk follows, parameterised by arc length.

use super::PlanError;
use crate::num::Det;

/// Floor distance between two points: √(dx² + dz²). (Not `hypot`, whose guard against
/// overflow the planner cannot need, and which took a third of its time.)
#[inline]
pub fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dz) = (a.0 - b.0, a.1 - b.1);
    (dx * dx + dz * dz).sqrt()
}

/// The stretch of path (m) whose direction is the path's end heading.
pub const END_HEADING_M: f64 = 0.5;

/// Paths longer than this are refused (a planner for rooms and yards, not cities).
pub const MAX_PATH_M: f64 = 1000.0;
/// A polyline on the floor, parameterised by arc length.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorPath {
    pub points: Vec<(f64, f64)>,
    /// Arc length at each point.
    pub cum: Vec<f64>,
    /// 1 / length of each segment (index k: the segment ending at point k; 0 unused).
    inv: Vec<f64>,
}

impl FloorPath {
    /// Checks and prepares a path: finite points, at least two distinct, at most [`MAX_PATH_M`]
    /// and [`crate::limits::MAX_PATH_POINTS`].
    /// Repeated consecutive points are dropped.
    pub fn new(points: &[(f64, f64)]) -> Result<FloorPath, PlanError> {
        if points.is_empty() {
            return Err(PlanError::Empty);
        }
        if points.len() > crate::limits::MAX_PATH_POINTS {
            return Err(PlanError::TooManyPoints {
                points: points.len(),
            });
        }
        if let Some((index, &(x, z))) = points
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.0.is_finite() && p.1.is_finite()))
        {
            return Err(PlanError::NotFinite { index, x, z });
        }
        let mut pts: Vec<(f64, f64)> = vec![points[0]];
        for &p in &points[1..] {
            let q = *pts.last().unwrap();
            if dist(p, q) > 1e-9 {
                pts.push(p);
            }
        }
        if pts.len() < 2 {
            return Err(PlanError::OnePoint);
        }
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            cum.push(cum.last().unwrap() + dist(w[1], w[0]));
        }
        let length = *cum.last().unwrap();
        if length > MAX_PATH_M {
            return Err(PlanError::TooLong { length });
        }
        let inv = std::iter::once(0.0)
            .chain(cum.windows(2).map(|w| 1.0 / (w[1] - w[0])))
            .collect();
        Ok(FloorPath {
            points: pts,
            cum,
            inv,
        })
    }

    pub fn length(&self) -> f64 {
        *self.cum.last().unwrap()
    }

    /// The point at arc length s (clamped to the ends).
    pub fn at(&self, s: f64) -> (f64, f64) {
        self.at_from(s, self.cum.partition_point(|&c| c <= s)).0
    }

    /// [`FloorPath::at`], searching forward from segment `seg` (which must not be past the
    /// segment of `s`: a cursor returned by an earlier call for a smaller `s`, or 1), and the
    /// cursor for the next call. The same point as `at`, to the bit.
    #[inline(always)]
    pub fn at_from(&self, s: f64, seg: usize) -> ((f64, f64), usize) {
        let n = self.points.len();
        if s <= 0.0 {
            return (self.points[0], seg);
        }
        if s >= self.length() {
            return (self.points[n - 1], seg);
        }
        // The first k with cum[k] > s.
        let mut k = seg.clamp(1, n - 1);
        while k < n - 1 && self.cum[k] <= s {
            k += 1;
        }
        let (a, b) = (self.points[k - 1], self.points[k]);
        let t = (s - self.cum[k - 1]) * self.inv[k];
        ((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t), k)
    }

    /// Direction of the first segment as a heading atan2(dx, dz).
    pub fn start_heading(&self) -> f64 {
        let (a, b) = (self.points[0], self.points[1]);
        (b.0 - a.0).datan2(b.1 - a.1)
    }

    /// The direction the path ends in, as a heading atan2(dx, dz): from its point
    /// [`END_HEADING_M`] before the end to the end (so a drawn stroke's last few
    /// centimetres do not decide it; the last segment's direction where that is longer).
    pub fn end_heading(&self) -> f64 {
        let b = self.end();
        let n = self.points.len();
        let last = dist(self.points[n - 2], b);
        let a = if last >= END_HEADING_M {
            self.points[n - 2]
        } else {
            self.at((self.length() - END_HEADING_M).max(0.0))
        };
        (b.0 - a.0).datan2(b.1 - a.1)
    }

    /// The path's last point.
    pub fn end(&self) -> (f64, f64) {
        self.points[self.points.len() - 1]
    }
}

/// A path file, `{"points": [[x, z], …]}` in metres (what `walkreach plan --path` reads and the
/// page's "Save path" writes).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PathFile {
    #[serde(
        deserialize_with = "crate::limits::at_most::<_, _, { crate::limits::MAX_PATH_POINTS }>"
    )]
    points: Vec<[f64; 2]>,
}

/// The points of a path file's text ([`FloorPath::new`] checks them as a path). JSON's errors
/// name the line and column where the text stops being one.
pub fn parse_path_file(text: &str) -> Result<Vec<(f64, f64)>, serde_json::Error> {
    let file: PathFile = serde_json::from_str(text)?;
    Ok(file.points.into_iter().map(|[x, z]| (x, z)).collect())
}
