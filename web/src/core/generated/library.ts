// Generated from rust-core/src/info.rs by ts-rs: do not edit. To rewrite it:
// WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types

export type SkeletonInfo = { name: string, 
/**
 * The file it came from.
 */
file: string, 
/**
 * Joint names: "root", then the bones in file order (BVH: the root, then every joint and
 * End Site).
 */
joints: Array<string>, 
/**
 * Parent joint index of each joint; -1 for the root. Parents come before children.
 */
parents: Array<number>, 
/**
 * Length of the bone that ends at each joint, in metres (0 for the root).
 */
lengths: Array<number>, };

export type ClipInfo = { name: string, 
/**
 * The file it came from.
 */
file: string, 
/**
 * The library id of the skeleton it was read on.
 */
skeleton: number, frames: number, fps: number, 
/**
 * Seconds.
 */
duration: number, };

export type Census = { skeletons: number, clips: number, 
/**
 * The bytes the core's allocator holds now, where it counts them (the page's WebAssembly
 * core does; null natively).
 */
heap_bytes: number | null, };

export type TransitionInfo = { fps: number, frames: number, 
/**
 * First blended frame of the buffer; frames before it are the source clip.
 */
blend_start: number, 
/**
 * One past the last blended frame; frames from it on are the target clip.
 */
blend_end: number, 
/**
 * α at each blended frame: the source clip's weight (the target's is 1 − α), Kovar's
 * 2t³ − 3t² + 1 at t = (p + 1)/k (docs/algorithms.md §5).
 */
alpha: Array<number>, rms_cm: number, from: number, to: number, i: number, j: number, 
/**
 * The floor alignment the distance stage found for the transition's window pair (θ
 * radians about +Y, then x0, z0 in metres), applied to the target clip.
 */
theta: number, x0: number, z0: number, };

export type BvhReply = { skeleton: number, 
/**
 * The skeleton was made for this file (else an earlier file's was reused).
 */
new_skeleton: boolean, clip: number, 
/**
 * `cm`, `m`, `in` or `cmu`, and why (given, or the guess's reasoning).
 */
units: string, units_reason: string, 
/**
 * What the conversion approximated, in words.
 */
warnings: Array<string>, };

export type GraphParamsIn = { 
/**
 * Working rate in fps: clips are resampled to it before anything else.
 */
fps?: number, 
/**
 * Window k in frames at the working rate (default: a third of a second, Kovar's).
 */
window?: number, 
/**
 * Transition threshold, RMS cm.
 */
threshold_cm?: number, 
/**
 * One weight per joint, in `SkeletonInfo.joints` order (root first); null = all 1.
 */
weights?: Array<number> | null, 
/**
 * Where `threshold_cm` keeps under a fifth of the frames, build at the smallest threshold
 * that keeps half instead (`GraphJson.threshold_note` says so).
 */
auto_threshold?: boolean, };

export type Footprint = { left: boolean, 
/**
 * The frames it stands: [start, end).
 */
frames: { start: number, end: number }, heel: [number, number], toe: [number, number], };

export type RoleJoints = { 
/**
 * The wrist point (the forearm's end) of each arm.
 */
left_wrist: number | null, right_wrist: number | null, 
/**
 * The ankle (the shank's end) of each leg.
 */
left_ankle: number | null, right_ankle: number | null, 
/**
 * The head's top: the end of the last bone that turns the head.
 */
head_top: number | null, };

export type RolesReport = { picked: RoleJoints, 
/**
 * Thigh, shank, foot, toes.
 */
left_leg: RoleFound, right_leg: RoleFound, 
/**
 * Three spine bones, clavicle, upper arm, forearm, then the wrist and hand bones.
 */
left_arm: RoleFound, right_arm: RoleFound, 
/**
 * The bones that turn the head.
 */
head: RoleFound, };

export type RoleFound = { joints: Array<number>, key: number | null, error: string | null, };
