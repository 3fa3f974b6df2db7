//! What the page asks of the library besides graphs and plans (issue 12 §6): a skeleton's and a
//! clip's description, the census, a transition's clip, a BVH file's reading, and the options
//! of a graph build; `serde` structs the wasm boundary serialises (and deserialises), with the
//! TypeScript types generated from them (`web/src/core/generated/library.ts`).

use crate::amc::Motion;
use crate::graph::GraphParams;
use crate::skeleton::Skeleton;
use serde::{Deserialize, Serialize};

/// A skeleton as the page draws it. Lengths in metres.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SkeletonInfo<'a> {
    pub name: &'a str,
    /// The file it came from.
    pub file: &'a str,
    /// Joint names: "root", then the bones in file order (BVH: the root, then every joint and
    /// End Site).
    pub joints: Vec<&'a str>,
    /// Parent joint index of each joint; -1 for the root. Parents come before children.
    pub parents: Vec<i32>,
    /// Length of the bone that ends at each joint, in metres (0 for the root).
    pub lengths: Vec<f64>,
}

impl<'a> SkeletonInfo<'a> {
    pub fn of(s: &'a Skeleton) -> SkeletonInfo<'a> {
        SkeletonInfo {
            name: &s.name,
            file: &s.file,
            joints: s.joint_names(),
            parents: s
                .parents
                .iter()
                .map(|p| p.map_or(-1, |p| p as i32))
                .collect(),
            lengths: s.joint_lengths(),
        }
    }
}

/// A clip of the library.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ClipInfo<'a> {
    pub name: &'a str,
    /// The file it came from.
    pub file: &'a str,
    /// The library id of the skeleton it was read on.
    pub skeleton: usize,
    pub frames: usize,
    pub fps: f64,
    /// Seconds.
    pub duration: f64,
}

impl<'a> ClipInfo<'a> {
    pub fn of(m: &'a Motion, skeleton: usize) -> ClipInfo<'a> {
        ClipInfo {
            name: &m.name,
            file: &m.file,
            skeleton,
            frames: m.frames,
            fps: m.fps,
            duration: m.duration(),
        }
    }
}

/// What the library holds now (removed skeletons and clips not counted).
#[derive(Debug, Clone, Copy, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Census {
    pub skeletons: usize,
    pub clips: usize,
    /// The bytes the core's allocator holds now, where it counts them (the page's WebAssembly
    /// core does; null natively).
    pub heap_bytes: Option<usize>,
}

/// Where the blend lies in a transition's pose buffer (the source clip's frames before it, the
/// blend, the target clip's after).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct TransitionInfo {
    pub fps: f64,
    pub frames: usize,
    /// First blended frame of the buffer; frames before it are the source clip.
    pub blend_start: usize,
    /// One past the last blended frame; frames from it on are the target clip.
    pub blend_end: usize,
    /// α at each blended frame: the source clip's weight (the target's is 1 − α), Kovar's
    /// 2t³ − 3t² + 1 at t = (p + 1)/k (docs/algorithms.md §5).
    pub alpha: Vec<f64>,
    pub rms_cm: f64,
    pub from: usize,
    pub to: usize,
    pub i: usize,
    pub j: usize,
    /// The floor alignment the distance stage found for the transition's window pair (θ
    /// radians about +Y, then x0, z0 in metres), applied to the target clip.
    pub theta: f64,
    pub x0: f64,
    pub z0: f64,
}

/// What reading a BVH file added.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "BvhReply"))]
pub struct BvhAdded {
    pub skeleton: usize,
    /// The skeleton was made for this file (else an earlier file's was reused).
    pub new_skeleton: bool,
    pub clip: usize,
    /// `cm`, `m`, `in` or `cmu`, and why (given, or the guess's reasoning).
    pub units: &'static str,
    pub units_reason: String,
    /// What the conversion approximated, in words.
    pub warnings: Vec<String>,
}

/// Options of a graph build, as the page sends them (and a scene file keeps them,
/// `scene::SceneGraph`): every field optional, the core's defaults where absent; written
/// without the absent ones.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "GraphParamsIn", optional_fields))]
pub struct GraphOptions {
    /// Working rate in fps: clips are resampled to it before anything else.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fps: Option<f64>,
    /// Window k in frames at the working rate (default: a third of a second, Kovar's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<usize>,
    /// Transition threshold, RMS cm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub threshold_cm: Option<f64>,
    /// One weight per joint, in `SkeletonInfo.joints` order (root first); null = all 1.
    #[cfg_attr(feature = "ts", ts(as = "Option<Option<Vec<f64>>>"))]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
    /// Where `threshold_cm` keeps under a fifth of the frames, build at the smallest threshold
    /// that keeps half instead (`GraphJson.threshold_note` says so).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub auto_threshold: Option<bool>,
}

impl GraphOptions {
    /// Reads the options from JSON; an unknown field or a value of the wrong type is refused,
    /// in words.
    pub fn from_json(text: &str) -> Result<GraphOptions, String> {
        serde_json::from_str(text).map_err(|e| format!("graph options: {e}"))
    }

    /// The build's parameters: the defaults, as these options set them (a rate without a
    /// window sets the window to a third of a second at that rate).
    pub fn params(&self) -> GraphParams {
        let mut p = GraphParams::default();
        if let Some(f) = self.fps {
            p.fps = f;
            p.window = ((f / 3.0).round() as usize).max(2);
        }
        p.window = self.window.unwrap_or(p.window);
        p.threshold_cm = self.threshold_cm.unwrap_or(p.threshold_cm);
        p.weights = self.weights.clone();
        p
    }
}

/// The TypeScript declarations of these structs, of the footprints and of the roles, as
/// `web/src/core/generated/library.ts` holds them (`tests/ts_types.rs` checks the file).
#[cfg(feature = "ts")]
pub fn typescript() -> String {
    use ts_rs::TS;
    let cfg = ts_rs::Config::default();
    let decls = [
        SkeletonInfo::decl(&cfg),
        ClipInfo::decl(&cfg),
        Census::decl(&cfg),
        TransitionInfo::decl(&cfg),
        BvhAdded::decl(&cfg),
        GraphOptions::decl(&cfg),
        crate::quality::Footprint::decl(&cfg),
        crate::roles::RoleJoints::decl(&cfg),
        crate::roles::RolesReport::decl(&cfg),
        crate::roles::RoleFound::decl(&cfg),
    ];
    crate::graph::report::declarations("rust-core/src/info.rs", &decls)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rate_alone_sets_a_third_of_a_second_of_window() {
        let p = GraphOptions::from_json(r#"{"fps": 60}"#).unwrap().params();
        assert_eq!((p.fps, p.window), (60.0, 20));
        let p = GraphOptions::from_json(r#"{"fps": 60, "window": 7, "weights": null}"#)
            .unwrap()
            .params();
        assert_eq!((p.window, p.weights), (7, None));
        assert_eq!(
            GraphOptions::from_json("{}").unwrap().params(),
            GraphParams::default()
        );
    }

    #[test]
    fn unknown_graph_options_are_refused_in_words() {
        let e = GraphOptions::from_json(r#"{"threshold": 5}"#).unwrap_err();
        assert!(e.contains("unknown field `threshold`"), "{e}");
    }
}
