/**
 * The scene as the page edits it, and as a `.walkreach.json` file (docs/scene-format.md,
 * version 2): its tasks, the graph's settings, and the clips the graph was built on with
 * their SHA-256 (the user's own clips embedded, the default library's referenced). The core
 * reads every file (`readScene`: versions, limits, hashes of embedded clips); this module
 * writes them and checks a file's clips against the library the page holds.
 */

import type { SceneClip, SceneFile, SceneGraph, SceneTask } from '../core/types';
import type { ClipEntry, Library, SkeletonEntry } from '../library';
import type { StoredFile } from './store';

export type { SceneClip, SceneFile, SceneGraph, SceneTask };

export const SCENE_FORMAT = 'walkreach scene';
export const SCENE_VERSION = 2;

/** What the page edits: the tasks in order (undo/redo states are these). */
export interface SceneDoc {
  readonly tasks: readonly SceneTask[];
}

export const EMPTY_SCENE: SceneDoc = { tasks: [] };

export type TaskKind = 'walk' | 'reach' | 'stand';

export function taskKind(task: SceneTask): TaskKind {
  if ('walk' in task) return 'walk';
  if ('reach' in task) return 'reach';
  return 'stand';
}

/** Floor points rounded to the millimetre: a scene stores what the user could mean, and its
 *  link stays short. */
export function roundPath(points: readonly (readonly [number, number])[]): [number, number][] {
  const mm = (v: number) => Math.round(v * 1000) / 1000;
  return points.map((p) => [mm(p[0]), mm(p[1])]);
}

export function roundTarget(t: readonly [number, number, number]): [number, number, number] {
  const mm = (v: number) => Math.round(v * 1000) / 1000;
  return [mm(t[0]), mm(t[1]), mm(t[2])];
}

function pathLength(points: readonly (readonly [number, number])[]): number {
  let sum = 0;
  for (let i = 1; i < points.length; i++) sum += Math.hypot(points[i]![0] - points[i - 1]![0], points[i]![1] - points[i - 1]![1]);
  return sum;
}

/** A task in a few words, as its row in the list says it. */
export function describeTask(task: SceneTask): string {
  if ('walk' in task) return `Walk ${pathLength(task.walk.path).toFixed(1)} m (${task.walk.path.length} points)`;
  if ('reach' in task) {
    const [x, y, z] = task.reach.target;
    const hand = task.reach.hand === 'auto' ? 'either hand' : `${task.reach.hand} hand`;
    return `Reach (${x.toFixed(2)}, ${y.toFixed(2)}, ${z.toFixed(2)}) m, ${hand}`;
  }
  return `Stand ${task.stand.seconds.toFixed(1)} s`;
}

/** The file's text: the tasks with the graph's settings and clips (none when no graph). */
export function sceneText(doc: SceneDoc, graph: SceneGraph | null, clips: SceneClip[] | null): string {
  const file: SceneFile = {
    format: SCENE_FORMAT,
    version: SCENE_VERSION,
    tasks: [...doc.tasks],
    ...(graph ? { graph } : {}),
    ...(clips ? { clips } : {}),
  };
  return JSON.stringify(file);
}

/** Whether a link can carry the file: none of its clips is embedded (the user's own clips
 *  are; a link holds the default library's references only). */
export function linkable(file: SceneFile): boolean {
  return (file.clips ?? []).every((c) => c.embedded === undefined);
}

export async function sha256Hex(text: string): Promise<string> {
  const digest = await crypto.subtle.digest('SHA-256', new TextEncoder().encode(text));
  return [...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('');
}

/** The clips of the graph (library entries, in graph order) and their skeletons, as the
 *  file lists them: an ASF before its AMCs; a BVH file is its own skeleton. The user's files
 *  are embedded; the default library's are referenced by name and hash. */
export async function clipList(library: Library, entries: readonly ClipEntry[]): Promise<SceneClip[]> {
  const out: SceneClip[] = [];
  const skeletonNames = new Map<number, string>();
  for (const clip of entries) {
    const skeleton = library.skeleton(clip.skeletonKey);
    if (!skeleton) continue;
    const embed = clip.source === 'user';
    if (skeleton.bvhUnits !== null) {
      out.push({
        name: uniqueName(clip.file.name, out),
        kind: 'bvh',
        sha256: await sha256Hex(clip.file.text),
        units: skeleton.bvhUnits,
        ...(embed ? { embedded: clip.file.text } : {}),
      });
      continue;
    }
    let asf = skeletonNames.get(skeleton.key);
    if (asf === undefined) {
      asf = uniqueName(skeleton.file.name, out);
      skeletonNames.set(skeleton.key, asf);
      out.push({
        name: asf,
        kind: 'asf',
        sha256: await sha256Hex(skeleton.file.text),
        ...(embed ? { embedded: skeleton.file.text } : {}),
      });
    }
    out.push({
      name: uniqueName(clip.file.name, out),
      kind: 'amc',
      sha256: await sha256Hex(clip.file.text),
      fps: clip.fps,
      skeleton: asf,
      ...(embed ? { embedded: clip.file.text } : {}),
    });
  }
  return out;
}

function uniqueName(name: string, taken: readonly SceneClip[]): string {
  let n = name;
  for (let k = 2; taken.some((c) => c.name === n); k++) n = `${name} (${k})`;
  return n;
}

/** What opening a file's clips needs: the embedded files the library lacks (to add first), or
 *  in words why the file cannot be opened on this library (a referenced clip missing or
 *  different). */
export async function clipsToAdd(clips: readonly SceneClip[], library: Library): Promise<StoredFile[] | string> {
  const have = new Map<string, ClipEntry | SkeletonEntry>();
  const hashes = new Set<string>();
  for (const s of library.skeletons) hashes.add(await sha256Hex(s.file.text));
  for (const c of library.clips) {
    hashes.add(await sha256Hex(c.file.text));
    have.set(c.file.name, c);
  }
  const add: StoredFile[] = [];
  for (const clip of clips) {
    if (hashes.has(clip.sha256)) continue;
    if (clip.embedded === undefined) {
      const named = have.get(clip.name);
      const why = named ? `the library's ${clip.name} is a different file` : `the library has no ${clip.name}`;
      return (
        `the scene was made with the clip ${clip.name} (SHA-256 ${clip.sha256.slice(0, 12)}…), which it does not ` +
        `carry, and ${why}: add that file to the library first`
      );
    }
    add.push({
      name: clip.name,
      kind: clip.kind,
      text: clip.embedded,
      fps: clip.fps ?? null,
      units: clip.units ?? null,
      skeleton: clip.skeleton ?? null,
    });
  }
  return add;
}

/** Whether two graph settings build the same graph (an absent option is the core's default,
 *  on both sides). */
export function sameGraph(a: SceneGraph | null, b: SceneGraph | null): boolean {
  if (a === null || b === null) return a === b;
  const same = (x: unknown, y: unknown) => (x ?? null) === (y ?? null);
  const wa = a.options.weights ?? null;
  const wb = b.options.weights ?? null;
  return (
    a.clips.length === b.clips.length &&
    a.clips.every((c, i) => c === b.clips[i]) &&
    same(a.options.fps, b.options.fps) &&
    same(a.options.window, b.options.window) &&
    same(a.options.threshold_cm, b.options.threshold_cm) &&
    same(a.options.auto_threshold, b.options.auto_threshold) &&
    (wa === null || wb === null ? wa === wb : wa.length === wb.length && wa.every((w, i) => w === wb[i]))
  );
}
