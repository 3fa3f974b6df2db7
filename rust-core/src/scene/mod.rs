//! Scenes (issue 14 §1): an ordered list of tasks on one floor — walk along a path, walk to and
//! reach a target, stand for a time — that the character does in order as one continuous
//! motion, each task's search starting where the last one ended (the paper's coordination of
//! locomotion and manipulation, repeated). The file format is `docs/scene-format.md`; planning
//! is [`plan::plan_scene`].

pub mod plan;

use crate::limits::{MAX_FILE_BYTES, MAX_PATH_POINTS};
use crate::reach::Hand;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// What a scene file says it is (`"format"`).
pub const FORMAT: &str = "walkreach scene";
/// The newest version this build reads and writes.
pub const VERSION: u32 = 1;
/// Tasks of one scene at most.
pub const MAX_TASKS: usize = 100;
/// The longest a stand lasts (s).
pub const MAX_STAND_S: f64 = 60.0;

/// A scene as its file holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// [`FORMAT`]: a JSON file that is not a scene is told apart from an old scene.
    pub format: String,
    /// The version that wrote it (1 …); a newer file than this build reads is refused in words.
    pub version: u32,
    pub tasks: Vec<Task>,
}

/// One task of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Task {
    /// Walk along a floor path (x, z in metres; its first point is moved to where the
    /// character stands when the task begins, if it is not there already).
    Walk { path: Vec<[f64; 2]> },
    /// Walk to a target and reach it with a hand: along `path` if there is one, else straight
    /// toward it. The arm returns to rest before the next task.
    Reach {
        target: [f64; 3],
        #[serde(default = "auto")]
        hand: Hand,
        #[serde(default)]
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
        }
    }

    /// Reads a scene file's text (`file` names it in errors): JSON of [`Scene`], of this
    /// format, a version this build reads, and tasks it can plan (finite numbers, paths of at
    /// least two points, at most [`MAX_TASKS`] tasks).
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
