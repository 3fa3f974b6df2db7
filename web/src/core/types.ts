/**
 * Plain data types of the walkreach core, as they cross the wasm boundary (docs/wasm-api.md).
 * This file has no runtime code, so the page can import it without pulling in the wasm glue.
 */

/** `Library.skeleton_info` parsed. Lengths are in metres. */
export interface SkeletonInfo {
  name: string;
  /** The ASF file it came from. */
  file: string;
  /** Joint names: "root", then the ASF's bones in file order. */
  joints: string[];
  /** Parent joint index of each joint; -1 for the root. Parents come before children. */
  parents: number[];
  /** Length of the bone that ends at each joint, in metres (0 for the root). */
  lengths: number[];
}

/** `Library.clip_info` parsed. */
export interface ClipInfo {
  name: string;
  /** The AMC file it came from. */
  file: string;
  /** The core id of the skeleton it was parsed against. */
  skeleton: number;
  frames: number;
  fps: number;
  /** Seconds. */
  duration: number;
}

/**
 * A clip's poses, `Library.clip_pose_buffer`: frames × joints × 7 floats.
 *
 * For frame `f` and joint `j`, at offset `(f * joints + j) * 7`:
 * world position x, y, z (metres, Y up), then the world rotation quaternion x, y, z, w of the
 * bone that ends at that joint. Joint order as `SkeletonInfo.joints`.
 */
export type PoseBuffer = Float32Array;

/** Floats per joint per frame in a `PoseBuffer`. */
export const POSE_STRIDE = 7;
