//! Scenes (issue 14 §1): an ordered list of tasks on one floor — walk along a path, walk to and
//! reach a target, stand for a time — that the character does in order as one continuous
//! motion, each task's search starting where the last one ended (the paper's coordination of
//! locomotion and manipulation, repeated). The file format is `docs/scene-format.md`; planning
//! is [`plan::plan_scene`].
//!
//! Version 2 carries what the scene was planned on besides its tasks: the graph's clips and
//! build settings ([`SceneGraph`]), and the clip files ([`SceneClip`]), each named by the
//! SHA-256 of its text and, for a user's own clips, carried whole in the file. A version-1
//! file is still read (as the scene it was: no graph, no clips).

pub mod plan;

use crate::info::GraphOptions;
use crate::limits::{MAX_FILE_BYTES, MAX_PATH_POINTS, MIN_FPS};
use crate::reach::Hand;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// What a scene file says it is (`"format"`).
pub const FORMAT: &str = "walkreach scene";
/// The newest version this build reads and writes.
pub const VERSION: u32 = 2;
/// The first version whose files may carry `graph` and `clips`.
pub const CLIPS_VERSION: u32 = 2;
/// Clips one scene lists at most (in `clips`, and in `graph.clips`).
pub const MAX_CLIPS: usize = 4096;
/// The highest AMC capture rate a scene may state (fps): the AMC reader's own bound.
pub const MAX_CLIP_FPS: f64 = 10_000.0;
/// The BVH length units a scene's clip may name (`bvh::Units::parse`'s short names).
pub const UNITS: [&str; 4] = ["cm", "m", "in", "cmu"];
/// Tasks of one scene at most.
pub const MAX_TASKS: usize = 100;
/// The longest a stand lasts (s).
pub const MAX_STAND_S: f64 = 60.0;

/// A scene as its file holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "SceneFile"))]
pub struct Scene {
    /// [`FORMAT`]: a JSON file that is not a scene is told apart from an old scene.
    pub format: String,
    /// The version that wrote it (1 …); a newer file than this build reads is refused in words.
    pub version: u32,
    /// Held while read to ten times [`MAX_TASKS`] (a huge list stops there); the exact limit
    /// is checked after, in words.
    #[serde(deserialize_with = "crate::limits::at_most::<_, _, { 10 * MAX_TASKS }>")]
    pub tasks: Vec<Task>,
    /// The graph the scene was planned on (version 2 on; absent: not said).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub graph: Option<SceneGraph>,
    /// The clip files the graph was built from (version 2 on; absent: not said). Held while
    /// read to ten times [`MAX_CLIPS`], the exact limit checked after.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::limits::at_most_opt::<_, _, { 10 * MAX_CLIPS }>"
    )]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub clips: Option<Vec<SceneClip>>,
}

/// The motion graph a scene was planned on: which clips, and the build's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SceneGraph {
    /// The names of the clips the graph was built on, in order, as the page names them (a
    /// clip file's name without its extension: `16_15` for `16_15.amc`).
    #[serde(deserialize_with = "crate::limits::at_most::<_, _, { 10 * MAX_CLIPS }>")]
    pub clips: Vec<String>,
    /// The build's settings (the core's defaults where a field is absent).
    pub options: GraphOptions,
}

/// A clip file a scene was planned with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SceneClip {
    /// The file's name (`16_15.amc`), unique in the list.
    pub name: String,
    pub kind: ClipKind,
    /// The SHA-256 of the file's text as UTF-8: 64 lowercase hex digits ([`sha256_hex`]).
    pub sha256: String,
    /// An AMC's capture rate (fps), where it is not the reader's default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub fps: Option<f64>,
    /// A BVH's length unit: `cm`, `m`, `in` or `cmu` (absent: guessed from its height).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub units: Option<String>,
    /// An AMC's skeleton: the name of an ASF in the list (absent: the list's only ASF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub skeleton: Option<String>,
    /// The file's whole text, where the scene carries it (a user's own clips); absent, the
    /// clip is only referenced (the default library's), and whoever opens the scene gives it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "ts", ts(optional))]
    pub embedded: Option<String>,
}

/// What kind of file a [`SceneClip`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "SceneClipKind"))]
pub enum ClipKind {
    Asf,
    Amc,
    Bvh,
}

impl ClipKind {
    pub fn name(self) -> &'static str {
        match self {
            ClipKind::Asf => "asf",
            ClipKind::Amc => "amc",
            ClipKind::Bvh => "bvh",
        }
    }
}

/// The SHA-256 of `text` as UTF-8, as 64 lowercase hex digits: how a scene names a clip's
/// file, so that a scene opened on other files than it was saved with can tell.
pub fn sha256_hex(text: &str) -> String {
    use sha2::{Digest, Sha256};
    use std::fmt::Write as _;
    let digest = Sha256::digest(text.as_bytes());
    let mut out = String::with_capacity(64);
    for b in digest {
        let _ = write!(out, "{b:02x}");
    }
    out
}

/// One task of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[cfg_attr(feature = "ts", ts(rename = "SceneTask"))]
pub enum Task {
    /// Walk along a floor path (x, z in metres; its first point is moved to where the
    /// character stands when the task begins, if it is not there already).
    Walk {
        #[serde(deserialize_with = "crate::limits::at_most::<_, _, MAX_PATH_POINTS>")]
        path: Vec<[f64; 2]>,
    },
    /// Walk to a target and reach it with a hand: along `path` if there is one, else straight
    /// toward it. The arm returns to rest before the next task.
    Reach {
        target: [f64; 3],
        #[serde(default = "auto")]
        hand: Hand,
        #[serde(
            default,
            deserialize_with = "crate::limits::at_most_opt::<_, _, MAX_PATH_POINTS>"
        )]
        path: Option<Vec<[f64; 2]>>,
    },
    /// Stand where the character is for a time (s).
    Stand { seconds: f64 },
}

fn auto() -> Hand {
    Hand::Auto
}

impl Task {
    /// The task's kind, as its file names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Task::Walk { .. } => "walk",
            Task::Reach { .. } => "reach",
            Task::Stand { .. } => "stand",
        }
    }
}

/// A scene file that cannot be read, or a scene that cannot be planned.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SceneError {
    #[error("{file}: not a scene file: {why}")]
    NotJson { file: String, why: String },
    #[error("{file}: not a walkreach scene (its \"format\" is '{found}', not '{FORMAT}')")]
    Foreign { file: String, found: String },
    #[error(
        "{file}: written by a newer walkreach (scene version {found}); this one reads versions \
         1 to {VERSION}"
    )]
    Newer { file: String, found: u32 },
    #[error("{file}: task {task} ({kind}): {why}")]
    BadTask {
        file: String,
        task: usize,
        kind: &'static str,
        why: String,
    },
    #[error("{file}: {why}")]
    Invalid { file: String, why: String },
    /// Clip `clip` (1-based) of the scene's `clips` is not one this build can use.
    #[error("{file}: clip {clip} ('{}'): {why}", crate::error::clip(.name))]
    BadClip {
        file: String,
        clip: usize,
        name: String,
        why: String,
    },
    /// Planning task `task` failed.
    #[error("task {task} ({kind}): {why}")]
    Plan {
        task: usize,
        kind: &'static str,
        why: String,
    },
}

impl Scene {
    /// A scene of these tasks, in this build's format and version.
    pub fn new(tasks: Vec<Task>) -> Scene {
        Scene {
            format: FORMAT.into(),
            version: VERSION,
            tasks,
            graph: None,
            clips: None,
        }
    }

    /// Reads a scene file's text (`file` names it in errors): JSON of [`Scene`], of this
    /// format, a version this build reads, and tasks it can plan (finite numbers, paths of at
    /// least two points, at most [`MAX_TASKS`] tasks). A version-1 file has no `graph` or
    /// `clips` (they are refused there, as any unknown field is); a later one's are checked
    /// ([`SceneClip`]: names, hashes, rates, units, skeletons).
    pub fn read(file: &str, text: &str) -> Result<Scene, SceneError> {
        let invalid = |why: String| SceneError::Invalid {
            file: file.into(),
            why,
        };
        if text.len() > MAX_FILE_BYTES {
            return Err(invalid(format!(
                "the file is {}; walkreach reads files of at most {}",
                crate::limits::bytes(text.len()),
                crate::limits::bytes(MAX_FILE_BYTES)
            )));
        }
        // The format and version first, so that a foreign or newer file is told as such rather
        // than by the first field this build does not know.
        #[derive(Deserialize)]
        struct Head {
            format: Option<String>,
            version: Option<u32>,
            // Whether the fields of version 2 are there at all (a null one too).
            #[serde(default, deserialize_with = "present")]
            graph: bool,
            #[serde(default, deserialize_with = "present")]
            clips: bool,
        }
        // serde's words clipped (they may quote the file), then where: the line and column.
        let not_json = |e: serde_json::Error| {
            let words = e.to_string();
            let at = format!(" at line {} column {}", e.line(), e.column());
            let words = words.strip_suffix(&at).unwrap_or(&words);
            SceneError::NotJson {
                file: file.into(),
                why: format!("{}{at}", crate::error::clip(words)),
            }
        };
        let head: Head = serde_json::from_str(text).map_err(not_json)?;
        let found = head.format.unwrap_or_default();
        if found != FORMAT {
            return Err(SceneError::Foreign {
                file: file.into(),
                found: crate::error::clip(&found).into_owned(),
            });
        }
        match head.version {
            Some(v) if v > VERSION => {
                return Err(SceneError::Newer {
                    file: file.into(),
                    found: v,
                })
            }
            Some(0) | None => return Err(invalid("its \"version\" must be 1 or more".into())),
            Some(v) if v < CLIPS_VERSION => {
                if let Some(field) = [("graph", head.graph), ("clips", head.clips)]
                    .into_iter()
                    .find_map(|(f, there)| there.then_some(f))
                {
                    return Err(invalid(format!(
                        "\"{field}\" is a field of scene version {CLIPS_VERSION} on; this file \
                         says version {v} (write version {CLIPS_VERSION} to keep it)"
                    )));
                }
            }
            Some(_) => {}
        }
        let scene: Scene = serde_json::from_str(text).map_err(not_json)?;
        scene.check(file)?;
        Ok(scene)
    }

    /// The scene as its file holds it (pretty JSON).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scene serialises")
    }

    fn check(&self, file: &str) -> Result<(), SceneError> {
        self.check_tasks(file)?;
        if let Some(g) = &self.graph {
            check_graph(file, g)?;
        }
        if let Some(clips) = &self.clips {
            check_clips(file, clips)?;
        }
        Ok(())
    }

    fn check_tasks(&self, file: &str) -> Result<(), SceneError> {
        if self.tasks.is_empty() {
            return Err(SceneError::Invalid {
                file: file.into(),
                why: "the scene has no tasks".into(),
            });
        }
        if self.tasks.len() > MAX_TASKS {
            return Err(SceneError::Invalid {
                file: file.into(),
                why: format!(
                    "the scene has {} tasks; walkreach plans at most {MAX_TASKS}",
                    self.tasks.len()
                ),
            });
        }
        for (i, t) in self.tasks.iter().enumerate() {
            let bad = |why: String| SceneError::BadTask {
                file: file.into(),
                task: i + 1,
                kind: t.kind(),
                why,
            };
            let path_ok = |p: &[[f64; 2]]| -> Result<(), SceneError> {
                // One point fewer than a path file may have: the walk may put where the
                // character stands before it.
                let most = MAX_PATH_POINTS - 1;
                if p.len() < 2 || p.len() > most {
                    return Err(bad(format!(
                        "a path needs 2 to {most} points, not {}",
                        p.len()
                    )));
                }
                match p
                    .iter()
                    .position(|q| !(q[0].is_finite() && q[1].is_finite()))
                {
                    Some(k) => Err(bad(format!("path point {k} is not finite"))),
                    None => Ok(()),
                }
            };
            match t {
                Task::Walk { path } => path_ok(path)?,
                Task::Reach { target, path, .. } => {
                    if !target.iter().all(|v| v.is_finite()) {
                        return Err(bad("the target is not a finite point".into()));
                    }
                    if let Some(p) = path {
                        path_ok(p)?;
                    }
                }
                Task::Stand { seconds } => {
                    if !(seconds.is_finite() && *seconds > 0.0 && *seconds <= MAX_STAND_S) {
                        return Err(bad(format!(
                            "a stand lasts more than 0 and at most {MAX_STAND_S} s, not {seconds}"
                        )));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Deserialises any value as `true`: with `#[serde(default)]`, whether a field is there.
fn present<'de, D: serde::Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
    serde::de::IgnoredAny::deserialize(d).map(|_| true)
}

/// A clip's name as a scene may give it: not empty, at most [`MAX_NAME_CHARS`] characters.
fn name_fault(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("the name is empty".into());
    }
    crate::limits::name_too_long(name)
        .map(|(found, limit)| format!("the name is {found}; names are at most {limit}"))
}

/// The graph's clip names and build settings.
fn check_graph(file: &str, g: &SceneGraph) -> Result<(), SceneError> {
    let invalid = |why: String| SceneError::Invalid {
        file: file.into(),
        why,
    };
    if g.clips.len() > MAX_CLIPS {
        return Err(invalid(format!(
            "\"graph.clips\" lists {} clips; a scene lists at most {MAX_CLIPS}",
            g.clips.len()
        )));
    }
    let mut seen = std::collections::HashSet::new();
    for (i, name) in g.clips.iter().enumerate() {
        if let Some(why) = name_fault(name) {
            return Err(invalid(format!("\"graph.clips\" clip {}: {why}", i + 1)));
        }
        if !seen.insert(name.as_str()) {
            return Err(invalid(format!(
                "\"graph.clips\" names '{}' twice",
                crate::error::clip(name)
            )));
        }
    }
    let o = &g.options;
    let bad = |field: &str, why: String| invalid(format!("\"graph.options.{field}\": {why}"));
    if let Some(f) = o.fps {
        if !(MIN_FPS..=MAX_CLIP_FPS).contains(&f) {
            return Err(bad(
                "fps",
                format!(
                    "the working rate must be between {MIN_FPS} and {MAX_CLIP_FPS} fps, not {f}"
                ),
            ));
        }
    }
    if let Some(w) = o.window {
        if w < 2 {
            return Err(bad(
                "window",
                format!("a window is 2 frames or more, not {w}"),
            ));
        }
    }
    if let Some(t) = o.threshold_cm {
        let most = crate::graph::MAX_THRESHOLD_CM;
        if !(t.is_finite() && t > 0.0 && t <= most) {
            return Err(bad(
                "threshold_cm",
                format!("a threshold is more than 0 and at most {most} cm, not {t}"),
            ));
        }
    }
    if let Some(w) = &o.weights {
        let most = crate::limits::MAX_BONES + 1;
        if w.len() > most {
            return Err(bad(
                "weights",
                format!("{} weights; a skeleton has at most {most} joints", w.len()),
            ));
        }
        if let Some(k) = w.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(bad(
                "weights",
                format!("weight {k} is {}, not a finite number of 0 or more", w[k]),
            ));
        }
    }
    Ok(())
}

/// The clip list: names unique, hashes of the right shape (and of the text, where it is
/// carried), each field on the kind of file it is for, and an AMC's skeleton an ASF of the list.
fn check_clips(file: &str, clips: &[SceneClip]) -> Result<(), SceneError> {
    if clips.len() > MAX_CLIPS {
        return Err(SceneError::Invalid {
            file: file.into(),
            why: format!(
                "\"clips\" lists {} clips; a scene lists at most {MAX_CLIPS}",
                clips.len()
            ),
        });
    }
    let mut kinds = std::collections::HashMap::new();
    for (i, c) in clips.iter().enumerate() {
        let bad = |why: String| SceneError::BadClip {
            file: file.into(),
            clip: i + 1,
            name: c.name.clone(),
            why,
        };
        if let Some(why) = name_fault(&c.name) {
            return Err(bad(why));
        }
        if kinds.insert(c.name.as_str(), c.kind).is_some() {
            return Err(bad("the list names this clip twice".into()));
        }
        let hex = |b: u8| b.is_ascii_digit() || (b'a'..=b'f').contains(&b);
        if c.sha256.len() != 64 || !c.sha256.bytes().all(hex) {
            return Err(bad(format!(
                "\"sha256\" must be 64 lowercase hex digits, not '{}'",
                crate::error::clip(&c.sha256)
            )));
        }
        if let Some(text) = &c.embedded {
            let have = sha256_hex(text);
            if have != c.sha256 {
                return Err(bad(format!(
                    "the embedded text's SHA-256 is {}…, not the \"sha256\" {}…: the text or \
                     the hash was changed",
                    &have[..12],
                    &c.sha256[..12]
                )));
            }
        }
        let only = |field: &str, on: ClipKind| {
            bad(format!(
                "\"{field}\" is for {} files, not {}",
                on.name().to_uppercase(),
                c.kind.name().to_uppercase()
            ))
        };
        if let Some(f) = c.fps {
            if c.kind != ClipKind::Amc {
                return Err(only("fps", ClipKind::Amc));
            }
            if !(MIN_FPS..=MAX_CLIP_FPS).contains(&f) {
                return Err(bad(format!(
                    "\"fps\": the frame rate must be between {MIN_FPS} and {MAX_CLIP_FPS} fps, \
                     not {f}"
                )));
            }
        }
        if let Some(u) = &c.units {
            if c.kind != ClipKind::Bvh {
                return Err(only("units", ClipKind::Bvh));
            }
            if !UNITS.contains(&u.as_str()) {
                return Err(bad(format!(
                    "\"units\" is '{}', not one of {}",
                    crate::error::clip(u),
                    UNITS.join(", ")
                )));
            }
        }
        if c.skeleton.is_some() && c.kind != ClipKind::Amc {
            return Err(only("skeleton", ClipKind::Amc));
        }
    }
    // Skeletons once every name is known (an ASF may come after its clips).
    for (i, c) in clips.iter().enumerate() {
        if let Some(s) = &c.skeleton {
            if kinds.get(s.as_str()) != Some(&ClipKind::Asf) {
                return Err(SceneError::BadClip {
                    file: file.into(),
                    clip: i + 1,
                    name: c.name.clone(),
                    why: format!(
                        "its \"skeleton\" '{}' is not an ASF of the list",
                        crate::error::clip(s)
                    ),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_is_present_even_when_null() {
        #[derive(Deserialize)]
        struct H {
            #[serde(default, deserialize_with = "present")]
            graph: bool,
        }
        let h = |t: &str| serde_json::from_str::<H>(t).unwrap().graph;
        assert!(h(r#"{"graph": null}"#) && h(r#"{"graph": {"a": [1]}}"#) && !h("{}"));
    }

    #[test]
    fn names_are_held_to_the_limits() {
        assert_eq!(name_fault("a.amc"), None);
        assert_eq!(name_fault("").as_deref(), Some("the name is empty"));
        assert!(name_fault(&"é".repeat(MAX_NAME + 1))
            .unwrap()
            .contains("257 characters long"));
        assert_eq!(name_fault(&"é".repeat(MAX_NAME)), None);
    }

    const MAX_NAME: usize = crate::limits::MAX_NAME_CHARS;

    #[test]
    fn a_version_1_scene_written_again_stays_version_1() {
        let mut s = Scene::new(vec![Task::Stand { seconds: 1.0 }]);
        s.version = 1;
        let again = Scene::read("s", &s.to_json()).unwrap();
        assert_eq!(again, s);
    }
}
