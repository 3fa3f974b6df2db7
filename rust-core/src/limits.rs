//! What walkreach reads at most. A file, a skeleton or a clip past one of these is refused in
//! words naming the limit, before it is read in full: a hostile or broken file must not fill
//! the memory of the page (a WebAssembly worker of a few GiB at most) or of the shell.
//!
//! The numbers leave room for real capture: CMU's ASF has 31 bones and its longest AMC ~9 min
//! at 120 fps; a Mixamo or LAFAN1 BVH has 22–65 joints and LAFAN1's longest take ~8 min at
//! 30 fps.

/// Bytes of one file (ASF, AMC, BVH, a path, a scene).
pub const MAX_FILE_BYTES: usize = 256 << 20;
/// Bytes of the files of one drop in the page, together (each is read whole before the core
/// sees it).
pub const MAX_DROP_BYTES: usize = 512 << 20;
/// Bones of one skeleton (ASF bones, or BVH joints and end sites).
pub const MAX_BONES: usize = 1024;
/// Frames of one clip (≈ 70 min at 120 fps).
pub const MAX_FRAMES: usize = 500_000;
/// The slowest capture rate a clip may have (fps; a BVH's frame time at most 1 s): resampled
/// to the working rate, a clip of a lower rate would grow by the ratio.
pub const MIN_FPS: f64 = 1.0;
/// Frames × joints of one clip: what its poses take (32 bytes a cell as local rotations, 12 more
/// as world positions, and up to six channel values a joint while reading). 4 M cells is 18 min
/// of CMU's 31-bone skeleton at 120 fps, 3 h of LAFAN1's 22 joints at 30 fps.
pub const MAX_POSE_CELLS: usize = 4_000_000;
/// Points of one floor path (a path drawn in the page has a few hundred).
pub const MAX_PATH_POINTS: usize = 100_000;

/// Characters of a bone's or joint's name.
pub const MAX_NAME_CHARS: usize = 256;

/// A name longer than [`MAX_NAME_CHARS`]: how long it is, and the limit, in words.
pub fn name_too_long(name: &str) -> Option<(String, String)> {
    let n = name.chars().count();
    (n > MAX_NAME_CHARS).then(|| {
        (
            format!("{n} characters long"),
            format!("{MAX_NAME_CHARS} characters"),
        )
    })
}

/// Metres of one bone, after the file's length unit.
pub const MAX_BONE_M: f64 = 1.0e3;
/// Metres of a position (a root translation or offset), after the file's length unit: far
/// enough for any capture volume, near enough that an `f32` still holds it to the centimetre.
pub const MAX_POSITION_M: f64 = 1.0e5;

/// A BVH offset or position value, in the file's own unit: held to this while reading, where the
/// unit (metres, centimetres, inches, guessed later) is not known yet — 100 km in centimetres,
/// 10,000 km in metres: finite as an `f32`, though coarser than [`MAX_POSITION_M`], which BVH
/// positions are not checked against once their unit is chosen.
pub const MAX_BVH_COORDINATE: f64 = 1.0e7;

/// `n` bytes in words ("612.0 MiB").
pub fn bytes(n: usize) -> String {
    const MIB: f64 = (1u64 << 20) as f64;
    if n >= 1 << 20 {
        format!("{:.1} MiB", n as f64 / MIB)
    } else if n >= 1 << 10 {
        format!("{:.1} KiB", n as f64 / 1024.0)
    } else {
        format!("{n} bytes")
    }
}

/// Refuses the text of a file longer than [`MAX_FILE_BYTES`] (at line 1: it is not read on).
/// Every reader starts with this, whoever calls it.
pub(crate) fn check_file_size(file: &str, text: &str) -> Result<(), crate::ParseError> {
    if text.len() <= MAX_FILE_BYTES {
        return Ok(());
    }
    Err(crate::ParseError::new(
        file,
        1,
        crate::ParseErrorKind::TooLarge {
            what: "the file".into(),
            found: format!("{} ({} bytes)", bytes(text.len()), text.len()),
            limit: format!("{} ({MAX_FILE_BYTES} bytes)", bytes(MAX_FILE_BYTES)),
        },
    ))
}

/// A clip of `frames` frames of `joints` joints is past [`MAX_POSE_CELLS`]: what it is, and the
/// limit, in words (for [`crate::ParseErrorKind::TooLarge`]).
pub fn pose_cells_exceeded(frames: usize, joints: usize) -> Option<(String, String)> {
    let joints = joints.max(1);
    (frames.saturating_mul(joints) > MAX_POSE_CELLS).then(|| {
        (
            format!("{frames} frames of {joints} joints"),
            format!(
                "{MAX_POSE_CELLS} frames × joints ({} frames of this skeleton)",
                MAX_POSE_CELLS / joints
            ),
        )
    })
}

/// Reads a JSON array field into a `Vec`, refusing it as soon as it passes `MAX` items: a
/// file's arrays are held to their limits while they are read, so a 256 MiB file of points is
/// refused at the point past the limit rather than held whole first (`#[serde(deserialize_with
/// = "limits::at_most::<_, _, N>")]`). The error is JSON's, with the line and column.
pub fn at_most<'de, D, T, const MAX: usize>(d: D) -> Result<Vec<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    d.deserialize_seq(AtMost::<T, MAX>(std::marker::PhantomData))
}

/// [`at_most`] for an optional array (absent or null: `None`).
pub fn at_most_opt<'de, D, T, const MAX: usize>(d: D) -> Result<Option<Vec<T>>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    struct Some_<T, const MAX: usize>(std::marker::PhantomData<T>);
    impl<'de, T: serde::Deserialize<'de>, const MAX: usize> serde::de::Visitor<'de> for Some_<T, MAX> {
        type Value = Option<Vec<T>>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "null or an array of at most {MAX} items")
        }
        fn visit_none<E: serde::de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }
        fn visit_unit<E: serde::de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }
        fn visit_some<D2: serde::Deserializer<'de>>(self, d: D2) -> Result<Self::Value, D2::Error> {
            at_most::<D2, T, MAX>(d).map(Some)
        }
    }
    d.deserialize_option(Some_::<T, MAX>(std::marker::PhantomData))
}

struct AtMost<T, const MAX: usize>(std::marker::PhantomData<T>);

impl<'de, T: serde::Deserialize<'de>, const MAX: usize> serde::de::Visitor<'de> for AtMost<T, MAX> {
    type Value = Vec<T>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "an array of at most {MAX} items")
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1024));
        while let Some(item) = seq.next_element()? {
            if out.len() == MAX {
                return Err(serde::de::Error::custom(format!(
                    "more than {MAX} items here: walkreach reads at most {MAX}"
                )));
            }
            out.push(item);
        }
        Ok(out)
    }
}

/// The limits the page checks before it hands a file to the core, as TypeScript
/// (`web/src/core/generated/limits.ts`, kept current by `tests/ts_types.rs`).
pub fn typescript() -> String {
    format!(
        "// Generated from rust-core/src/limits.rs: do not edit. To rewrite it:\n\
         // WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types\n\n\
         /** Bytes of one file (ASF, AMC, BVH, a path, a scene) the page reads at most. */\n\
         export const MAX_FILE_BYTES = {MAX_FILE_BYTES};\n\n\
         /** Bytes of the files of one drop the page reads at most, together. */\n\
         export const MAX_DROP_BYTES = {MAX_DROP_BYTES};\n"
    )
}
