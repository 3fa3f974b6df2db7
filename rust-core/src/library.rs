//! The clip library's `manifest.json`: which skeleton, which clips, at what rate.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The skeleton file every clip is recorded on.
    pub skeleton: String,
    pub clips: Vec<ManifestClip>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestClip {
    pub name: String,
    pub file: String,
    pub fps: f64,
    pub frames: usize,
    pub description: String,
}
