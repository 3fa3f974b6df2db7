//! BVH files in the page: each holds a skeleton and a clip. Files of one skeleton share it (the
//! first file's copy, in its units), so that a graph can join their clips.

use crate::{js_err, Clip, Library};
use walkreach::bvh::{parse_bvh, same_skeleton, Bvh, Units};
use walkreach::fk;
use wasm_bindgen::prelude::*;

/// The first BVH file read for a skeleton: what later files are compared with.
pub(crate) struct BvhSource {
    skeleton: usize,
    first: Bvh,
    units: Units,
}

impl BvhSource {
    pub(crate) fn is_of(&self, skeleton: usize) -> bool {
        self.skeleton == skeleton
    }

    /// `motion` (on this skeleton) as BVH on the first file's hierarchy, in its units.
    pub(crate) fn write(&self, motion: &walkreach::Motion) -> String {
        walkreach::bvh::write_bvh(&self.first, self.units, motion)
    }
}

impl Library {
    /// The BVH source of skeleton `id`, if it was read from BVH.
    pub(crate) fn bvh_source(&self, id: usize) -> Option<&BvhSource> {
        self.bvh_sources.iter().find(|s| s.skeleton == id)
    }
}

#[wasm_bindgen]
impl Library {
    /// Reads a BVH file: its skeleton (an earlier BVH skeleton's when the hierarchy is the same;
    /// in that one's units) and its clip, at its own frame rate. `units`: "cm", "m", "in" or
    /// "cmu", or none to guess from the standing height (a file of an earlier skeleton takes
    /// that skeleton's). Returns `{skeleton, new_skeleton, clip, units, units_reason,
    /// warnings: [string]}`; throws with file and line on a bad file (nothing is added).
    pub fn add_bvh(
        &mut self,
        file_name: &str,
        text: &str,
        units: Option<String>,
    ) -> Result<String, JsError> {
        let given = match units.as_deref() {
            None | Some("") => None,
            Some(u) => Some(Units::parse(u).ok_or_else(|| {
                crate::js_msg(&format!(
                    "{file_name}: '{u}' is not a unit: cm, m, in or cmu"
                ))
            })?),
        };
        let b = parse_bvh(file_name, text).map_err(js_err)?;
        let earlier = self.bvh_sources.iter().find(|s| {
            given.is_none_or(|u| u == s.units) && same_skeleton(&s.first, &b, s.units).is_ok()
        });
        let (skeleton, units, units_reason, new_skeleton) = match earlier {
            Some(s) => (
                s.skeleton,
                s.units,
                format!("{} as {} was read", s.units, s.first.file),
                false,
            ),
            None => {
                let (units, why) = match given {
                    Some(u) => (u, format!("{u} as given")),
                    None => Units::guess(&b),
                };
                b.check_extent(units).map_err(js_err)?;
                self.skeletons.push(Some(b.to_skeleton(units)));
                (self.skeletons.len() - 1, units, why, true)
            }
        };
        if !new_skeleton {
            b.check_extent(units).map_err(js_err)?;
        }
        let import = b.import(units);
        let poses = fk::motion_poses(self.skeleton_at(skeleton), &import.motion);
        self.clips.push(Some(Clip {
            skeleton,
            motion: import.motion,
            poses,
        }));
        if new_skeleton {
            self.bvh_sources.push(BvhSource {
                skeleton,
                first: b,
                units,
            });
        }
        let added = walkreach::info::BvhAdded {
            skeleton,
            new_skeleton,
            clip: self.clips.len() - 1,
            units: units.short_name(),
            units_reason,
            warnings: import.warnings.iter().map(|w| w.to_string()).collect(),
        };
        serde_json::to_string(&added).map_err(js_err)
    }
}
