//! Seeded random floor paths of the kinds people draw, for the planner's tests and benchmark:
//! paths nobody tuned the planner for.
//!
//! Five families, each a few metres to a dozen metres long, starting at the origin heading
//! along +z (the planner places the walk's start there), sampled every [`SPACING_M`] like the
//! page's drawn paths:
//! * [`Kind::Curve`]: smooth curves, arcs of radius ≥ [`MIN_RADIUS_M`] joined by straights;
//! * [`Kind::Corners`]: polylines with corners of up to 90°, at least [`MIN_CORNER_GAP_M`]
//!   apart;
//! * [`Kind::S`]: S curves, arcs bending alternately left and right;
//! * [`Kind::Spiral`]: a spiral whose radius shrinks (or grows) between 1.5 m and 5 m;
//! * [`Kind::EndBend`]: a straight or gentle start, then a bend in the last 2 m (the end of the
//!   path is part of the path).

use crate::num::Det;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Smallest radius of curvature a curve has (m).
pub const MIN_RADIUS_M: f64 = 1.5;
/// Corners of a polyline are at least this far apart (m).
pub const MIN_CORNER_GAP_M: f64 = 2.5;
/// Distance between consecutive points of a curved path (m).
pub const SPACING_M: f64 = 0.15;

/// The family a path belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Curve,
    Corners,
    S,
    Spiral,
    EndBend,
}

impl Kind {
    pub const ALL: [Kind; 5] = [
        Kind::Curve,
        Kind::Corners,
        Kind::S,
        Kind::Spiral,
        Kind::EndBend,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Curve => "curve",
            Kind::Corners => "corners",
            Kind::S => "s",
            Kind::Spiral => "spiral",
            Kind::EndBend => "end_bend",
        }
    }
}

/// One generated path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SuitePath {
    /// `kind-seed`, e.g. `corners-7`.
    pub name: String,
    pub kind: Kind,
    pub seed: u64,
    pub points: Vec<(f64, f64)>,
}

/// A pen on the floor: position and heading (atan2(dx, dz), 0 = +z).
struct Pen {
    x: f64,
    z: f64,
    heading: f64,
    points: Vec<(f64, f64)>,
}

impl Pen {
    fn new() -> Pen {
        Pen {
            x: 0.0,
            z: 0.0,
            heading: 0.0,
            points: vec![(0.0, 0.0)],
        }
    }

    fn straight(&mut self, length: f64) {
        let n = (length / SPACING_M).ceil().max(1.0) as usize;
        let d = length / n as f64;
        for _ in 0..n {
            self.x += d * self.heading.dsin();
            self.z += d * self.heading.dcos();
            self.points.push((self.x, self.z));
        }
    }

    /// An arc of `radius` turning the heading by `turn` radians (positive: from +z toward +x).
    fn arc(&mut self, radius: f64, turn: f64) {
        let length = radius * turn.abs();
        let n = (length / SPACING_M).ceil().max(1.0) as usize;
        let dh = turn / n as f64;
        let chord = 2.0 * radius * (dh.abs() / 2.0).dsin();
        for _ in 0..n {
            // A chord of the arc: along the mean heading of its two ends.
            let mid = self.heading + dh / 2.0;
            self.x += chord * mid.dsin();
            self.z += chord * mid.dcos();
            self.heading += dh;
            self.points.push((self.x, self.z));
        }
    }

    /// Turns in place (a corner of a polyline).
    fn corner(&mut self, turn: f64) {
        self.heading += turn;
    }

    fn length(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).dhypot(w[1].1 - w[0].1))
            .sum()
    }
}

fn sign(rng: &mut ChaCha8Rng) -> f64 {
    if rng.random_bool(0.5) {
        1.0
    } else {
        -1.0
    }
}

/// The path of `kind` made from `seed` (the same pair always gives the same points).
pub fn path(kind: Kind, seed: u64) -> SuitePath {
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(31).wrapping_add(kind as u64));
    let mut pen = Pen::new();
    let deg = std::f64::consts::PI / 180.0;
    match kind {
        Kind::Curve => {
            pen.straight(rng.random_range(0.5..2.0));
            while pen.length() < rng.random_range(7.0..12.0) {
                let radius = rng.random_range(MIN_RADIUS_M..5.0);
                pen.arc(radius, sign(&mut rng) * rng.random_range(30.0..120.0) * deg);
                pen.straight(rng.random_range(0.0..2.0));
            }
        }
        Kind::Corners => {
            pen.straight(rng.random_range(MIN_CORNER_GAP_M..4.0));
            for _ in 0..rng.random_range(2..4) {
                pen.corner(sign(&mut rng) * rng.random_range(20.0..=90.0) * deg);
                pen.straight(rng.random_range(MIN_CORNER_GAP_M..4.0));
            }
        }
        Kind::S => {
            pen.straight(rng.random_range(0.5..1.5));
            let mut side = sign(&mut rng);
            for _ in 0..rng.random_range(2..4) {
                let radius = rng.random_range(MIN_RADIUS_M..4.0);
                pen.arc(radius, side * rng.random_range(60.0..150.0) * deg);
                side = -side;
            }
            pen.straight(rng.random_range(0.0..1.0));
        }
        Kind::Spiral => {
            pen.straight(rng.random_range(0.5..1.5));
            let side = sign(&mut rng);
            let (r0, r1) = if rng.random_bool(0.5) {
                (5.0, MIN_RADIUS_M)
            } else {
                (MIN_RADIUS_M, 5.0)
            };
            let total = rng.random_range(270.0..450.0) * deg;
            let pieces = 24;
            for k in 0..pieces {
                let r = r0 + (r1 - r0) * (k as f64 + 0.5) / pieces as f64;
                pen.arc(r, side * total / pieces as f64);
            }
        }
        Kind::EndBend => {
            pen.straight(rng.random_range(3.0..6.0));
            if rng.random_bool(0.5) {
                pen.arc(
                    rng.random_range(3.0..6.0),
                    sign(&mut rng) * rng.random_range(10.0..30.0) * deg,
                );
                pen.straight(rng.random_range(0.5..2.0));
            }
            // The last 2 m bend: an arc of radius ≥ 1.5 m (up to about 75°).
            let radius = rng.random_range(MIN_RADIUS_M..3.0);
            pen.arc(radius, sign(&mut rng) * (2.0 / radius).min(76.0 * deg));
        }
    }
    SuitePath {
        name: format!("{}-{seed}", kind.name()),
        kind,
        seed,
        points: pen.points,
    }
}

/// `n` paths, the families in turn, seeds from `first_seed` on.
pub fn suite(n: usize, first_seed: u64) -> Vec<SuitePath> {
    (0..n)
        .map(|i| {
            path(
                Kind::ALL[i % Kind::ALL.len()],
                first_seed + (i / Kind::ALL.len()) as u64,
            )
        })
        .collect()
}
