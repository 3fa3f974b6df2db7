/**
 * Playback of one clip in real time: a frame cursor that advances at the clip's fps times the
 * chosen speed, looping at the end (or, for a motion with `loop: false` such as a planned walk,
 * stopping on its last frame), and the interpolated joint positions for the cursor.
 */

import { POSE_STRIDE, type Footprint, type PoseBuffer } from './core/types';

/** Anything the player can play: a library clip (`ClipEntry`) or a transition's motion. */
export interface Playable {
  /** The library key of a clip; -1 for motions that are not in the library. */
  key: number;
  name: string;
  poses: PoseBuffer;
  fps: number;
  info: { frames: number; duration: number };
  /** false: play once and stop on the last frame (a walk arrives). Default: loop. */
  loop?: boolean;
  /** Where its feet are planted (drawn on the floor). */
  footprints?: Footprint[];
}

/** Longest step the cursor takes in one update (a background tab or a stall does not jump far). */
const MAX_STEP_S = 0.1;

export class Player {
  clip: Playable | null = null;
  /** Fractional frame index in [0, frames). */
  cursor = 0;
  playing = false;
  speed = 1;
  /** Held while the user drags the scrub slider. */
  holding = false;
  private joints = 0;
  private positions = new Float32Array(0);

  load(clip: Playable, joints: number): void {
    this.clip = clip;
    this.joints = joints;
    this.positions = new Float32Array(joints * 3);
    this.cursor = 0;
  }

  get frames(): number {
    return this.clip?.info.frames ?? 0;
  }

  /** The whole frame shown now. */
  get frame(): number {
    return Math.min(Math.floor(this.cursor), Math.max(0, this.frames - 1));
  }

  seek(frame: number): void {
    const last = Math.max(0, this.frames - 1);
    this.cursor = Math.min(Math.max(0, frame), last);
  }

  /** Moves the cursor on by `dt` seconds of wall time. */
  advance(dt: number): void {
    if (!this.clip || !this.playing || this.holding || this.frames < 2) return;
    const step = Math.min(dt, MAX_STEP_S) * this.clip.fps * this.speed;
    // Loop over [0, frames - 1]: the last frame is shown, then playback wraps to the first.
    const span = this.frames - 1;
    if (this.clip.loop === false) {
      this.cursor = Math.min(this.cursor + step, span);
      if (this.cursor >= span) this.playing = false;
      return;
    }
    this.cursor = (this.cursor + step) % span;
  }

  /** Whether a motion that plays once stands on its last frame. */
  get atEnd(): boolean {
    return !!this.clip && this.clip.loop === false && this.cursor >= this.frames - 1;
  }

  /** Joint positions (joints × 3) at the cursor, interpolated between its two frames. */
  interpolated(): Float32Array {
    const clip = this.clip;
    if (!clip) return this.positions;
    const a = this.frame;
    const b = Math.min(a + 1, this.frames - 1);
    const t = this.cursor - a;
    const poses = clip.poses;
    const stride = this.joints * POSE_STRIDE;
    for (let j = 0; j < this.joints; j++) {
      const ia = a * stride + j * POSE_STRIDE;
      const ib = b * stride + j * POSE_STRIDE;
      for (let k = 0; k < 3; k++) {
        const va = poses[ia + k] ?? 0;
        this.positions[j * 3 + k] = va + ((poses[ib + k] ?? 0) - va) * t;
      }
    }
    return this.positions;
  }

  /** Joint positions (joints × 3) of a whole frame, as plain numbers. */
  framePositions(frame: number): number[] {
    const clip = this.clip;
    if (!clip) return [];
    const out: number[] = [];
    const base = frame * this.joints * POSE_STRIDE;
    for (let j = 0; j < this.joints; j++) {
      const i = base + j * POSE_STRIDE;
      out.push(clip.poses[i] ?? 0, clip.poses[i + 1] ?? 0, clip.poses[i + 2] ?? 0);
    }
    return out;
  }

  /** The root's position in every frame (frames × 3) and its mean height. */
  rootPath(): { path: Float32Array; height: number } {
    const clip = this.clip;
    const path = new Float32Array(this.frames * 3);
    if (!clip) return { path, height: 0.9 };
    let height = 0;
    const stride = this.joints * POSE_STRIDE;
    for (let f = 0; f < this.frames; f++) {
      path[f * 3] = clip.poses[f * stride] ?? 0;
      path[f * 3 + 1] = clip.poses[f * stride + 1] ?? 0;
      path[f * 3 + 2] = clip.poses[f * stride + 2] ?? 0;
      height += path[f * 3 + 1] ?? 0;
    }
    return { path, height: this.frames > 0 ? height / this.frames : 0.9 };
  }
}
