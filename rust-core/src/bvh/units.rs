//! BVH's length unit, which the file never states.
//!
//! The files people meet use centimetres (Mixamo, LAFAN1, most DCC exports), metres, inches,
//! or the units of the CMU database's BVH conversions. Those conversions keep the ASF's
//! lengths, which are inches divided by the ASF's `length 0.45` multiplier, so one unit is
//! 0.0254 / 0.45 m ≈ 0.056444 m. [`Units::guess`] picks the unit that makes the skeleton a
//! human's height.

use super::Bvh;
use crate::num::Det;
use crate::skeleton::METRES_PER_INCH;
use std::fmt;

/// A standing adult's height, metres: what [`Units::guess`] aims for.
pub const HUMAN_HEIGHT_M: (f64, f64) = (1.4, 2.0);

/// The length unit of a BVH file's OFFSETs and position channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Units {
    Centimetres,
    Metres,
    Inches,
    /// The CMU BVH conversions' unit: an ASF unit, inches / 0.45 (≈ 0.056444 m).
    CmuConversion,
}

impl Units {
    /// Every unit, in the order [`Units::guess`] prefers them on a tie.
    pub const ALL: [Units; 4] = [
        Units::Centimetres,
        Units::Metres,
        Units::Inches,
        Units::CmuConversion,
    ];

    pub fn metres_per_unit(self) -> f64 {
        match self {
            Units::Centimetres => 0.01,
            Units::Metres => 1.0,
            Units::Inches => METRES_PER_INCH,
            Units::CmuConversion => METRES_PER_INCH / 0.45,
        }
    }

    /// The short name a `--units` flag takes: "cm", "m", "in" or "cmu".
    pub fn short_name(self) -> &'static str {
        match self {
            Units::Centimetres => "cm",
            Units::Metres => "m",
            Units::Inches => "in",
            Units::CmuConversion => "cmu",
        }
    }

    /// A `--units` value: `cm`, `m`, `in`, `cmu`, or the words spelt out (`centimetres`,
    /// `meters`, `inches`, …), any case.
    pub fn parse(s: &str) -> Option<Units> {
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "cm" | "centimetre" | "centimetres" | "centimeter" | "centimeters" => {
                Units::Centimetres
            }
            "m" | "metre" | "metres" | "meter" | "meters" => Units::Metres,
            "in" | "inch" | "inches" => Units::Inches,
            "cmu" => Units::CmuConversion,
            _ => return None,
        })
    }

    /// The unit that makes the skeleton's standing height a human's (1.4–2.0 m), and a sentence
    /// saying why. The height is the larger of the rest pose's and the first frame's vertical
    /// extent (Y is BVH's up axis): highest joint minus lowest. The rest pose alone misleads
    /// where rest frames are not a standing pose (LAFAN1's), the first frame alone where the clip
    /// starts crouched. The plausible ranges of the four units do not overlap, so at most one
    /// fits; when none does, the closest (on a log scale) is taken and the sentence says so.
    pub fn guess(bvh: &Bvh) -> (Units, String) {
        let extent = |ps: &[glam::DVec3]| {
            let (lo, hi) = ps
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.y), hi.max(p.y))
                });
            if hi >= lo {
                hi - lo
            } else {
                0.0
            }
        };
        let rest = extent(&bvh.rest_positions());
        let first = bvh.frame_positions(0).map_or(0.0, |ps| extent(&ps));
        let height = rest.max(first);
        if !(height.is_finite() && height > 0.0) {
            return (
                Units::Centimetres,
                format!(
                    "the skeleton has no height to measure ({height} file units); \
                     assuming centimetres"
                ),
            );
        }
        let (lo, hi) = HUMAN_HEIGHT_M;
        // Distance outside [lo, hi] on a log scale; 0 inside.
        let miss = |u: Units| {
            let h = height * u.metres_per_unit();
            if h < lo {
                (lo / h).dln()
            } else if h > hi {
                (h / hi).dln()
            } else {
                0.0
            }
        };
        let best = Units::ALL.into_iter().fold(Units::Centimetres, |best, u| {
            if miss(u) < miss(best) {
                u
            } else {
                best
            }
        });
        let metres = height * best.metres_per_unit();
        let verdict = if miss(best) == 0.0 {
            format!("within a human's {lo:.1}–{hi:.1} m")
        } else {
            format!("the closest any unit comes to a human's {lo:.1}–{hi:.1} m")
        };
        (
            best,
            format!(
                "standing height {height:.3} file units (highest minus lowest joint); \
                 as {best} that is {metres:.2} m, {verdict}"
            ),
        )
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Units::Centimetres => "centimetres",
            Units::Metres => "metres",
            Units::Inches => "inches",
            Units::CmuConversion => "CMU conversion units (0.0254 / 0.45 m)",
        })
    }
}

impl Bvh {
    /// Whether the file's lengths, once in `units`, are ones the core holds: no OFFSET longer
    /// than [`MAX_BONE_M`] and no position channel farther than [`MAX_POSITION_M`], as the ASF
    /// and AMC readers hold theirs (the parser, which cannot know the unit, holds the values to
    /// [`crate::limits::MAX_BVH_COORDINATE`] in the file's own). The error names the joint and
    /// its line, or the frame's.
    pub fn check_extent(&self, units: Units) -> Result<(), crate::ParseError> {
        use crate::limits::{MAX_BONE_M, MAX_POSITION_M};
        use crate::ParseErrorKind as K;
        let m = units.metres_per_unit();
        let too_large = |line: usize, what: String, v: f64, limit: String| {
            crate::ParseError::new(
                &self.file,
                line,
                K::TooLarge {
                    what,
                    found: format!("{v:.3e} m"),
                    limit: format!("{limit} (the file read in {units}: check the units)"),
                },
            )
        };
        for j in &self.joints {
            let d = j.offset.length() * m;
            if d > MAX_BONE_M {
                let what = format!("{}'s OFFSET", j.name);
                return Err(too_large(
                    j.line,
                    what,
                    d,
                    format!("{MAX_BONE_M:.0} m a bone"),
                ));
            }
        }
        let per_frame = self.channel_count();
        for (f, row) in self.values.chunks(per_frame.max(1)).enumerate() {
            for j in &self.joints {
                for (i, c) in j.channels.iter().enumerate() {
                    let v = row.get(j.first_channel + i).copied().unwrap_or(0.0) * m;
                    if !c.is_rotation() && v.abs() > MAX_POSITION_M {
                        let line = self.frame_lines.get(f).copied().unwrap_or(1);
                        let what =
                            format!("{} {} in frame {}", j.name, super::channel_name(*c), f + 1);
                        return Err(too_large(
                            line,
                            what,
                            v.abs(),
                            format!("{MAX_POSITION_M:.0e} m"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
