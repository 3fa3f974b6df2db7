//! walkreach: the system of "Motions Planning for Virtual Character" (Kalouache & Foudil):
//! a motion-graph locomotion planner coordinated with a FABRIK reach planner.
//!
//! Data flows in the order of the modules:
//! files → [`asf`]/[`amc`] (skeleton, clips) → [`fk`] (world poses) → graph → search → IK →
//! motion buffer. This crate is pure Rust and knows nothing of WebAssembly: the binding crate
//! `walkreach-wasm` adapts it for JavaScript, the `walkreach` binary for the shell.

pub mod amc;
pub mod asf;
pub mod bvh;
pub mod error;
pub mod fk;
pub mod footskate;
pub mod graph;
pub mod ik;
pub mod info;
pub mod library;
pub mod limits;
pub mod num;
mod par;
pub mod plan;
pub mod quality;
pub mod reach;
pub mod roles;
pub mod scene;
pub mod skeleton;
pub mod synth;
mod wire;

pub use amc::{parse_amc, write_amc, Motion};
pub use asf::{parse_asf, write_asf};
pub use bvh::{parse_bvh, Bvh, BvhImport, BvhJoint, BvhWarning, Units};
pub use error::{ParseError, ParseErrorKind};
pub use fk::{forward, local_poses, motion_poses, resample, LocalPoses, Poses};
pub use skeleton::Skeleton;
