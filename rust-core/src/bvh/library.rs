//! Several BVH files as one library: the skeleton they share and a clip from each.
//!
//! A motion graph joins clips of one skeleton, and a BVH file carries its own copy of the
//! skeleton, so the files must agree: the same joints by name, with the same parents, in the
//! same order, and bones of the same length (within [`SAME_BONE_M`]). The first file's copy is
//! kept. The length unit is the caller's, or else guessed from the first file
//! ([`Units::guess`]).

use super::{parse_bvh, Bvh, BvhWarning, Units};
use crate::amc::Motion;
use crate::error::{ParseError, ParseErrorKind};
use crate::skeleton::Skeleton;

/// How much two files' copies of a bone may differ in length and still be one skeleton (m):
/// the rounding of exporters that write a few decimals.
pub const SAME_BONE_M: f64 = 1e-3;

/// The clips of several BVH files on their one skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhLibrary {
    pub skeleton: Skeleton,
    /// One per file, in the order given.
    pub motions: Vec<Motion>,
    pub units: Units,
    /// Why these units: given, or the guess's reasoning.
    pub units_reason: String,
    /// What each file's conversion approximated: (file, warning).
    pub warnings: Vec<(String, BvhWarning)>,
}

/// Reads `files` (name, text) as one library in `units` (or guessed from the first file).
/// Fails on the first file that cannot be read, or whose skeleton is not the first's (naming
/// the joint, and its line in that file).
pub fn read_library(
    files: &[(&str, &str)],
    units: Option<Units>,
) -> Result<BvhLibrary, ParseError> {
    let parsed = files
        .iter()
        .map(|(name, text)| parse_bvh(name, text))
        .collect::<Result<Vec<Bvh>, ParseError>>()?;
    let Some(first) = parsed.first() else {
        return Err(ParseError::new("(no BVH files)", 1, ParseErrorKind::Empty));
    };
    let (units, units_reason) = match units {
        Some(u) => (u, format!("{u} as given")),
        None => Units::guess(first),
    };
    first.check_extent(units)?;
    let skeleton = first.to_skeleton(units);
    let mut motions = Vec::with_capacity(parsed.len());
    let mut warnings = Vec::new();
    for bvh in &parsed {
        bvh.check_extent(units)?;
        same_skeleton(first, bvh, units)?;
        let import = bvh.import(units);
        warnings.extend(import.warnings.into_iter().map(|w| (bvh.file.clone(), w)));
        motions.push(import.motion);
    }
    Ok(BvhLibrary {
        skeleton,
        motions,
        units,
        units_reason,
        warnings,
    })
}

/// Whether `other`'s skeleton is `first`'s in `units` (see the module docs); the error is at the
/// first joint of `other` that differs.
pub fn same_skeleton(first: &Bvh, other: &Bvh, units: Units) -> Result<(), ParseError> {
    let differs = |line: usize, joint: &str, what: String| {
        ParseError::new(
            &other.file,
            line,
            ParseErrorKind::SkeletonDiffers {
                first: first.file.clone(),
                joint: joint.to_string(),
                what,
            },
        )
    };
    let scale = units.metres_per_unit();
    for (k, j) in other.joints.iter().enumerate() {
        let Some(f) = first.joints.get(k) else {
            return Err(differs(
                j.line,
                &j.name,
                "it has no counterpart there".into(),
            ));
        };
        if f.name != j.name {
            return Err(differs(
                j.line,
                &j.name,
                format!("joint {} there is '{}'", k + 1, f.name),
            ));
        }
        if f.parent != j.parent {
            return Err(differs(
                j.line,
                &j.name,
                format!(
                    "its parent there is '{}', here '{}'",
                    parent_name(first, f.parent),
                    parent_name(other, j.parent)
                ),
            ));
        }
        // The motion of a file is read on the first file's skeleton: the same channels, in
        // the same order, or its values would land on other degrees of freedom.
        if f.channels != j.channels {
            let names = |b: &super::BvhJoint| {
                b.channels
                    .iter()
                    .map(|&c| super::channel_name(c))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            return Err(differs(
                j.line,
                &j.name,
                format!("its channels there are '{}', here '{}'", names(f), names(j)),
            ));
        }
        let d = (f.offset - j.offset).length() * scale;
        if d > SAME_BONE_M {
            return Err(differs(
                j.line,
                &j.name,
                format!("its OFFSET differs by {:.1} mm", d * 1000.0),
            ));
        }
    }
    if let Some(f) = first.joints.get(other.joints.len()) {
        let last = other.joints.last().map_or(1, |j| j.line);
        return Err(differs(
            last,
            &f.name,
            "the first file has it and this one does not".into(),
        ));
    }
    Ok(())
}

/// The name of joint `p` of `b` ("nothing" for the root's parent).
fn parent_name(b: &Bvh, p: Option<usize>) -> &str {
    p.map_or("nothing", |p| b.joints[p].name.as_str())
}
