//! Reading and writing Acclaim AMC motion files.
//!
//! After a header (`#` comments, `:FULLY-SPECIFIED`, `:DEGREES` or `:RADIANS`) come frames:
//! a frame-number line, then one line per bone that has degrees of freedom, in any order,
//! `name v1 v2 …`. Bones are matched by name; every bone with dofs must appear once per frame.
//! The format does not store a frame rate, so the caller gives it (CMU: 120). walkreach's own
//! files state theirs in a header comment, `# fps: 30` ([`FPS_COMMENT`]), which the reader
//! takes over the caller's: a planned walk written at the working rate reads back at it.

use crate::error::{lines, number, ParseError, ParseErrorKind as K};
use crate::skeleton::{AngleUnit, Channel, Skeleton};
use std::collections::HashMap;
use std::fmt::Write;

/// The header comment that states a file's frame rate: `# fps: 30`.
pub const FPS_COMMENT: &str = "fps:";

pub use crate::limits::MAX_FRAMES;
use crate::limits::{pose_cells_exceeded, MAX_POSITION_M, MIN_FPS};

/// A clip as channel values: frames × [`Skeleton::channel_count`] values in the skeleton's
/// channel layout (root channels in `:root order`, then each bone's dofs in bone order).
/// Rotations are in radians, translations in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    pub name: String,
    pub file: String,
    pub fps: f64,
    pub frames: usize,
    pub channels: usize,
    pub values: Vec<f64>,
}

impl Motion {
    pub fn frame(&self, f: usize) -> &[f64] {
        &self.values[f * self.channels..(f + 1) * self.channels]
    }
    pub fn duration(&self) -> f64 {
        self.frames as f64 / self.fps
    }
}

/// Parses an AMC file against its skeleton. `fps` is the capture rate, unless the file states
/// its own ([`FPS_COMMENT`]).
pub fn parse_amc(
    file: &str,
    text: &str,
    skeleton: &Skeleton,
    fps: f64,
) -> Result<Motion, ParseError> {
    crate::limits::check_file_size(file, text)?;
    let err = |line: usize, kind: K| ParseError::new(file, line, kind);
    let last_line = text.lines().count().max(1);
    // The caller's rate and a file's stated one are held to the same range.
    let check_fps = |line: usize, v: f64| -> Result<f64, ParseError> {
        if (MIN_FPS..=10_000.0).contains(&v) {
            Ok(v)
        } else {
            Err(err(
                line,
                K::Invalid {
                    what: format!(
                        "the frame rate must be between {MIN_FPS} and 10000 fps, not {v}"
                    ),
                },
            ))
        }
    };
    check_fps(1, fps)?;
    let offsets = skeleton.channel_offsets();
    // Slot 0 is the root; slot b + 1 is bone b.
    let mut slots: HashMap<&str, (usize, usize, usize)> = HashMap::new();
    slots.insert("root", (0, 0, skeleton.root.order.len()));
    for (b, bone) in skeleton.bones.iter().enumerate() {
        slots.insert(bone.name.as_str(), (b + 1, offsets[b], bone.dofs.len()));
    }
    let required: Vec<usize> = std::iter::once(0)
        .chain(
            (0..skeleton.bones.len())
                .filter(|&b| !skeleton.bones[b].dofs.is_empty())
                .map(|b| b + 1),
        )
        .collect();
    let slot_name = |s: usize| {
        if s == 0 {
            "root"
        } else {
            skeleton.bones[s - 1].name.as_str()
        }
    };
    let channels = skeleton.channel_count();
    let joints = skeleton.joint_count();
    let to_m = skeleton.length_to_metres();

    let mut unit = skeleton.angle_unit;
    let mut values: Vec<f64> = Vec::new();
    let mut frames = 0usize;
    let mut frame_number: i64 = 0;
    let mut frame_line = 0usize;
    let mut seen = vec![false; skeleton.joint_count()];
    let mut in_header = true;
    let mut any = false;
    let mut stated_fps: Option<f64> = None;

    let close_frame =
        |seen: &mut Vec<bool>, frame_number: i64, line: usize| -> Result<(), ParseError> {
            let missing: Vec<&str> = required
                .iter()
                .filter(|&&s| !seen[s])
                .map(|&s| slot_name(s))
                .collect();
            if !missing.is_empty() {
                let shown = if missing.len() > 4 {
                    format!(
                        "{} and {} more bones",
                        missing[..4].join(", "),
                        missing.len() - 4
                    )
                } else {
                    missing.join(", ")
                };
                return Err(ParseError::new(
                    file,
                    line,
                    K::TruncatedFrame {
                        frame: frame_number,
                        missing: shown,
                    },
                ));
            }
            seen.iter_mut().for_each(|s| *s = false);
            Ok(())
        };

    for l in lines(text) {
        any = true;
        let head = l.tokens[0];
        if head.starts_with('#') {
            if let (true, ["#", key, value]) = (in_header, l.tokens.as_slice()) {
                if key.eq_ignore_ascii_case(FPS_COMMENT) {
                    let v = number(file, l.number, "the frame rate", value)?;
                    stated_fps = Some(check_fps(l.number, v)?);
                }
            }
            continue;
        }
        if head.starts_with(':') {
            if !in_header {
                return Err(err(
                    l.number,
                    K::Expected {
                        expected: "a frame number or a bone line".into(),
                        found: head.into(),
                    },
                ));
            }
            match head.to_ascii_uppercase().as_str() {
                ":FULLY-SPECIFIED" => {}
                ":DEGREES" => unit = AngleUnit::Degrees,
                ":RADIANS" => unit = AngleUnit::Radians,
                _ => return Err(err(l.number, K::UnknownSection { name: head.into() })),
            }
            continue;
        }
        if l.tokens.len() == 1 {
            if let Ok(n) = head.parse::<i64>() {
                if !in_header {
                    close_frame(&mut seen, frame_number, frame_line)?;
                    let next = frame_number.checked_add(1);
                    if next != Some(n) {
                        return Err(err(
                            l.number,
                            K::Expected {
                                expected: match next {
                                    Some(k) => format!("frame {k}"),
                                    None => "no frame after the largest number".into(),
                                },
                                found: format!("frame {n}"),
                            },
                        ));
                    }
                }
                if frames >= MAX_FRAMES {
                    return Err(err(
                        l.number,
                        K::TooLarge {
                            what: "the clip".into(),
                            found: format!("more than {MAX_FRAMES} frames"),
                            limit: format!("{MAX_FRAMES} frames"),
                        },
                    ));
                }
                if let Some((found, limit)) = pose_cells_exceeded(frames + 1, joints) {
                    return Err(err(
                        l.number,
                        K::TooLarge {
                            what: "the clip".into(),
                            found: format!("at least {found}"),
                            limit,
                        },
                    ));
                }
                in_header = false;
                frame_number = n;
                frame_line = l.number;
                frames += 1;
                values.resize(frames * channels, 0.0);
                continue;
            }
        }
        if in_header {
            return Err(err(
                l.number,
                K::Expected {
                    expected: "a frame number".into(),
                    found: format!("'{head}'"),
                },
            ));
        }
        let &(slot, offset, count) = slots
            .get(head)
            .ok_or_else(|| err(l.number, K::UnknownBone { name: head.into() }))?;
        if seen[slot] {
            return Err(err(l.number, K::RepeatedBoneInFrame { name: head.into() }));
        }
        seen[slot] = true;
        let given = &l.tokens[1..];
        if given.len() != count {
            return Err(err(
                l.number,
                K::WrongValueCount {
                    bone: head.into(),
                    expected: count,
                    found: given.len(),
                },
            ));
        }
        let row = (frames - 1) * channels + offset;
        for (k, t) in given.iter().enumerate() {
            let channel = if slot == 0 {
                skeleton.root.order[k]
            } else {
                skeleton.bones[slot - 1].dofs[k]
            };
            let what = format!("{} {} in frame {}", head, channel.name(), frame_number);
            let v = number(file, l.number, &what, t)?;
            values[row + k] = if channel.is_rotation() {
                unit.to_radians(v)
            } else {
                let m = v * to_m;
                if m.is_nan() || m.abs() > MAX_POSITION_M {
                    return Err(err(
                        l.number,
                        K::TooLarge {
                            what,
                            found: format!("{m:.3e} m"),
                            limit: format!("{MAX_POSITION_M:.0e} m (check ':units length')"),
                        },
                    ));
                }
                m
            };
        }
    }
    if !any {
        return Err(err(1, K::Empty));
    }
    if frames == 0 {
        return Err(err(
            last_line,
            K::Expected {
                expected: "at least one frame".into(),
                found: "none".into(),
            },
        ));
    }
    close_frame(&mut seen, frame_number, last_line)?;
    let name = std::path::Path::new(file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(Motion {
        name,
        file: file.to_string(),
        fps: stated_fps.unwrap_or(fps),
        frames,
        channels,
        values,
    })
}

/// Writes a motion as AMC text in the skeleton's angle unit, its frame rate stated in a
/// [`FPS_COMMENT`] line; [`parse_amc`] reads it back.
/// Values are printed with enough digits to round-trip an f32 exactly.
pub fn write_amc(skeleton: &Skeleton, motion: &Motion) -> String {
    let mut o = String::with_capacity(motion.frames * 600);
    let unit = skeleton.angle_unit;
    let to_file = 1.0 / skeleton.length_to_metres();
    o.push_str("#!OML:ASF ");
    o.push_str(&skeleton.file);
    let _ = write!(o, "\n# {FPS_COMMENT} {}", motion.fps);
    o.push_str("\n:FULLY-SPECIFIED\n");
    o.push_str(if unit == AngleUnit::Degrees {
        ":DEGREES\n"
    } else {
        ":RADIANS\n"
    });
    let offsets = skeleton.channel_offsets();
    let fmt = |o: &mut String, ch: Channel, v: f64| {
        let x = if ch.is_rotation() {
            unit.from_radians(v)
        } else {
            v * to_file
        };
        // Six decimals: 1e-6 deg / 1e-6 inch, far below capture precision.
        let x = if x.abs() < 5e-7 { 0.0 } else { x };
        let _ = write!(o, " {}", format_compact(x));
    };
    for f in 0..motion.frames {
        let row = motion.frame(f);
        let _ = writeln!(o, "{}", f + 1);
        o.push_str("root");
        for (k, ch) in skeleton.root.order.iter().enumerate() {
            fmt(&mut o, *ch, row[k]);
        }
        o.push('\n');
        for (b, bone) in skeleton.bones.iter().enumerate() {
            if bone.dofs.is_empty() {
                continue;
            }
            o.push_str(&bone.name);
            for (k, ch) in bone.dofs.iter().enumerate() {
                fmt(&mut o, *ch, row[offsets[b] + k]);
            }
            o.push('\n');
        }
    }
    o
}

fn format_compact(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}
