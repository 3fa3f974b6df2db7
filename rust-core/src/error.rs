//! Errors are values: every failure to read a file names the file, the line and what was
//! expected, so the CLI and the page can say it in words.

use thiserror::Error;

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
    #[error("expected {expected}, found {found}")]
    Expected { expected: String, found: String },
    #[error("expected a number for {what}, found '{found}'")]
    NotANumber { what: String, found: String },
    #[error("bone '{bone}' has {expected} degrees of freedom, but this line gives {found} values")]
    WrongValueCount {
        bone: String,
        expected: usize,
        found: usize,
    },
    #[error("bone '{name}' is not in the skeleton")]
    UnknownBone { name: String },
    #[error("bone '{name}' appears twice in this frame")]
    RepeatedBoneInFrame { name: String },
    #[error("frame {frame} is truncated: missing {missing}")]
    TruncatedFrame { frame: i64, missing: String },
    #[error("bone '{name}' is defined twice")]
    DuplicateBone { name: String },
    #[error("bone '{name}' is not attached to anything in :hierarchy")]
    MissingFromHierarchy { name: String },
    #[error("bone '{name}' is given a parent twice in :hierarchy")]
    RepeatedInHierarchy { name: String },
    #[error("the hierarchy has a cycle: {path}")]
    Cycle { path: String },
    #[error("unknown section '{name}'")]
    UnknownSection { name: String },
    #[error("missing section '{name}'")]
    MissingSection { name: String },
    #[error("unknown field '{name}' in {context}")]
    UnknownField { name: String, context: String },
    #[error("unsupported degree of freedom '{name}' (walkreach reads rotations rx ry rz)")]
    UnsupportedDof { name: String },
    #[error("joint '{name}' is defined twice")]
    DuplicateJoint { name: String },
    #[error("unknown channel '{name}' (BVH channels are Xposition Yposition Zposition Xrotation Yrotation Zrotation)")]
    UnknownChannel { name: String },
    #[error("'{joint}', opened on line {opened}, is not closed by '}}'")]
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
        "the frame time must be a number of seconds of at least 0.0001 (10000 fps), not {found}"
    )]
    BadFrameTime { found: String },
    #[error("this file's skeleton is not the one of {first}: at joint '{joint}', {what}")]
    SkeletonDiffers {
        first: String,
        joint: String,
        what: String,
    },
    #[error("{what}")]
    Invalid { what: String },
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
