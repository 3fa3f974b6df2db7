/**
 * The page's clip library: every skeleton and clip the user can pick, with the pose buffers
 * the worker sent back and the source texts (kept so that a restarted core can be given the
 * same library again).
 *
 * Skeletons and clips have page keys that never change; the core ids they map to belong to
 * one worker instance and are renewed when the core restarts.
 */

import type { ClipInfo, Footprint, PoseBuffer, RoleJoints, SkeletonInfo } from './core/types';
import type { SkeletonRef, TextFile } from './protocol';
import { MAX_DROP_BYTES, MAX_FILE_BYTES } from './core/generated/limits';

/** Where a clip came from: the built-in library (public/clips/) or files the user added. */
export type ClipSource = 'default' | 'user';

export interface SkeletonEntry {
  key: number;
  coreId: number;
  info: SkeletonInfo;
  /** The ASF, or the first BVH file read for it. */
  file: TextFile;
  /** A BVH skeleton's length unit ("cm", "m", "in", "cmu"); null for an ASF. */
  bvhUnits: string | null;
  /** The joints the user picked for its roles (see roles-panel.ts); absent: none. */
  roles?: RoleJoints;
}

export interface ClipEntry {
  key: number;
  coreId: number;
  /** Unique within the library (a suffix is added to repeated names). */
  name: string;
  info: ClipInfo;
  skeletonKey: number;
  poses: PoseBuffer;
  footprints: Footprint[];
  fps: number;
  source: ClipSource;
  description: string;
  file: TextFile;
}

export class Library {
  readonly skeletons: SkeletonEntry[] = [];
  readonly clips: ClipEntry[] = [];
  private nextKey = 1;

  /** The skeleton an `.amc` dropped on its own is read with: the one added last. */
  get latestSkeleton(): SkeletonEntry | undefined {
    return this.skeletons[this.skeletons.length - 1];
  }

  skeleton(key: number): SkeletonEntry | undefined {
    return this.skeletons.find((s) => s.key === key);
  }

  clip(key: number): ClipEntry | undefined {
    return this.clips.find((c) => c.key === key);
  }

  addSkeleton(entry: Omit<SkeletonEntry, 'key'>): SkeletonEntry {
    const added = { ...entry, key: this.nextKey++ };
    this.skeletons.push(added);
    return added;
  }

  addClip(entry: Omit<ClipEntry, 'key' | 'name'>): ClipEntry {
    const added = { ...entry, key: this.nextKey++, name: this.uniqueName(entry.info.name) };
    this.clips.push(added);
    return added;
  }

  /** Takes a clip out of the library (its skeleton stays: later .amc drops may use it). */
  removeClip(key: number): ClipEntry | undefined {
    const at = this.clips.findIndex((c) => c.key === key);
    if (at < 0) return undefined;
    return this.clips.splice(at, 1)[0];
  }

  private uniqueName(name: string): string {
    const taken = new Set(this.clips.map((c) => c.name));
    if (!taken.has(name)) return name;
    for (let n = 2; ; n++) if (!taken.has(`${name} (${n})`)) return `${name} (${n})`;
  }
}

/** What a set of dropped or picked files turns into: one batch for the core. */
export interface DropPlan {
  skeletons: TextFile[];
  clips: { file: TextFile; skeleton: SkeletonRef }[];
  /** BVH files: a skeleton and a clip each. */
  bvh: TextFile[];
  /** Files that are neither .asf, .amc nor .bvh. */
  ignored: string[];
}

const extension = (name: string): string => name.slice(name.lastIndexOf('.') + 1).toLowerCase();
const stem = (name: string): string => {
  const dot = name.lastIndexOf('.');
  return (dot > 0 ? name.slice(0, dot) : name).toLowerCase();
};

/** `n` bytes in words (as the core says them: "612.0 MiB"). */
function bytes(n: number): string {
  return n >= 1 << 20 ? `${(n / (1 << 20)).toFixed(1)} MiB` : n >= 1 << 10 ? `${(n / 1024).toFixed(1)} KiB` : `${n} bytes`;
}

/**
 * Files past the core's size limit (rust-core/src/limits.rs) are refused before they are read:
 * read whole, a drop of hundreds of megabytes would fill the tab's memory. The refused files'
 * messages, and the files kept.
 */
export function checkSizes<F extends { name: string; size: number }>(files: readonly F[]): { kept: F[]; refused: string[] } {
  const kept: F[] = [];
  const refused: string[] = [];
  let total = 0;
  for (const f of files) {
    if (f.size > MAX_FILE_BYTES) {
      refused.push(`${f.name}: the file is ${bytes(f.size)}; walkreach reads files of at most ${bytes(MAX_FILE_BYTES)}. Nothing of it was read.`);
    } else if (total + f.size > MAX_DROP_BYTES) {
      refused.push(`${f.name}: with the files before it, the drop passes ${bytes(MAX_DROP_BYTES)}, the most walkreach reads at once. Drop it again on its own.`);
    } else {
      kept.push(f);
      total += f.size;
    }
  }
  return { kept, refused };
}

/**
 * Pairs dropped files. Every `.amc` needs a skeleton:
 * - with one `.asf` in the drop, all its `.amc` files use it;
 * - with several, an `.amc` uses the one whose name starts its own (CMU style: 16.asf → 16_15.amc);
 * - with none, the skeleton added most recently (core id `latestSkeletonId`).
 * Returns a message instead when that leaves an `.amc` without a skeleton.
 */
export function planDrop(files: TextFile[], latestSkeletonId: number | undefined): DropPlan | string {
  const skeletons = files.filter((f) => extension(f.name) === 'asf');
  const motions = files.filter((f) => extension(f.name) === 'amc');
  const bvh = files.filter((f) => extension(f.name) === 'bvh');
  const ignored = files.filter((f) => !['asf', 'amc', 'bvh'].includes(extension(f.name))).map((f) => f.name);
  if (skeletons.length === 0 && motions.length === 0 && bvh.length === 0) {
    return `Nothing to add from ${ignored.join(', ') || 'that drop'}: walkreach reads .bvh files, and .asf skeletons with their .amc clips.`;
  }
  const clips: DropPlan['clips'] = [];
  for (const file of motions) {
    if (skeletons.length === 1) {
      clips.push({ file, skeleton: { batch: 0 } });
    } else if (skeletons.length > 1) {
      // The longest matching stem wins ("16_a_03.amc" matches both 16.asf and 16_a.asf).
      let best = -1;
      skeletons.forEach((s, index) => {
        const prefix = stem(s.name);
        const name = stem(file.name);
        const matches = name === prefix || name.startsWith(`${prefix}_`);
        const bestLength = best < 0 ? -1 : stem(skeletons[best]?.name ?? '').length;
        if (matches && prefix.length > bestLength) best = index;
      });
      if (best < 0) {
        return `${file.name}: cannot tell which of the dropped skeletons (${skeletons
          .map((s) => s.name)
          .join(', ')}) it belongs to. Drop it together with just its own .asf file.`;
      }
      clips.push({ file, skeleton: { batch: best } });
    } else if (latestSkeletonId !== undefined) {
      clips.push({ file, skeleton: { id: latestSkeletonId } });
    } else {
      return `${file.name}: an .amc clip needs its skeleton. Drop the matching .asf file with it.`;
    }
  }
  return { skeletons, clips, bvh, ignored };
}
