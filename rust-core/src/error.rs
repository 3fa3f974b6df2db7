//! Errors are values: every failure to read a file names the file, the line and what was
//! expected, so the CLI and the page can say it in words.

use std::borrow::Cow;
use thiserror::Error;

/// Text from a file as an error message shows it: whole up to [`CLIP_CHARS`] characters, else
/// its start and its length (a hostile file's megabyte-long token is not repeated in full).
pub fn clip(s: &str) -> Cow<'_, str> {
    match s.char_indices().nth(CLIP_CHARS) {
        None => Cow::Borrowed(s),
        Some(_) => {
            let end = s.char_indices().nth(CLIP_KEEP).map_or(s.len(), |(i, _)| i);
            Cow::Owned(format!("{}… ({} bytes)", &s[..end], s.len()))
        }
    }
}

/// `message` as a page or a shell should show it: whole up to [`MESSAGE_CHARS`] characters,
/// else its start and its end (where the reason stands) with the count of what was left out
/// between — a message that echoes an argument (a megabyte file name, a JSON value) stays
/// readable.
pub fn clip_message(message: &str) -> Cow<'_, str> {
    let chars = message.chars().count();
    if chars <= MESSAGE_CHARS {
        return Cow::Borrowed(message);
    }
    let keep = MESSAGE_CHARS / 2 - 20;
    let head_end = message
        .char_indices()
        .nth(keep)
        .map_or(message.len(), |(i, _)| i);
    let tail_start = message
        .char_indices()
        .nth(chars - keep)
        .map_or(message.len(), |(i, _)| i);
    Cow::Owned(format!(
        "{} … ({} characters left out) … {}",
        &message[..head_end],
        chars - 2 * keep,
        &message[tail_start..]
    ))
}

/// The longest error message shown whole (characters).
pub const MESSAGE_CHARS: usize = 1000;

/// The longest file text an error message shows whole, and how much of longer text it keeps.
pub const CLIP_CHARS: usize = 80;
const CLIP_KEEP: usize = 48;

/// A file that could not be read as ASF or AMC.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{file}, line {line}: {kind}")]
pub struct ParseError {
    /// The file's name as the user gave it (no directories are assumed).
    pub file: String,
    /// 1-based line number; for a problem with the file as a whole, its last line.
    pub line: usize,
    pub kind: ParseErrorKind,
}

/// What went wrong, in words a person can act on.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParseErrorKind {
    #[error("the file is empty")]
    Empty,
    #[error("expected {expected}, found {}", clip(.found))]
    Expected { expected: String, found: String },
    #[error("expected a number for {}, found '{}'", clip(.what), clip(.found))]
    NotANumber { what: String, found: String },
    #[error("bone '{}' has {expected} degrees of freedom, but this line gives {found} values", clip(.bone))]
    WrongValueCount {
        bone: String,
        expected: usize,
        found: usize,
    },
    #[error("bone '{}' is not in the skeleton", clip(.name))]
    UnknownBone { name: String },
    #[error("bone '{}' appears twice in this frame", clip(.name))]
    RepeatedBoneInFrame { name: String },
    #[error("frame {frame} is truncated: missing {}", clip(.missing))]
    TruncatedFrame { frame: i64, missing: String },
    #[error("bone '{}' is defined twice", clip(.name))]
    DuplicateBone { name: String },
    #[error("bone '{}' is not attached to anything in :hierarchy", clip(.name))]
    MissingFromHierarchy { name: String },
    #[error("bone '{}' is given a parent twice in :hierarchy", clip(.name))]
    RepeatedInHierarchy { name: String },
    #[error("the hierarchy has a cycle: {path}")]
    Cycle { path: String },
    #[error("unknown section '{}'", clip(.name))]
    UnknownSection { name: String },
    #[error("missing section '{}'", clip(.name))]
    MissingSection { name: String },
    #[error("unknown field '{}' in {context}", clip(.name))]
    UnknownField { name: String, context: String },
    #[error("unsupported degree of freedom '{}' (walkreach reads rotations rx ry rz)", clip(.name))]
    UnsupportedDof { name: String },
    #[error("joint '{}' is defined twice", clip(.name))]
    DuplicateJoint { name: String },
    #[error("unknown channel '{}' (BVH channels are Xposition Yposition Zposition Xrotation Yrotation Zrotation)", clip(.name))]
    UnknownChannel { name: String },
    #[error("'{}', opened on line {opened}, is not closed by '}}'", clip(.joint))]
    UnclosedBrace { joint: String, opened: usize },
    #[error("frame {frame} has {found} values, the hierarchy's channels need {expected}")]
    FrameValueCount {
        frame: usize,
        found: usize,
        expected: usize,
    },
    #[error("'Frames:' says {declared} frames, but the file holds {found}")]
    FrameCountMismatch { declared: usize, found: usize },
    #[error("the file has {found} frames; walkreach refuses more than {max}")]
    TooManyFrames { found: usize, max: usize },
    #[error(
        "the frame time must be a number of seconds from 0.0001 (10000 fps) to 1 (1 fps), not {}",
        clip(.found)
    )]
    BadFrameTime { found: String },
    #[error("this file's skeleton is not the one of {}: at joint '{}', {what}", clip(.first), clip(.joint))]
    SkeletonDiffers {
        first: String,
        joint: String,
        what: String,
    },
    #[error("{what}")]
    Invalid { what: String },
    /// Past one of [`crate::limits`]: `what` is `found`, more than walkreach reads (`limit`).
    #[error("{what} is {found}; walkreach reads at most {limit}")]
    TooLarge {
        what: String,
        found: String,
        limit: String,
    },
}

impl ParseError {
    pub fn new(file: &str, line: usize, kind: ParseErrorKind) -> Self {
        Self {
            file: file.to_string(),
            line,
            kind,
        }
    }

    /// "expected `expected`, found `found`" at a line of a file.
    pub fn expected(file: &str, line: usize, expected: &str, found: &str) -> Self {
        Self::new(
            file,
            line,
            ParseErrorKind::Expected {
                expected: expected.into(),
                found: found.into(),
            },
        )
    }
}

/// Tokens of one line with its 1-based number. Both readers work on these, so CRLF,
/// tabs, trailing and doubled spaces never matter.
pub(crate) struct Line<'a> {
    pub number: usize,
    pub tokens: Vec<&'a str>,
}

pub(crate) fn lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    text.lines().enumerate().filter_map(|(i, raw)| {
        let tokens: Vec<&str> = raw.split_whitespace().collect();
        (!tokens.is_empty()).then_some(Line {
            number: i + 1,
            tokens,
        })
    })
}

/// Parses a finite number (Windows three-digit exponents such as `1.39398e-014` included).
pub(crate) fn number(file: &str, line: usize, what: &str, token: &str) -> Result<f64, ParseError> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(ParseError::new(
            file,
            line,
            ParseErrorKind::NotANumber {
                what: what.to_string(),
                found: token.to_string(),
            },
        )),
    }
}
