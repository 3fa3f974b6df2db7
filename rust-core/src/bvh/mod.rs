//! Reading Biovision Hierarchy (BVH) motion files and turning them into the core's ASF-shaped
//! [`Skeleton`](crate::Skeleton) and [`Motion`](crate::Motion).
//!
//! The format (Biovision; described in Meredith & Maddock 2001, "Motion capture file formats
//! explained") is a `HIERARCHY` of joints, then a `MOTION` table:
//!
//! ```text
//! HIERARCHY
//! ROOT Hips                      one root; its channels usually include positions
//! {
//!   OFFSET 0 0 0                 the joint's place in its parent's frame (file units)
//!   CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
//!   JOINT LeftUpLeg { … }        children, any depth
//!   End Site { OFFSET 0 -7 0 }   a leaf's tip: an offset and nothing else
//! }
//! MOTION
//! Frames: 3
//! Frame Time: 0.008333          seconds per frame (fps = 1 / frame time)
//! 0 17.2 0 5 -3 2 …             one line per frame: every joint's channels, in file order
//! ```
//!
//! Rotations are degrees about the world-aligned axes of the joint's rest frame (BVH rest frames
//! have no orientation of their own). A joint's world transform is
//! `parent_world · T(t) · R` where R is the product of its rotation channels *in the order
//! listed* (`Zrotation Xrotation Yrotation` is R = Rz·Rx·Ry on column vectors, so Ry acts
//! first) and t is its translation:
//!
//! * the root: its OFFSET plus its position channels, as Biovision and Meredith & Maddock
//!   define it (and as three.js's BVHLoader reads it);
//! * any other joint with position channels (the LAFAN1 layout puts `Xposition Yposition
//!   Zposition` on every joint and writes its OFFSET into them every frame): the channels
//!   *replace* the OFFSET on the axes they cover, as the LAFAN1 and Holden readers do; adding
//!   them would double every bone. Bones in the core are rigid, so the first frame's values
//!   are kept and [`BvhWarning`]s say when they move or disagree with the OFFSET.
//!
//! Translation always comes before rotation (T·R), wherever the position channels sit in the
//! CHANNELS list; only the rotation channels' order among themselves matters.
//!
//! The conversion ([`Bvh::import`]) keeps the BVH's joint numbering: Skeleton joint `k` is BVH
//! joint `k` (the root, then joints and End Sites in file order), so joint positions can be
//! compared one to one. A BVH joint's rotation moves its *children*; an ASF bone's dofs move
//! the bone itself. So the bone that ends at joint J (from J's parent P) carries P's rotation
//! channels, and siblings each carry a copy:
//!
//! ```text
//!   BVH:   Spine1 (rotates) ──┬── Neck           Core:  bone Neck      dofs = Spine1's rotations
//!                             ├── LeftShoulder          bone LeftShoulder dofs = Spine1's rotations
//!                             └── RightShoulder         bone RightShoulder dofs = Spine1's rotations
//! ```
//!
//! Bones whose parent is the ROOT have no dofs: the root's rotation is the Skeleton root's.
//! [`crate::skeleton::compose`] applies the first listed rotation first, the reverse of BVH's
//! reading order, so rotation channels are stored reversed (file `Z X Y` → dofs `Y X Z`).
//! A joint with rotation channels but no child (no End Site) moves no point, so its rotation
//! is dropped.
//!
//! BVH states no length unit: see [`Units`] and [`Units::guess`].

mod convert;
mod from_skeleton;
mod library;
mod parse;
mod units;
mod write;

pub use convert::BvhImport;
pub use from_skeleton::SkeletonLayout;
pub use library::{read_library, same_skeleton, BvhLibrary, SAME_BONE_M};
pub use parse::parse_bvh;
pub use units::Units;
pub use write::{bvh_text, write_bvh, write_skeleton_bvh};

use crate::skeleton::Channel;
use glam::DVec3;
use std::fmt;

/// A parsed BVH file, as the file has it (degrees, file length units), stored data-oriented:
/// the joints in file order and one flat frames × [`Bvh::channel_count`] table of values.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// The file's name as the user gave it.
    pub file: String,
    /// Root first, then every JOINT and End Site in file order (parents before children).
    pub joints: Vec<BvhJoint>,
    pub frames: usize,
    /// Seconds per frame (`Frame Time:`), at least 0.0001.
    pub frame_time: f64,
    /// `values[f * channel_count + first_channel + i]` is joint channel `i` in frame `f`
    /// (0-based), as written in the file.
    pub values: Vec<f64>,
    /// The 1-based line of each frame's values in the file (empty for a BVH made here).
    pub frame_lines: Vec<usize>,
}

/// One BVH joint, or an End Site.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    /// The file's name for it; an End Site is named `<parent>_end` (made unique with a number).
    pub name: String,
    /// `None` for the root.
    pub parent: Option<usize>,
    /// OFFSET, file units, in the parent's (world-aligned) rest frame.
    pub offset: DVec3,
    /// Channels in file order: Xposition … as [`Channel::Tx`] …, Xrotation … as [`Channel::Rx`] ….
    pub channels: Vec<Channel>,
    /// Index of the joint's first channel within a frame.
    pub first_channel: usize,
    pub end_site: bool,
    /// 1-based line of its ROOT / JOINT / End Site keyword.
    pub line: usize,
}

impl Bvh {
    /// Frames per second: 1 / frame time, or the whole rate it rounds from. Files write the
    /// frame time to a few decimals (0.033333, 0.008333), which as 1 / frame time is 30.00003
    /// or 120.0048 fps: a whole rate within 0.01 % is what the file meant, and a working rate
    /// of 30 fps must not be refused as faster than a source of 29.9999.
    pub fn fps(&self) -> f64 {
        let r = 1.0 / self.frame_time;
        let whole = r.round();
        if whole > 0.0 && (r - whole).abs() <= 1e-4 * r {
            whole
        } else {
            r
        }
    }

    /// Values in one frame: the sum of every joint's channels.
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// One frame's values (`f` 0-based), or `None` past the end.
    pub fn frame(&self, f: usize) -> Option<&[f64]> {
        let n = self.channel_count();
        self.values.get(f * n..(f + 1) * n)
    }

    /// The index of a joint (End Sites included) by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The number of End Sites.
    pub fn end_site_count(&self) -> usize {
        self.joints.iter().filter(|j| j.end_site).count()
    }
}

/// The BVH name of a channel ("Xposition" … "Zrotation").
pub fn channel_name(c: Channel) -> &'static str {
    match c {
        Channel::Tx => "Xposition",
        Channel::Ty => "Yposition",
        Channel::Tz => "Zposition",
        Channel::Rx => "Xrotation",
        Channel::Ry => "Yrotation",
        Channel::Rz => "Zrotation",
    }
}

/// Something the conversion did that the user should know, in words ([`fmt::Display`]).
#[derive(Debug, Clone, PartialEq)]
pub enum BvhWarning {
    /// A non-root joint's position channels move it in its parent by more than 1 mm over the
    /// clip; the core's bones are rigid, so the first frame's place is kept.
    JointMoves {
        joint: String,
        /// The largest distance from its first-frame place, metres.
        largest_change_m: f64,
        /// 1-based frame where that happens.
        frame: usize,
    },
    /// A non-root joint's first-frame position channels differ from its OFFSET by more than
    /// 1 mm; the bone follows the channels.
    PositionNotOffset { joint: String, difference_m: f64 },
    /// The root has a non-zero OFFSET and its first-frame position channels repeat it: BVH adds
    /// the two, so if the writer meant the channels as the whole position, the character stands
    /// offset by the OFFSET (twice as high, typically).
    RootOffsetRepeated { offset_m: DVec3 },
}

impl fmt::Display for BvhWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BvhWarning::JointMoves {
                joint,
                largest_change_m,
                frame,
            } => write!(
                f,
                "joint '{joint}' moves in its parent by up to {:.1} mm (frame {frame}); \
                 walkreach's bones are rigid, so it keeps the first frame's place",
                largest_change_m * 1000.0
            ),
            BvhWarning::PositionNotOffset {
                joint,
                difference_m,
            } => write!(
                f,
                "joint '{joint}': its position channels differ from its OFFSET by {:.1} mm in \
                 the first frame; the bone follows the channels",
                difference_m * 1000.0
            ),
            BvhWarning::RootOffsetRepeated { offset_m } => write!(
                f,
                "the root's OFFSET ({:.3}, {:.3}, {:.3}) m is repeated in its first-frame \
                 position channels; BVH adds the two, so if the file meant the channels alone \
                 the character stands that far off",
                offset_m.x, offset_m.y, offset_m.z
            ),
        }
    }
}
