// Generated from rust-core/src/graph/report.rs by ts-rs: do not edit. To rewrite it:
// WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types

export type GraphJson = { clips: Array<GraphClip>, params: GraphParams, 
/**
 * Clips left out (shorter than the window), and how the build went.
 */
notes: Array<string>, 
/**
 * Why the threshold gives no graph, if it does not.
 */
error: string | null, 
/**
 * Where the threshold was chosen for the one asked: what and why.
 */
threshold_note: string | null, 
/**
 * Frames of all graph clips at the working rate (also when there is no graph).
 */
frames: number, minima: number, overview: GraphOverview, stats?: GraphStats, timings_ms: GraphTimings, };

export type GraphClip = { id: number, name: string, frames: number, };

export type GraphOverview = { size: number, scale: number, };

export type GraphParams = { 
/**
 * Working rate (fps); clips are resampled as `walkreach fk --fps` does.
 */
fps: number, 
/**
 * Window k in frames at the working rate (Kovar: about 1/3 s).
 */
window: number, 
/**
 * Transition threshold, RMS cm.
 */
threshold_cm: number, 
/**
 * One weight per joint (root first, then the skeleton's bones); `None` (null) = all 1.
 */
weights: Array<number> | null, 
/**
 * Within one clip, a transition must jump at least this far (s), or it is trivial.
 */
min_jump_s: number, 
/**
 * Use the brute-force distance (the test oracle).
 */
naive: boolean, };

export type GraphStats = { 
/**
 * Frames of all graph clips at the working rate.
 */
frames: number, clips: number, 
/**
 * Local minima of D (up to 50 cm).
 */
minima: number, 
/**
 * Minima under the threshold.
 */
candidates: number, transitions: number, nodes_before: number, edges_before: number, 
/**
 * In the largest strongly connected component.
 */
nodes_after: number, edges_after: number, transitions_after: number, 
/**
 * Frames of the clips the kept component plays (at the working rate).
 */
frames_after: number, 
/**
 * What pruning removed: dead ends, sinks, the other components.
 */
pruning: PruneCounts, };

export type PruneCounts = { 
/**
 * Strongly connected components (a node alone is one).
 */
components: number, dead_ends: number, 
/**
 * Components that no edge leaves, dead ends excluded, and the nodes in them.
 */
sinks: number, sink_nodes: number, 
/**
 * Nodes in the other components (neither kept nor sinks nor dead ends).
 */
other_nodes: number, 
/**
 * Nodes kept.
 */
kept: number, };

export type GraphTimings = { 
/**
 * Forward kinematics at the working rate.
 */
fk: number, 
/**
 * The distance pass (wall time, split from the minima's in proportion to their work).
 */
distance: number, 
/**
 * Local minima and their floor transforms.
 */
minima: number, 
/**
 * Transitions' corrected transforms (their blended frames are made when played).
 */
blend: number, 
/**
 * The largest strongly connected component.
 */
prune: number, total: number, };

export type DistanceCell = { 
/**
 * Graph clips (as the pair view numbers them) and the window pair: A's frames
 * i … i+k−1 against B's j−k+1 … j.
 */
a: number, b: number, i: number, j: number, k: number, 
/**
 * The RMS distance √(D / W) (cm).
 */
rms_cm: number, 
/**
 * The floor motion applied to B's window: rotation θ (radians) about +Y, then (x0, z0) (m).
 */
theta: number, x0: number, z0: number, terms: DistanceTerms, 
/**
 * Per joint.
 */
weights: Array<number>, joints: number, 
/**
 * The windows' points as captured: k frames × joints × (x, y, z) (m, Y up), A's then B's.
 */
a_points: Array<number>, b_points: Array<number>, };

export type DistanceTerms = { 
/**
 * Σ w·(ya − yb)²: what no floor motion can change.
 */
y: number, 
/**
 * Each window's weighted spread on the floor about its weighted centroid.
 */
sa: number, sb: number, 
/**
 * The cross terms whose angle is θ = atan2(A, B).
 */
big_a: number, big_b: number, 
/**
 * W = k·Σ w.
 */
w: number, d: number, };
