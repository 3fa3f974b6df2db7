/**
 * The walkreach clip page: loads the default clip library, lets the user add ASF/AMC files, and
 * plays the chosen clip on a mannequin.
 *
 * Data flow: files (fetched or dropped) → CoreClient → worker (wasm core: parse + forward
 * kinematics) → pose buffers → Library → Player (cursor, interpolation) → Viewer (three.js).
 *
 * Every change to the library goes through one queue, so batches, graph builds, and the re-adding
 * of the library after a core crash, happen one at a time and in order.
 *
 * The motion-graph inspector (inspector/) sits beside the 3D view; a transition clicked there
 * plays here, with the blend marked (overlay strip, "blending" badge, the mannequin tinted).
 *
 * The locomotion planner (walk/) takes the 3D view over while it is open ("Locomotion planner"
 * in the top bar): the user draws a path on the floor, the worker plans a walk on the
 * inspector's graph, and the character walks it once, beside the path. The follow camera
 * (follow-camera.ts, the "Follow camera" switch) watches the walk: every playback in Move view,
 * and in the drawing tools one the user asks for (Play, the Walk and "Walk and reach" buttons);
 * a walk that plays by itself after an edit of the path leaves the view where the user draws.
 *
 * The scene editor (scene/) sits in the planner's panel: tasks in order, planned as one motion,
 * shown with a timeline under the player. What the user dropped and the scene are kept in the
 * browser (scene/store.ts) and come back on reload; a link's scene (#scene=…) opens on load.
 */

import './style.css';
import { CoreClient, CrashError, ParseError, type BatchResult } from './core-client';
import { Inspector, type TransitionPlayback } from './inspector/inspector';
import { checkSizes, Library, planDrop, type ClipEntry, type ClipSource, type SkeletonEntry } from './library';
import { Player, type Playable } from './player';
import type { BvhAdded } from './core/types';
import type { AddedClip, ClipRequest, TextFile } from './protocol';
import { FOLLOW_HEIGHT, FOLLOW_RESUME_S, FOLLOW_SETTLE_S, type FollowMotion } from './follow-camera';
import { RolesPanel } from './roles-panel';
import { expose } from './testing';
import { TransitionOverlay } from './transition-overlay';
import { Viewer, type ClipViewOptions } from './viewer';
import { ReachTool } from './reach/reach-tool';
import { WalkTool, type WalkPlayback } from './walk/walk-tool';
import { SearchView } from './walk/search-view';
import { CellView } from './inspector/cell-view';
import { Tour } from './tour';
import { SceneTool } from './scene/scene-tool';
import { PageStore, type StoredFile } from './scene/store';
import type { SceneGraph } from './scene/scene-file';
import { byId, messageOf } from './util';

/** A crashed core is restarted this many times at most; after that the page asks for a reload. */
const MAX_RESTARTS = 3;
const DEFAULT_FPS = 120;
/** The mannequin's tint during a transition's blended frames. */
const BLEND_TINT = 0xf2a33a;
/** Windows at least this wide open with the inspector shown. */
const INSPECTOR_MIN_WIDTH = 1100;


const ui = {
  coreVersion: byId<HTMLSpanElement>('core-version'),
  errorPanel: byId<HTMLElement>('error-panel'),
  errorList: byId<HTMLUListElement>('error-list'),
  errorDismiss: byId<HTMLButtonElement>('error-dismiss'),
  clipList: byId<HTMLUListElement>('clip-list'),
  clipCount: byId<HTMLSpanElement>('clip-count'),
  fileInput: byId<HTMLInputElement>('file-input'),
  fpsInput: byId<HTMLInputElement>('fps-input'),
  bvhUnits: byId<HTMLSelectElement>('bvh-units'),
  status: byId<HTMLElement>('status'),
  statusText: byId<HTMLSpanElement>('status-text'),
  crashBanner: byId<HTMLDivElement>('crash-banner'),
  viewport: byId<HTMLDivElement>('viewport'),
  clipTitle: byId<HTMLDivElement>('clip-title'),
  dropOverlay: byId<HTMLDivElement>('drop-overlay'),
  play: byId<HTMLButtonElement>('play'),
  scrub: byId<HTMLInputElement>('scrub'),
  readout: byId<HTMLOutputElement>('frame-readout'),
  speed: byId<HTMLSelectElement>('speed'),
  footprints: byId<HTMLInputElement>('footprints'),
  follow: byId<HTMLInputElement>('follow-camera'),
  walkBar: byId<HTMLDivElement>('walk-bar'),
  walkLegend: byId<HTMLDivElement>('walk-legend'),
  app: document.querySelector<HTMLElement>('.app') ?? document.body,
  inspector: byId<HTMLElement>('inspector'),
  inspectorToggle: byId<HTMLButtonElement>('inspector-toggle'),
  walkToggle: byId<HTMLButtonElement>('walk-toggle'),
};

// Under automation (Playwright sets navigator.webdriver) the page renders through SwiftShader:
// skip MSAA there, it costs the most.
const viewer = new Viewer(ui.viewport, { antialias: !navigator.webdriver });
viewer.setOverlays([ui.walkBar], [ui.walkLegend]);
const library = new Library();
const player = new Player();
const errors: string[] = [];
let crashMessage: string | null = null;
let defaultsSettled = false;
let restarting = false;
let coreDown = false;
let restarts = 0;
/** The transition playing in the 3D view, if one is. */
let transition: { playback: TransitionPlayback; playable: Playable } | null = null;
/** The planned walk shown, if the player shows one (the follow camera watches it). */
let shownWalk: Playable | null = null;
/** The user asked for the next walk with a button of the panel (Walk, "Walk and reach"): the
 *  follow camera watches it even in a drawing tool (the user is not drawing then). A press on
 *  the view (drawing, editing) takes that back. */
let walkAsked = false;
const overlay = new TransitionOverlay(ui.viewport);

// ---------------------------------------------------------------------------------------------
// Status, errors, crash

function setStatus(text: string, busy = false): void {
  ui.statusText.textContent = text;
  ui.status.classList.toggle('busy', busy);
}

function showError(message: string): void {
  errors.push(message);
  const item = document.createElement('li');
  item.textContent = message;
  ui.errorList.append(item);
  ui.errorPanel.hidden = false;
}

function clearErrorPanel(): void {
  ui.errorList.replaceChildren();
  ui.errorPanel.hidden = true;
}
ui.errorDismiss.addEventListener('click', clearErrorPanel);

function showCrash(message: string, followUp: string, dismissable = false): void {
  const title = document.createElement('strong');
  title.textContent = `The core crashed: ${message}`;
  const detail = document.createElement('small');
  detail.textContent = followUp;
  const text = document.createElement('div');
  text.append(title, detail);
  ui.crashBanner.replaceChildren(text);
  if (dismissable) {
    const close = document.createElement('button');
    close.type = 'button';
    close.className = 'banner-close';
    close.textContent = 'Dismiss';
    close.addEventListener('click', () => (ui.crashBanner.hidden = true));
    ui.crashBanner.append(close);
  }
  ui.crashBanner.hidden = false;
}

// ---------------------------------------------------------------------------------------------
// The core

let queue: Promise<void> = Promise.resolve();
/** Runs `op` after every operation queued before it. */
function enqueue(op: () => Promise<void>): void {
  queue = queue.then(op).catch((thrown: unknown) => {
    showError(`Unexpected problem: ${thrown instanceof Error ? thrown.message : String(thrown)}`);
  });
}

const client = new CoreClient({
  onReady(version) {
    ui.coreVersion.textContent = `core ${version}`;
  },
  onProgress({ done, total, file }) {
    setStatus(`Parsing ${file} (${done + 1} of ${total})…`, true);
  },
  onCrash(message) {
    const wasRunning = client.hasStarted;
    crashMessage = message;
    if (wasRunning && restarts < MAX_RESTARTS) {
      restarts += 1;
      restarting = true;
      showCrash(message, 'Your view is kept. Restarting the core and re-adding the library…');
      setStatus('Restarting the core…', true);
      enqueue(restartCore);
    } else {
      coreDown = true;
      showCrash(message, 'Your view is kept, but new files cannot be read. Reload the page to start the core again.');
      setStatus('The core is not running.');
    }
  },
});

/** Starts a fresh worker and gives it the whole library again, one skeleton at a time. */
async function restartCore(): Promise<void> {
  client.restart();
  try {
    for (const skeleton of library.skeletons) {
      const clips = library.clips.filter((c) => c.skeletonKey === skeleton.key);
      if (skeleton.bvhUnits !== null) {
        // Each BVH clip again, in the skeleton's units: the first makes the skeleton.
        const result = await client.add([], [], undefined, clips.map((c) => ({ file: c.file, units: skeleton.bvhUnits })));
        skeleton.coreId = result.bvh[0]?.skeleton.id ?? -1;
        clips.forEach((c, i) => (c.coreId = result.bvh[i]?.clip.id ?? -1));
        continue;
      }
      const result = await client.add(
        [skeleton.file],
        clips.map((c) => ({ file: c.file, skeleton: { batch: 0 }, fps: c.fps })),
      );
      skeleton.coreId = result.skeletons[0]?.id ?? -1;
      clips.forEach((c, i) => (c.coreId = result.clips[i]?.id ?? -1));
    }
  } catch (thrown) {
    if (thrown instanceof CrashError) return; // onCrash has taken over again
    showError(`After the restart, the library could not be re-added: ${messageOf(thrown)}`);
  }
  try {
    await rolesPanel.coreRestarted();
  } catch (thrown) {
    if (thrown instanceof CrashError) return;
    showError(`After the restart, the skeletons' roles could not be set again: ${messageOf(thrown)}`);
  }
  restarting = false;
  showCrash(crashMessage ?? 'unknown', 'The core was restarted and the library re-added; your view was kept.', true);
  setStatus(`Core restarted; ${library.clips.length} clips ready.`);
  inspector.coreRestarted();
  walkTool.coreRestarted();
  searchView.reset();
}


/**
 * Adds a parsed batch to the library. `requests` and `skeletonFiles` are what was sent, in order;
 * `result` holds the core's answers in the same order.
 */
function commit(
  skeletonFiles: TextFile[],
  requests: ClipRequest[],
  result: BatchResult,
  source: ClipSource,
  descriptions: string[] = [],
  bvhFiles: TextFile[] = [],
): ClipEntry[] {
  const skeletons: SkeletonEntry[] = result.skeletons.map((s, i) =>
    library.addSkeleton({ coreId: s.id, info: s.info, file: skeletonFiles[i]!, bvhUnits: null }),
  );
  /** A clip the core read, as a library entry on `skeleton`. */
  const add = (clip: AddedClip, skeleton: SkeletonEntry, fps: number, file: TextFile, description = '') =>
    library.addClip({
      coreId: clip.id,
      info: clip.info,
      skeletonKey: skeleton.key,
      poses: clip.poses,
      footprints: clip.footprints,
      fps,
      source,
      description,
      file,
    });
  const clips = result.clips.map((clip, i) => {
    const request = requests[i]!;
    const ref = request.skeleton;
    const skeleton =
      'batch' in ref ? skeletons[ref.batch] : library.skeletons.find((s) => s.coreId === ref.id);
    if (!skeleton) throw new Error(`${request.file.name}: its skeleton went missing`);
    return add(clip, skeleton, request.fps, request.file, descriptions[i]);
  });
  // A BVH file brings its skeleton (or one read before) and its clip, at its own rate.
  result.bvh.forEach((b, i) => {
    const file = bvhFiles[i]!;
    const skeleton =
      library.skeletons.find((s) => s.coreId === b.skeleton.id) ??
      library.addSkeleton({ coreId: b.skeleton.id, info: b.skeleton.info, file, bvhUnits: b.units });
    clips.push(add(b.clip, skeleton, b.clip.info.fps, file));
  });
  renderList();
  inspector.libraryChanged();
  return clips;
}

// ---------------------------------------------------------------------------------------------
// The default library (public/clips/)

interface Manifest {
  skeleton: string;
  clips: { name: string; file: string; fps: number; frames?: number; description?: string }[];
}

function checkManifest(value: unknown): Manifest {
  const m = value as Partial<Manifest> | null;
  if (!m || typeof m.skeleton !== 'string' || !Array.isArray(m.clips)) {
    throw new Error('clips/manifest.json: expected {"skeleton": "….asf", "clips": [...]}');
  }
  m.clips.forEach((c, i) => {
    if (typeof c?.file !== 'string' || typeof c.fps !== 'number' || !(c.fps > 0)) {
      throw new Error(`clips/manifest.json: clip ${i + 1} needs a "file" and a positive "fps"`);
    }
  });
  return m as Manifest;
}

async function fetchText(path: string): Promise<TextFile> {
  const response = await fetch(new URL(path, document.baseURI));
  if (!response.ok) throw new Error(`${path}: HTTP ${response.status} ${response.statusText}`.trim());
  return { name: path.slice(path.lastIndexOf('/') + 1), text: await response.text() };
}

async function loadDefaults(): Promise<void> {
  setStatus('Fetching the default library…', true);
  try {
    const manifestFile = await fetchText('clips/manifest.json');
    const manifest = checkManifest(JSON.parse(manifestFile.text));
    const [skeleton, ...clipFiles] = await Promise.all([
      fetchText(`clips/${manifest.skeleton}`),
      ...manifest.clips.map((c) => fetchText(`clips/${c.file}`)),
    ]);
    const requests: ClipRequest[] = clipFiles.map((file, i) => ({
      file,
      skeleton: { batch: 0 },
      fps: manifest.clips[i]!.fps,
    }));
    const result = await client.add([skeleton!], requests);
    const added = commit([skeleton!], requests, result, 'default', manifest.clips.map((c) => c.description ?? ''));
    setStatus(`Loaded ${added.length} default clips.`);
    // Start on a walk if there is one: it shows more than standing still.
    const first = added.find((c) => /walk/i.test(c.name)) ?? added[0];
    if (first) select(first, true);
    inspector.clipsAdded(added);
  } catch (thrown) {
    if (thrown instanceof CrashError) return;
    const prefix = thrown instanceof ParseError ? 'The default library has a bad file: ' : 'Could not load the default library: ';
    showError(prefix + messageOf(thrown));
    setStatus('The default library is not available.');
  } finally {
    defaultsSettled = true;
  }
}

// ---------------------------------------------------------------------------------------------
// Files from the user

async function addFiles(dropped: File[]): Promise<void> {
  if (dropped.length === 0) return;
  clearErrorPanel();
  if (coreDown) {
    showError('The core is not running: reload the page to read files again.');
    return;
  }
  const { kept: files, refused } = checkSizes(dropped);
  refused.forEach(showError);
  if (files.length === 0) {
    setStatus('Nothing added.');
    return;
  }
  setStatus(`Reading ${files.length === 1 ? files[0]!.name : `${files.length} files`}…`, true);
  const texts = await Promise.all(files.map(async (f) => ({ name: f.name, text: await f.text() })));
  const plan = planDrop(texts, library.latestSkeleton?.coreId);
  if (typeof plan === 'string') {
    showError(plan);
    setStatus('Nothing added.');
    return;
  }
  const fps = Number(ui.fpsInput.value);
  const clipFps = Number.isFinite(fps) && fps > 0 ? fps : DEFAULT_FPS;
  const requests: ClipRequest[] = plan.clips.map((c) => ({ ...c, fps: clipFps }));
  try {
    const units = ui.bvhUnits.value === '' ? null : ui.bvhUnits.value;
    const result = await client.add(
      plan.skeletons,
      requests,
      undefined,
      plan.bvh.map((file) => ({ file, units })),
    );
    const added = commit(plan.skeletons, requests, result, 'user', [], plan.bvh);
    void store.saveFiles(userFiles());
    const ignored = plan.ignored.length > 0 ? ` Ignored ${plan.ignored.join(', ')} (not .asf, .amc or .bvh).` : '';
    const bvhNote = bvhSummary(result.bvh);
    const what =
      added.length > 0
        ? `Added ${added.length} clip${added.length === 1 ? '' : 's'}.`
        : `Added skeleton ${plan.skeletons.map((s) => s.name).join(', ')}; drop its .amc clips next.`;
    setStatus(what + bvhNote + ignored);
    const first = added[0];
    if (first) select(first, true);
    inspector.clipsAdded(added);
  } catch (thrown) {
    if (thrown instanceof CrashError) return;
    showError(messageOf(thrown));
    setStatus('Nothing added: see the error above.');
  }
}

/** What the status line says of the BVH files of a drop: the length units and why (guessed,
 *  given, or those of the skeleton read before), and what the conversion approximated. */
function bvhSummary(added: BvhAdded[]): string {
  const units = [...new Set(added.map((b) => b.unitsReason))];
  const warnings = added.flatMap((b) => b.warnings);
  const parts = units.map((u) => ` BVH lengths in ${u}.`);
  if (warnings.length > 0) {
    parts.push(` ${warnings[0]}${warnings.length > 1 ? ` (and ${warnings.length - 1} more)` : ''}.`);
  }
  return parts.join('');
}

ui.fileInput.addEventListener('change', () => {
  const files = Array.from(ui.fileInput.files ?? []);
  ui.fileInput.value = ''; // picking the same files again fires `change` again
  enqueue(() => addFiles(files));
});

let dragDepth = 0;
const carriesFiles = (event: DragEvent): boolean => event.dataTransfer?.types.includes('Files') ?? false;
document.addEventListener('dragenter', (event) => {
  if (!carriesFiles(event)) return;
  event.preventDefault();
  dragDepth += 1;
  ui.dropOverlay.hidden = false;
});
document.addEventListener('dragover', (event) => {
  if (!carriesFiles(event)) return;
  event.preventDefault();
  if (event.dataTransfer) event.dataTransfer.dropEffect = 'copy';
});
document.addEventListener('dragleave', () => {
  dragDepth = Math.max(0, dragDepth - 1);
  if (dragDepth === 0) ui.dropOverlay.hidden = true;
});
document.addEventListener('drop', (event) => {
  event.preventDefault();
  dragDepth = 0;
  ui.dropOverlay.hidden = true;
  const files = Array.from(event.dataTransfer?.files ?? []);
  enqueue(() => addFiles(files));
});

// ---------------------------------------------------------------------------------------------
// What the browser keeps: the user's files and the scene

const store = new PageStore((message) => setStatus(message));

/** The user's files in the library, as the store keeps them: each ASF before its AMCs. */
function userFiles(): StoredFile[] {
  const out: StoredFile[] = [];
  for (const skeleton of library.skeletons) {
    const clips = library.clips.filter((c) => c.skeletonKey === skeleton.key && c.source === 'user');
    if (clips.length === 0) continue;
    if (skeleton.bvhUnits !== null) {
      const roles = skeleton.roles ? { roles: skeleton.roles } : {};
      for (const c of clips) out.push({ name: c.file.name, kind: 'bvh', text: c.file.text, fps: null, units: skeleton.bvhUnits, skeleton: null, ...roles });
      continue;
    }
    const roles = skeleton.roles ? { roles: skeleton.roles } : {};
    out.push({ name: skeleton.file.name, kind: 'asf', text: skeleton.file.text, fps: null, units: null, skeleton: null, ...roles });
    for (const c of clips) {
      out.push({ name: c.file.name, kind: 'amc', text: c.file.text, fps: c.fps, units: null, skeleton: skeleton.file.name });
    }
  }
  return out;
}

/** Reads stored (or a scene's) files into the library as the user's: each ASF with its AMCs
 *  at their rates, each BVH file in its units. Throws the core's words; runs on the queue. */
async function addStoredFiles(files: readonly StoredFile[]): Promise<void> {
  const added: ClipEntry[] = [];
  for (const asf of files.filter((f) => f.kind === 'asf')) {
    const skeleton = { name: asf.name, text: asf.text };
    const requests: ClipRequest[] = files
      .filter((f) => f.kind === 'amc' && f.skeleton === asf.name)
      .map((f) => ({ file: { name: f.name, text: f.text }, skeleton: { batch: 0 }, fps: f.fps ?? DEFAULT_FPS }));
    const result = await client.add([skeleton], requests);
    added.push(...commit([skeleton], requests, result, 'user'));
    await pickRoles(result.skeletons[0]?.id, asf);
  }
  const bvh = files.filter((f) => f.kind === 'bvh');
  for (const f of bvh) {
    const file = { name: f.name, text: f.text };
    const result = await client.add([], [], undefined, [{ file, units: f.units }]);
    added.push(...commit([], [], result, 'user', [], [file]));
    if (result.bvh[0]?.skeleton.isNew) await pickRoles(result.bvh[0].skeleton.id, f);
  }
  if (added.length > 0) inspector.clipsAdded(added);
  void store.saveFiles(userFiles());
}

/** Gives the core a stored skeleton's roles picked by hand (before its graph is built). */
async function pickRoles(coreId: number | undefined, stored: StoredFile): Promise<void> {
  const entry = library.skeletons.find((s) => s.coreId === coreId);
  if (!entry || !stored.roles) return;
  const report = await client.roles(entry.coreId, stored.roles);
  entry.roles = report.picked;
}

/** Runs `op` on the queue and resolves (or rejects) with it. */
function onQueue<T>(op: () => Promise<T>): Promise<T> {
  return new Promise<T>((resolve, reject) => enqueue(() => op().then(resolve, reject)));
}

let restored = false;

/** After the default library: the user's files the browser kept, then (once the graph builds
 *  queued by then are done) the scene it kept, then a link's scene. */
async function restoreSaved(): Promise<void> {
  const files = await store.loadFiles();
  if (files.length > 0) {
    try {
      await addStoredFiles(files);
      setStatus(`Restored ${files.length} file${files.length === 1 ? '' : 's'} you added before.`);
    } catch (thrown) {
      if (thrown instanceof CrashError) return;
      showError(`The files kept from before could not be read again: ${messageOf(thrown)}`);
    }
  }
  void restoreScene();
}

async function restoreScene(): Promise<void> {
  try {
    const text = await store.loadScene();
    if (text !== null) await sceneTool.restoreText(text);
    sceneTool.restored();
    await openLinkedScene();
  } finally {
    sceneTool.restored();
    restored = true;
  }
  // A link pasted into this tab's address bar changes only the fragment: open it too.
  window.addEventListener('hashchange', () => void openLinkedScene());
}

/** Opens the scene the address's fragment carries (#scene=…), if it does, and takes it off the
 *  address: a reload then shows the scene as edited since, not the link's again. */
async function openLinkedScene(): Promise<void> {
  if (!/(^#|&)scene=/.test(window.location.hash)) return;
  const fragment = window.location.hash;
  window.history.replaceState(null, '', window.location.pathname + window.location.search);
  setWalkOpen(true);
  await sceneTool.openFragment(fragment);
}

/** Builds the graph a scene file records. */
function sceneGraphBuild(graph: SceneGraph): Promise<unknown> {
  const o = graph.options;
  return inspector.build({
    clips: graph.clips,
    ...(o.fps !== undefined ? { fps: o.fps } : {}),
    ...(o.window !== undefined ? { window: o.window } : {}),
    ...(o.threshold_cm !== undefined ? { thresholdCm: o.threshold_cm } : {}),
    ...(o.weights ? { weights: o.weights } : {}),
  });
}

/** "Start fresh": forgets what the browser keeps and takes the user's clips out. */
async function startFresh(): Promise<void> {
  await store.clear();
  const users = library.clips.filter((c) => c.source === 'user');
  if (users.length === 0) return;
  await onQueue(async () => {
    for (const c of users) await removeClip(c);
  });
  await store.clear();
}

// ---------------------------------------------------------------------------------------------
// Library list and playback

function formatSeconds(seconds: number): string {
  return `${seconds.toFixed(2)} s`;
}

function renderList(): void {
  ui.clipCount.textContent = library.clips.length > 0 ? String(library.clips.length) : '';
  if (library.clips.length === 0) {
    const empty = document.createElement('li');
    empty.className = 'empty';
    empty.textContent = 'No clips yet.';
    ui.clipList.replaceChildren(empty);
    return;
  }
  ui.clipList.replaceChildren(
    ...library.clips.map((clip) => {
      const item = document.createElement('li');
      const button = document.createElement('button');
      button.type = 'button';
      button.className = 'clip';
      button.dataset['key'] = String(clip.key);
      button.setAttribute('aria-current', String(player.clip?.key === clip.key));
      const skeleton = library.skeleton(clip.skeletonKey);

      const name = document.createElement('span');
      name.className = 'clip-name';
      name.textContent = clip.name;
      const tag = document.createElement('span');
      tag.className = clip.source === 'user' ? 'tag user' : 'tag';
      tag.textContent = clip.source === 'user' ? (skeleton?.file.name ?? 'added') : 'built-in';
      tag.title = clip.source === 'user' ? `Added from ${clip.file.name} with ${skeleton?.file.name ?? '?'}` : 'From the default library';
      name.append(tag);

      const meta = document.createElement('span');
      meta.className = 'clip-meta';
      meta.textContent = `${formatSeconds(clip.info.duration)} · ${clip.info.frames} frames · ${clip.fps} fps`;
      button.append(name, meta);
      if (clip.description) {
        const desc = document.createElement('span');
        desc.className = 'clip-desc';
        desc.textContent = clip.description;
        button.title = clip.description;
        button.append(desc);
      }
      button.addEventListener('click', () => select(clip, true));
      const remove = document.createElement('button');
      remove.type = 'button';
      remove.className = 'clip-remove';
      remove.textContent = '×';
      remove.title = `Remove ${clip.name} from the library`;
      remove.setAttribute('aria-label', `Remove ${clip.name}`);
      remove.dataset['testid'] = 'remove-clip';
      remove.addEventListener('click', () => enqueue(() => removeClip(clip)));
      item.append(button, remove);
      return item;
    }),
  );
}

/** Takes a clip out of the library, in the worker first (its memory is freed there). */
async function removeClip(clip: ClipEntry): Promise<void> {
  clearErrorPanel();
  try {
    await client.remove([clip.coreId]);
  } catch (thrown) {
    if (thrown instanceof CrashError) return;
    showError(messageOf(thrown));
    return;
  }
  library.removeClip(clip.key);
  void store.saveFiles(userFiles());
  if (lastClip?.key === clip.key) lastClip = null;
  if (player.clip === clip) {
    const next = library.clips[0];
    if (next) select(next, false);
  }
  renderList();
  inspector.clipsRemoved([clip.key]);
  setStatus(`Removed ${clip.name}.`);
}

/** The library clip chosen last (shown again when the planner closes). */
let lastClip: ClipEntry | null = null;

function select(clip: ClipEntry, play: boolean): void {
  const skeleton = library.skeleton(clip.skeletonKey);
  if (!skeleton) return;
  lastClip = clip;
  if (walkTool.isOpen) setWalkOpen(false, false);
  stopTransition();
  show(clip, skeleton, play);
  for (const button of ui.clipList.querySelectorAll<HTMLButtonElement>('button.clip')) {
    button.setAttribute('aria-current', String(button.dataset['key'] === String(clip.key)));
  }
}

/** Loads anything playable into the player and the view. */
function show(clip: Playable, skeleton: SkeletonEntry, play: boolean, view: ClipViewOptions = {}): void {
  shownWalk = null;
  viewer.setFollowMotion(null);
  viewer.setSkeleton(skeleton.info);
  void rolesPanel.show(skeleton);
  player.load(clip, skeleton.info.joints.length);
  const { path, height } = player.rootPath();
  viewer.setClip(path, height, view);
  viewer.setFootprints(clip.footprints ?? null);
  setPlaying(play);
  ui.scrub.max = String(Math.max(0, clip.info.frames - 1));
  ui.scrub.disabled = false;
  ui.play.disabled = false;
  ui.clipTitle.textContent = clip.name;
  shownFrame = -1;
}

/** Plays a transition from the inspector: source end, blend, target start, looping. */
function playTransition(playback: TransitionPlayback): void {
  if (walkTool.isOpen) setWalkOpen(false, false);
  // The character plays it: the distance's point clouds make way.
  cellView.close();
  const { info } = playback;
  const playable: Playable = {
    key: -1,
    name: `Transition #${playback.index}`,
    poses: playback.poses,
    fps: info.fps,
    info: { frames: info.frames, duration: info.frames / info.fps },
  };
  transition = { playback, playable };
  show(playable, playback.skeleton, true);
  ui.clipTitle.textContent = '';
  overlay.show(playback);
  for (const button of ui.clipList.querySelectorAll<HTMLButtonElement>('button.clip')) {
    button.setAttribute('aria-current', 'false');
  }
}

function stopTransition(): void {
  if (!transition) return;
  transition = null;
  overlay.hide();
  viewer.setTint(null);
  inspector.transitionStopped();
}

function playingTransition(): { playback: TransitionPlayback; playable: Playable } | null {
  return transition && player.clip === transition.playable ? transition : null;
}

/** Plays or pauses. `byUser`: the user asked (Play, space, a plan from the panel's buttons),
 *  rather than a motion starting by itself once shown; the follow camera tells the two apart
 *  (see Viewer.watchPlayback). */
function setPlaying(playing: boolean, byUser = false): void {
  // A motion that plays once (a walk) starts over when played from its last frame.
  if (playing && player.atEnd) player.seek(0);
  const was = player.playing;
  player.playing = playing && player.clip !== null;
  ui.play.setAttribute('aria-pressed', String(player.playing));
  ui.play.setAttribute('aria-label', player.playing ? 'Pause' : 'Play');
  if (!player.playing) viewer.stopWatching();
  else if ((!was || byUser) && shownWalk && player.clip === shownWalk) viewer.watchPlayback(byUser);
}

ui.play.addEventListener('click', () => setPlaying(!player.playing, true));
ui.scrub.addEventListener('pointerdown', () => (player.holding = true));
window.addEventListener('pointerup', () => (player.holding = false));
ui.scrub.addEventListener('input', () => {
  player.seek(Number(ui.scrub.value));
  shownFrame = -1;
});
ui.footprints.addEventListener('change', () => viewer.setFootprintsVisible(ui.footprints.checked));
ui.follow.addEventListener('change', () => {
  viewer.setFollowEnabled(ui.follow.checked);
  // Switched on during a walk: follow it now (the user asked).
  if (ui.follow.checked && player.playing && shownWalk && player.clip === shownWalk) viewer.watchPlayback(true);
  else viewer.stopWatching();
});
ui.speed.addEventListener('change', () => {
  player.speed = Number(ui.speed.value) || 1;
});

document.addEventListener('keydown', (event) => {
  const target = event.target as HTMLElement | null;
  // Form controls keep their keys; so do buttons, except clip rows (space there would restart
  // the clip instead of pausing it).
  if (target?.closest('input, select, textarea')) return;
  if (target?.closest('button') && !target.closest('button.clip')) return;
  if (!player.clip) return;
  if (event.key === ' ') {
    event.preventDefault();
    setPlaying(!player.playing, true);
  } else if (event.key === 'ArrowRight' || event.key === 'ArrowLeft') {
    event.preventDefault();
    setPlaying(false);
    player.seek(player.frame + (event.key === 'ArrowRight' ? 1 : -1));
  }
});

let shownFrame = -1;
function updateTransport(): void {
  const clip = player.clip;
  const frame = player.frame;
  if (!clip || frame === shownFrame) return;
  shownFrame = frame;
  ui.scrub.value = String(frame);
  ui.readout.textContent = `${frame + 1} / ${clip.info.frames} · ${formatSeconds(frame / clip.fps)}`;
}

let last = performance.now();
function tick(now: number): void {
  const dt = Math.max(0, (now - last) / 1000);
  last = now;
  player.advance(dt);
  // A walk stops on its last frame by itself: the button follows.
  if (ui.play.getAttribute('aria-pressed') !== String(player.playing)) setPlaying(player.playing);
  if (player.clip) {
    viewer.setPose(player.interpolated(), player.cursor);
    updateTransport();
    sceneTool.frameShown(player.frame);
    if (playingTransition()) {
      overlay.update(player.cursor, player.frame);
      viewer.setTint(overlay.inBlend(player.frame) ? BLEND_TINT : null);
    }
  }
  viewer.render(Math.min(dt, 0.1));
  requestAnimationFrame(tick);
}

// ---------------------------------------------------------------------------------------------
// The motion-graph inspector

const inspector = new Inspector({
  graphShown: () => sceneTool.keep(),
  library,
  client,
  enqueue,
  coreUp: () => !restarting && !coreDown,
  play: playTransition,
  explainCell: (a, b, i, j) => void cellView.open(a, b, i, j),
});
const cellView = new CellView(
  client,
  viewer,
  () => inspector.state.clipNames,
  () => setPlaying(false),
);

// ---------------------------------------------------------------------------------------------
// The skeleton's roles

const rolesPanel = new RolesPanel({
  client,
  library,
  setRoleColours: (skeleton, colours) => viewer.setRoleColours(skeleton, colours),
  colouredBones: () => viewer.roleColouredBones,
  sides: () => viewer.mannequinSides,
  rolesChanged: (entry) => {
    inspector.rolesChanged(entry.key);
    void store.saveFiles(userFiles());
  },
});

function setInspectorOpen(open: boolean): void {
  ui.inspector.hidden = !open;
  ui.app.classList.toggle('inspecting', open);
  ui.inspectorToggle.setAttribute('aria-pressed', String(open));
  if (open) inspector.shownAgain();
}
ui.inspectorToggle.addEventListener('click', () =>
  setInspectorOpen(ui.inspectorToggle.getAttribute('aria-pressed') !== 'true'),
);
setInspectorOpen(window.innerWidth >= INSPECTOR_MIN_WIDTH);

// ---------------------------------------------------------------------------------------------
// The locomotion planner

function showWalk(walk: WalkPlayback): void {
  stopTransition();
  cellView.close();
  show(walk.playable, walk.skeleton, false, { trail: false, frame: false });
  shownWalk = walk.playable;
  viewer.setFollowMotion(followMotion(walk));
  setPlaying(true, walkAsked);
  walkAsked = false;
  ui.clipTitle.textContent = '';
  for (const button of ui.clipList.querySelectorAll<HTMLButtonElement>('button.clip')) {
    button.setAttribute('aria-current', 'false');
  }
}

const walkTool = new WalkTool({
  client,
  viewer,
  enqueue,
  coreUp: () => !restarting && !coreDown,
  graphSkeleton: () => inspector.graphSkeleton(),
  graphClips: () => inspector.graphClips(),
  rebuildGraph: (clipNames) => inspector.build({ clips: clipNames }),
  showWalk(walk) {
    sceneTool.walkPlanned();
    showWalk(walk);
  },
  playback(playable) {
    const shown = playable !== null && player.clip === playable;
    const p = player.clip ? player.interpolated() : null;
    return {
      shown,
      playing: player.playing,
      frame: player.frame,
      root: p ? [p[0] ?? 0, p[2] ?? 0] : null,
    };
  },
});

const reachTool = new ReachTool(viewer, walkTool, document.getElementById('walk-panel')!, (frame) => {
  // FABRIK's step view holds the walk shown at the frame its step is of.
  if (!shownWalk || player.clip !== shownWalk) return;
  setPlaying(false);
  player.seek(frame);
  shownFrame = -1;
});
const sceneTool = new SceneTool(
  {
    client,
    viewer,
    walk: walkTool,
    reach: reachTool,
    onQueue,
    coreUp: () => !restarting && !coreDown,
    graphSkeleton: () => inspector.graphSkeleton(),
    graphClips: () => inspector.graphClips(),
    sceneGraph: () => inspector.sceneGraph(),
    buildGraph: sceneGraphBuild,
    addFiles: (files) => onQueue(() => addStoredFiles(files)),
    library: () => library,
    showScene(walk) {
      walkAsked = true;
      showWalk(walk);
    },
    seek(frame) {
      setPlaying(false);
      player.seek(frame);
      shownFrame = -1;
    },
    playback(playable) {
      const shown = playable !== null && player.clip === playable;
      return { shown, frame: shown ? player.frame : 0 };
    },
    persist: (text) => void store.saveScene(text),
    status: (text) => setStatus(text),
  },
  document.getElementById('walk-panel')!,
  document.querySelector('#walk-panel .walk-actions'),
  byId<HTMLDivElement>('scene-timeline'),
  startFresh,
);
const searchView = new SearchView({ client, viewer, enqueue, input: () => walkTool.searchInput() });

byId<HTMLButtonElement>('walk-plan').addEventListener('click', () => (walkAsked = true));
document.querySelector('[data-testid="reach-go"]')?.addEventListener('click', () => (walkAsked = true));
viewer.canvas.addEventListener('pointerdown', () => (walkAsked = false));

/** What the follow camera needs of a planned walk: its root path and, for a walk-and-reach that
 *  reached, the reach (the reach tool holds the reply of the plan shown). */
function followMotion(walk: WalkPlayback): FollowMotion {
  const { path } = player.rootPath();
  const r = reachTool.state.result;
  const hand = r?.chain_joints?.at(-1);
  const reach =
    r && r.result === 'Reached' && r.chain && hand !== undefined
      ? { target: r.target, start: r.walk_frames, chain: r.chain, hand }
      : null;
  return { root: path, fps: walk.playable.fps, reach };
}

/** Opens or closes the planner. Closing it (`restore`) shows the library clip chosen last. */
function setWalkOpen(open: boolean, restore = true): void {
  if (open === walkTool.isOpen) return;
  ui.app.classList.toggle('walking', open);
  ui.walkToggle.setAttribute('aria-pressed', String(open));
  if (open) {
    stopTransition();
    // Hold the clip still while a path is drawn (the planner's walk replaces it once planned).
    setPlaying(false);
  }
  walkTool.setOpen(open);
  reachTool.setVisible(open);
  sceneTool.setVisible(open);
  if (!open && restore && lastClip) select(lastClip, true);
}
ui.walkToggle.addEventListener('click', () => setWalkOpen(!walkTool.isOpen));

// ---------------------------------------------------------------------------------------------
// Start

// ---------------------------------------------------------------------------------------------
// The guided tour: each step opens its view.

/** Brings the element with `testid` (or id) into view. */
function reveal(selector: string): void {
  document.querySelector(selector)?.scrollIntoView({ block: 'nearest' });
}

/** Shows the inspector alone, the planner closed, the distance view and pruning steps shut. */
function inspectorOnly(): void {
  setWalkOpen(false, false);
  setInspectorOpen(true);
  cellView.close();
  inspector.setPruneStep(null);
}

const tour = new Tour([
  {
    title: 'Clips',
    source: 'Motion capture as ASF (skeleton) and AMC or BVH (motion) files; notes §1',
    text:
      'The library on the left holds the clips the planners work from: the built-in ones are made by the project\'s own ' +
      'synthesizer, and you can drop your own ASF/AMC or BVH files anywhere on the page. The character plays the first one.',
    open: () => {
      setWalkOpen(false, false);
      cellView.close();
      const first = library.clips[0];
      if (first) select(first, true);
      reveal('#clip-list');
    },
  },
  {
    title: 'The distance between two windows',
    source: 'Kovar, Gleicher & Pighin 2002, §3.1; notes §2',
    text:
      'Could the motion jump from frame i of clip A to frame j of clip B? Compare the k frames the jump would blend: ' +
      'every joint of every frame as a point, B\'s window turned and moved on the floor to fit A\'s as well as it can ' +
      '(a closed-form θ, x₀, z₀), then the weighted squared distances summed. Shown here for the graph\'s first ' +
      'transition: slide or play the alignment; the formula\'s terms are beside it. Any cell of the heat map opens the same view.',
    open: () => {
      inspectorOnly();
      const t = inspector.firstTransition();
      if (t) {
        inspector.showPair(t.from, t.to);
        void cellView.open(t.from, t.to, t.i, t.j);
      }
      reveal('[data-testid="cell-view"]');
    },
  },
  {
    title: 'Local minima become transitions',
    source: 'Kovar, Gleicher & Pighin 2002 (candidate transitions, and blending them); notes §4–§5',
    text:
      'In the heat map of a pair, dark cells are similar windows. Only the local minima of D are kept, and those under ' +
      'the threshold (the orange dots) become transitions: the two windows are blended over k frames with the weight α ' +
      'drawn under the 3D view. One is playing now; click another dot, or move the threshold slider.',
    open: () => {
      inspectorOnly();
      void inspector.playTransition(0).catch(() => undefined);
      reveal('[data-testid="pair-heatmap"]');
    },
  },
  {
    title: 'The motion graph, pruned',
    source: 'Kovar, Gleicher & Pighin 2002 (pruning to the largest strongly connected component); notes §6–§7',
    text:
      'Clips are bars, transitions arcs between them. A walk must never reach a frame it cannot leave, so the graph keeps ' +
      'only its largest strongly connected component. The pruning steps (dead ends, sinks, the components, what is kept) ' +
      'are under the graph: this is the first of them.',
    open: () => {
      inspectorOnly();
      inspector.setPruneStep(1);
      reveal('[data-testid="graph-canvas"]');
    },
  },
  {
    title: 'A path on the floor',
    source: 'Kalouache & Foudil §4.1 (eq. 1–2), after Kovar et al.\'s path synthesis; notes §9',
    text:
      'Open the locomotion planner and draw a path on the floor with the mouse. A graph walk is scored by f(w): over its ' +
      'frames, how far the character\'s root is from the path\'s point at the same arc length. The planner looks for the ' +
      'walk of least f.',
    open: () => {
      setInspectorOpen(false);
      cellView.close();
      setWalkOpen(true);
      reveal('[data-testid="walk-panel"]');
    },
  },
  {
    title: 'The search',
    source: 'Kalouache & Foudil §4.1; branch and bound over incremental horizons as in Kovar et al.; notes §10–§11',
    text:
      'Branch and bound looks a few seconds ahead, keeps the first second of its best walk and searches again from there. ' +
      'After a walk is planned, "Record the search" replays what it did: every walk it scored fanning out on the floor, the ' +
      'ones it cut, the best so far, horizon by horizon, a step at a time.',
    open: () => {
      setInspectorOpen(false);
      setWalkOpen(true);
      searchView.reveal();
    },
  },
  {
    title: 'Where the hand can reach',
    source: 'Kalouache & Foudil §4.2; notes §18',
    text:
      'Tick "Walk, then reach the target" and place the orange target. While the locomotion search runs, every walk that ' +
      'brings the body within arm\'s reach of the target is a candidate placement: FABRIK tries the hand there. Where it ' +
      'converges the walk is complete; where it fails the search goes on (the step-through marks each try).',
    open: () => {
      setInspectorOpen(false);
      setWalkOpen(true);
      reveal('[data-testid="reach-section"]');
    },
  },
  {
    title: 'FABRIK',
    source: 'Aristidou & Lasenby 2011, with model constraints as in Aristidou, Chrysanthou & Lasenby 2016; notes §16–§17',
    text:
      'The arm chain (root → spine → clavicle → shoulder → elbow → wrist → hand) is solved by forward and backward passes ' +
      'that move each joint onto the line to the next, kept within each joint\'s limits. After a walk and reach, ' +
      '"FABRIK step by step" shows each pass in the 3D view.',
    open: () => {
      setInspectorOpen(false);
      setWalkOpen(true);
      reveal('[data-testid="reach-section"]');
    },
  },
]);

expose({
  get ready() {
    return defaultsSettled && !restarting && !coreDown;
  },
  get clips() {
    return library.clips.map((c) => ({ name: c.name, frames: c.info.frames, fps: c.fps, source: c.source }));
  },
  get current() {
    return { clip: player.clip?.name ?? null, frame: player.frame, playing: player.playing };
  },
  pose: () => player.framePositions(player.frame),
  get errors() {
    return [...errors];
  },
  get crashed() {
    return crashMessage;
  },
  debugPanic: () => client.debugPanic(),
  get graph() {
    const state = inspector.state;
    if (state.builds === 0 && !state.building && state.error === null) return null;
    return {
      ...state,
      arcPoint: (index: number) => inspector.arcPoint(index),
      pairCellPoint: (i: number, j: number) => inspector.pairCellPoint(i, j),
      digest: () => inspector.digest(),
      setPruneStep: (step: number | null) => inspector.setPruneStep(step),
    };
  },
  get playingTransition() {
    const t = playingTransition();
    if (!t) return null;
    const frame = player.frame;
    const { info } = t.playback;
    return {
      index: t.playback.index,
      frame,
      frames: t.playable.info.frames,
      inBlend: overlay.inBlend(frame),
      blend: [info.blend_start, info.blend_end] as [number, number],
      alpha: overlay.alphaAt(frame),
      curve: overlay.curveValues,
      coreAlpha: [...info.alpha],
      ends: { from: info.from, i: info.i, to: info.to, j: info.j },
      alignment: { theta: info.theta, x0: info.x0, z0: info.z0 },
    };
  },
  setThreshold: (cm: number) => inspector.setThreshold(cm),
  buildGraph: (options = {}) => inspector.build(options),
  clickTransition: (index: number) => inspector.playTransition(index),
  openInspector: () => setInspectorOpen(true),
  get walk() {
    return walkTool.everOpened ? walkTool.state : null;
  },
  openWalk: () => setWalkOpen(true),
  closeWalk: () => setWalkOpen(false),
  floorToScreen: (x: number, z: number) => viewer.floorToScreen(x, z),
  get footprints() {
    return viewer.footprintCount;
  },
  drawPath: (points, options = {}) => {
    setWalkOpen(true);
    return walkTool.drawPath(points, options.smooth ?? false);
  },
  planWalk: (options = {}) => {
    setWalkOpen(true);
    walkAsked = true;
    return walkTool.plan(options.debugPanic ? 'panic' : options.failHelpers ? 'failHelpers' : null);
  },
  get reach() {
    return walkTool.everOpened ? reachTool.state : null;
  },
  tour: {
    get state() {
      return tour.state;
    },
  },
  cell: {
    get state() {
      return cellView.state;
    },
    open: (a, b, i, j) => cellView.open(a, b, i, j),
    setAlignment: (t) => cellView.setAlignment(t),
    setFrame: (f) => cellView.setFrame(f),
  },
  search: {
    get state() {
      return searchView.state;
    },
    record: (exact = false) => {
      setWalkOpen(true);
      return searchView.record(exact);
    },
    showHorizon: (index) => searchView.showHorizon(index),
  },
  reachFor: (target, hand = 'auto') => {
    setWalkOpen(true);
    walkAsked = true;
    return reachTool.reachFor(target, hand);
  },
  census: () => client.census(),
  planScene: async (name, text) => (await client.planScene({ name, text })).summary,
  scene: {
    get state() {
      return sceneTool.state;
    },
    get restored() {
      return restored;
    },
    play: () => {
      setWalkOpen(true);
      return sceneTool.play();
    },
    select: (index) => {
      setWalkOpen(true);
      sceneTool.select(index);
    },
  },
  checkSizes: (files) => {
    const { kept, refused } = checkSizes(files);
    return { kept: kept.map((f) => f.name), refused };
  },
  get roles() {
    return rolesPanel.state;
  },
  pickRole: (limb, joint) => rolesPanel.pick(limb, joint),
  camera: {
    get follow() {
      return viewer.followEnabled;
    },
    get following() {
      return viewer.following;
    },
    get yielding() {
      return viewer.followYielding;
    },
    range: { ...FOLLOW_HEIGHT, settleS: FOLLOW_SETTLE_S, resumeS: FOLLOW_RESUME_S },
    get position() {
      return viewer.cameraPose.position;
    },
    get target() {
      return viewer.cameraPose.target;
    },
    get view() {
      return viewer.viewArea();
    },
    get character() {
      return viewer.characterBox();
    },
    get reach() {
      return viewer.reachOnScreen();
    },
    project: (p) => viewer.project(p),
    get drawnFrames() {
      return viewer.drawnFrames;
    },
  },
});

renderList();
enqueue(loadDefaults);
enqueue(restoreSaved);
requestAnimationFrame(tick);
tour.startIfNew();
