//! The one binding module: exports the walkreach core to JavaScript with wasm-bindgen.
//!
//! Calls are coarse: a whole file in, a whole clip's poses out as one `Float32Array`
//! (frames × joints × 7: position x y z in metres, Y up, then world rotation quaternion
//! x y z w). Metadata crosses as JSON strings. Errors are thrown as JS `Error`s whose
//! message names the file and line. The contract is written out in `docs/wasm-api.md`.
//!
//! Ownership: the worker holds one [`Library`] for the page's life; every buffer returned
//! is a fresh copy owned by JavaScript (safe to transfer to the page).

use std::sync::Mutex;
use walkreach::{fk, parse_amc, parse_asf, Motion, Poses, Skeleton};
use wasm_bindgen::prelude::*;

static PANIC_MESSAGE: Mutex<Option<String>> = Mutex::new(None);

/// Records a panic's message so the worker can report it after the trap
/// (instead of logging to the console and leaving a dead page).
#[wasm_bindgen]
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let msg = match info.payload().downcast_ref::<&str>() {
            Some(s) => s.to_string(),
            None => info
                .payload()
                .downcast_ref::<String>()
                .cloned()
                .unwrap_or_else(|| "unknown panic".into()),
        };
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        if let Ok(mut m) = PANIC_MESSAGE.lock() {
            *m = Some(format!("{msg}{at}"));
        }
    }));
}

/// The last panic's message, once.
#[wasm_bindgen]
pub fn take_panic_message() -> Option<String> {
    PANIC_MESSAGE.lock().ok().and_then(|mut m| m.take())
}

/// Panics on purpose, so tests can check that the page survives a crashed core.
#[wasm_bindgen]
pub fn debug_panic() {
    panic!("debug_panic was called (a deliberate crash for testing)");
}

#[wasm_bindgen]
pub fn core_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

struct Clip {
    skeleton: usize,
    motion: Motion,
    poses: Poses,
}

/// Skeletons and clips parsed so far.
#[wasm_bindgen]
#[derive(Default)]
pub struct Library {
    skeletons: Vec<Skeleton>,
    clips: Vec<Clip>,
}

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

#[wasm_bindgen]
impl Library {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Library {
        Library::default()
    }

    /// Parses an ASF; returns its skeleton id.
    pub fn add_skeleton(&mut self, file_name: &str, text: &str) -> Result<u32, JsError> {
        let s = parse_asf(file_name, text).map_err(js_err)?;
        self.skeletons.push(s);
        Ok((self.skeletons.len() - 1) as u32)
    }

    /// Parses an AMC against a skeleton and runs forward kinematics; returns its clip id.
    pub fn add_clip(
        &mut self,
        skeleton: u32,
        file_name: &str,
        text: &str,
        source_fps: f64,
    ) -> Result<u32, JsError> {
        let s = self.skeleton(skeleton)?;
        let motion = parse_amc(file_name, text, s, source_fps).map_err(js_err)?;
        let poses = fk::motion_poses(s, &motion);
        self.clips.push(Clip {
            skeleton: skeleton as usize,
            motion,
            poses,
        });
        Ok((self.clips.len() - 1) as u32)
    }

    /// `{"name", "file", "joints": [...], "parents": [...], "lengths": [...]}`.
    pub fn skeleton_info(&self, skeleton: u32) -> Result<String, JsError> {
        let s = self.skeleton(skeleton)?;
        let parents: Vec<i64> = s
            .parents
            .iter()
            .map(|p| p.map_or(-1, |p| p as i64))
            .collect();
        Ok(serde_json::json!({
            "name": s.name,
            "file": s.file,
            "joints": s.joint_names(),
            "parents": parents,
            "lengths": s.joint_lengths(),
        })
        .to_string())
    }

    /// `{"name", "file", "skeleton", "frames", "fps", "duration"}`.
    pub fn clip_info(&self, clip: u32) -> Result<String, JsError> {
        let c = self.clip(clip)?;
        Ok(serde_json::json!({
            "name": c.motion.name,
            "file": c.motion.file,
            "skeleton": c.skeleton,
            "frames": c.motion.frames,
            "fps": c.motion.fps,
            "duration": c.motion.duration(),
        })
        .to_string())
    }

    /// frames × joints × 7 floats (see the module docs).
    pub fn clip_pose_buffer(&self, clip: u32) -> Result<Vec<f32>, JsError> {
        Ok(self.clip(clip)?.poses.to_buffer())
    }
}

impl Library {
    fn skeleton(&self, id: u32) -> Result<&Skeleton, JsError> {
        self.skeletons
            .get(id as usize)
            .ok_or_else(|| JsError::new(&format!("no skeleton with id {id}")))
    }
    fn clip(&self, id: u32) -> Result<&Clip, JsError> {
        self.clips
            .get(id as usize)
            .ok_or_else(|| JsError::new(&format!("no clip with id {id}")))
    }
}
