//! Scenes in the page (issue 14 §1): a scene file planned on the library's graph by the core,
//! the same planner the CLI's `walkreach scene` runs (`walkreach::scene`), so the same scene on
//! the same clips gives the same motion to the bit natively and here.
//!
//! Ownership: the motion becomes the library's last walk (as `plan_walk`'s does), played and
//! exported by `walk_poses` / `walk_amc`.

use crate::{js_err, JsObserver, Library, Walked};
use walkreach::scene::plan::{plan_scene, SceneParams};
use walkreach::scene::{Scene, VERSION};
use wasm_bindgen::prelude::*;

/// Reads the scene file `text` (named `file_name` in errors) as `Scene::read` does and gives
/// it back as this version writes it (`SceneFile` JSON): an older file comes back as the
/// newest version, with what it said and nothing more (a version-1 file has no graph or clips).
/// Throws in words for a file that is not a scene, a newer one, a bad task, or a clip list
/// that does not hold (a hash of the wrong shape, or not its embedded text's, …). The page
/// opens a file with it before it plans or edits it.
#[wasm_bindgen]
pub fn read_scene(file_name: &str, text: &str) -> Result<String, JsError> {
    let mut scene = Scene::read(file_name, text).map_err(js_err)?;
    scene.version = VERSION;
    Ok(scene.to_json())
}

#[wasm_bindgen]
impl Library {
    /// Plans the scene file `text` (named `file_name` in errors) on the built graph with the
    /// default search: its `SceneSummary` as JSON (per task its frames, search numbers,
    /// deviation and reach, and the motion's digest); the motion becomes the last walk. Throws
    /// in words for a file that is not a scene, a newer one, or a task that cannot be done.
    pub fn plan_scene(
        &mut self,
        file_name: &str,
        text: &str,
        progress: Option<js_sys::Function>,
    ) -> Result<String, JsError> {
        let scene = Scene::read(file_name, text).map_err(js_err)?;
        let b = self.built.as_mut().ok_or_else(crate::no_graph)?;
        b.motion_graph()?;
        let mut obs = JsObserver::new(progress.as_ref());
        b.make_search(&mut obs);
        let skeleton = crate::skeleton_in(&self.skeletons, b.skeleton);
        let (an, mg, sg) = b.search_parts();
        let params = SceneParams::at(an.params.fps);
        let plan =
            plan_scene(skeleton, an, mg, &sg.graph, &scene, &params, &mut obs).map_err(js_err)?;
        let text = serde_json::to_string(&plan.summary()).map_err(js_err)?;
        b.walk = Some(Walked {
            motion: plan.motion,
            plants: None,
        });
        Ok(text)
    }
}
