/**
 * Floor paths for the locomotion planner, as plain geometry (no three.js): points are [x, z]
 * in metres on the floor (y = 0).
 *
 * A freehand stroke is smoothed with a moving average (over about ±25 cm of arc, ends pinned)
 * and resampled every 15 cm; a clicked polyline keeps its corners and is resampled the same
 * way. What the planner gets is that resampled polyline.
 */

export type FloorPoint = [x: number, z: number];

/** Spacing of the path sent to the planner (m). */
export const SAMPLE_STEP = 0.15;
/** Half-width of the moving average that smooths a freehand stroke (m of arc). */
export const SMOOTH_RADIUS = 0.25;
/** Points closer than this count as one (m). */
export const SAME_POINT = 0.02;

export function distance(a: FloorPoint, b: FloorPoint): number {
  return Math.hypot(a[0] - b[0], a[1] - b[1]);
}

/** Arc length of a polyline. */
export function pathLength(points: readonly FloorPoint[]): number {
  let s = 0;
  for (let i = 1; i < points.length; i++) s += distance(points[i - 1]!, points[i]!);
  return s;
}

/** Consecutive points closer than `eps` merged into the first of them. */
export function dedupe(points: readonly FloorPoint[], eps = SAME_POINT): FloorPoint[] {
  const out: FloorPoint[] = [];
  for (const p of points) {
    const last = out.at(-1);
    if (!last || distance(last, p) > eps) out.push([p[0], p[1]]);
  }
  return out;
}

/** How many distinct points the path has (the planner needs two). */
export function distinctPoints(points: readonly FloorPoint[]): number {
  return dedupe(points, 1e-6).length;
}

/**
 * The polyline resampled every `step` metres of arc, from its first point; its last point is
 * kept exactly (the final gap is between 0 and `step`, or merged if under a third of it).
 */
export function resample(points: readonly FloorPoint[], step = SAMPLE_STEP): FloorPoint[] {
  const pts = dedupe(points, 1e-9);
  if (pts.length < 2) return pts.map((p) => [p[0], p[1]]);
  const out: FloorPoint[] = [[pts[0]![0], pts[0]![1]]];
  let next = step; // arc length of the next sample
  let walked = 0; // arc length at the start of the current segment
  for (let i = 1; i < pts.length; i++) {
    const a = pts[i - 1]!;
    const b = pts[i]!;
    const len = distance(a, b);
    while (next <= walked + len) {
      const t = (next - walked) / len;
      out.push([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]);
      next += step;
    }
    walked += len;
  }
  const end = pts.at(-1)!;
  const last = out.at(-1)!;
  if (out.length > 1 && distance(last, end) < step / 3) out[out.length - 1] = [end[0], end[1]];
  else if (distance(last, end) > 1e-9) out.push([end[0], end[1]]);
  return out;
}

/**
 * A moving average over ±`radius` metres of arc (on a 5 cm resampling of the stroke). The
 * window shrinks symmetrically near the ends, so both end points stay where they were drawn.
 */
export function smooth(points: readonly FloorPoint[], radius = SMOOTH_RADIUS): FloorPoint[] {
  const fine = 0.05;
  const pts = resample(points, fine);
  const k = Math.max(0, Math.round(radius / fine));
  const n = pts.length;
  if (n < 3 || k === 0) return pts;
  // Prefix sums make each window O(1).
  const sx = new Float64Array(n + 1);
  const sz = new Float64Array(n + 1);
  for (let i = 0; i < n; i++) {
    sx[i + 1] = sx[i]! + pts[i]![0];
    sz[i + 1] = sz[i]! + pts[i]![1];
  }
  return pts.map((_, i) => {
    const w = Math.min(k, i, n - 1 - i);
    const count = 2 * w + 1;
    return [(sx[i + w + 1]! - sx[i - w]!) / count, (sz[i + w + 1]! - sz[i - w]!) / count];
  });
}

/** A freehand stroke as the planner gets it: smoothed, then resampled every 15 cm. */
export function strokeToPath(raw: readonly FloorPoint[]): FloorPoint[] {
  if (distinctPoints(raw) < 2) return dedupe(raw);
  return resample(smooth(raw));
}

/** A clicked polyline as the planner gets it: its corners kept, resampled every 15 cm. */
export function polylineToPath(vertices: readonly FloorPoint[]): FloorPoint[] {
  if (distinctPoints(vertices) < 2) return dedupe(vertices);
  return resample(vertices);
}

/**
 * Moves point `index` by (dx, dz) and its neighbours less, with a Gaussian falloff over the arc
 * length between them (σ = `sigma` m): how a freehand path is edited by dragging a point.
 */
export function softMove(
  points: readonly FloorPoint[],
  index: number,
  dx: number,
  dz: number,
  sigma: number,
): FloorPoint[] {
  const arc = new Float64Array(points.length);
  for (let i = 1; i < points.length; i++) arc[i] = arc[i - 1]! + distance(points[i - 1]!, points[i]!);
  const s0 = arc[index] ?? 0;
  return points.map((p, i) => {
    const d = (arc[i]! - s0) / sigma;
    const w = Math.exp(-0.5 * d * d);
    return [p[0] + dx * w, p[1] + dz * w];
  });
}

/** The unit direction of the path's first segment (where the walk starts facing). */
export function startDirection(points: readonly FloorPoint[]): FloorPoint | null {
  const pts = dedupe(points, 1e-9);
  if (pts.length < 2) return null;
  const [a, b] = [pts[0]!, pts[1]!];
  const len = distance(a, b);
  return [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
}

/** Axis-aligned bounds of some point sets, or null when they hold no point. */
export function bounds(
  ...sets: readonly (readonly FloorPoint[])[]
): { minX: number; maxX: number; minZ: number; maxZ: number } | null {
  let b: { minX: number; maxX: number; minZ: number; maxZ: number } | null = null;
  for (const set of sets) {
    for (const [x, z] of set) {
      if (!b) b = { minX: x, maxX: x, minZ: z, maxZ: z };
      else {
        b.minX = Math.min(b.minX, x);
        b.maxX = Math.max(b.maxX, x);
        b.minZ = Math.min(b.minZ, z);
        b.maxZ = Math.max(b.maxZ, z);
      }
    }
  }
  return b;
}

/**
 * The share of a clip's time its root stands (nearly) still: floor speed under `speed` m/s,
 * measured over `window` s. `poses`: a pose buffer (frames × joints × 7) at `fps`.
 */
export function standingShare(poses: Float32Array, joints: number, fps: number, speed = 0.3, window = 0.5): number {
  const stride = joints * 7;
  const frames = Math.floor(poses.length / stride);
  const step = Math.max(1, Math.round(window * fps));
  if (frames <= step) return 0;
  let still = 0;
  for (let f = 0; f + step < frames; f++) {
    const a = f * stride;
    const b = (f + step) * stride;
    const d = Math.hypot((poses[b] ?? 0) - (poses[a] ?? 0), (poses[b + 2] ?? 0) - (poses[a + 2] ?? 0));
    if (d / window < speed) still += 1;
  }
  return still / (frames - step);
}
