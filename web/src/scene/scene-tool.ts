/**
 * The scene editor (issue 14 §1–§2): an ordered list of tasks — walk along a path, walk to and
 * reach a target, stand — that the character does in order as one motion, planned by the core
 * (`Library.plan_scene`, the same planner as `walkreach scene`).
 *
 * It lives in the locomotion planner's panel and edits through the planner's own tools: a walk
 * task chosen in the list is put on the floor for the walk tool (drag it, redraw it), a reach
 * task's target goes to the reach tool's gizmo; what the user does there is written back into
 * the task. Every edit of the scene is a step of its history (Ctrl+Z / Ctrl+Shift+Z, the Undo
 * and Redo buttons); opening a file or a link is one too, so nothing of the scene before it is
 * lost. The scene is kept in the browser after each edit (store.ts) and comes back on reload.
 *
 * Data flow: task list (SceneDoc) → scene file text (scene-file.ts, with the graph's settings
 * and clips) → worker → core → summary + poses → player and timeline.
 */

import { CrashError } from '../core-client';
import type { CoreClient } from '../core-client';
import type { Hand, SceneSummary } from '../core/types';
import type { ClipEntry, SkeletonEntry } from '../library';
import type { Playable } from '../player';
import type { ReachTool } from '../reach/reach-tool';
import type { Viewer } from '../viewer';
import { feetText, type WalkPlayback, type WalkTool } from '../walk/walk-tool';
import type { FloorPoint } from '../walk/path';
import { messageOf } from '../util';
import { MAX_FILE_BYTES } from '../core/generated/limits';
import { History } from './history';
import { decodeLink, encodeLink, MAX_LINK_CHARS } from './link';
import { SceneLayer } from './scene-layer';
import {
  clipList,
  clipsToAdd,
  describeTask,
  EMPTY_SCENE,
  linkable,
  roundPath,
  roundTarget,
  sameGraph,
  sceneText,
  taskKind,
  type SceneDoc,
  type SceneFile,
  type SceneGraph,
  type SceneTask,
} from './scene-file';
import type { StoredFile } from './store';
import { Timeline, type TimelineView } from './timeline';

export interface SceneHost {
  readonly client: CoreClient;
  readonly viewer: Viewer;
  readonly walk: WalkTool;
  readonly reach: ReachTool;
  /** Runs `op` after every library change and graph build queued before it: its result. */
  onQueue<T>(op: () => Promise<T>): Promise<T>;
  coreUp(): boolean;
  graphSkeleton(): SkeletonEntry | null;
  graphClips(): ClipEntry[];
  /** The graph's clips and settings as a file records them (null: no graph yet). */
  sceneGraph(): SceneGraph | null;
  /** Builds the graph a file records (its clips by name, its settings). */
  buildGraph(graph: SceneGraph): Promise<unknown>;
  /** Adds the user's files a file carries to the library (as a drop of them). */
  addFiles(files: StoredFile[]): Promise<void>;
  /** The library, for the clip list and its hashes. */
  library(): import('../library').Library;
  /** Plays the scene's motion in the 3D view. */
  showScene(walk: WalkPlayback): void;
  /** Puts the player at `frame` of the motion shown (paused). */
  seek(frame: number): void;
  /** Whether `playable` is shown, and the frame. */
  playback(playable: Playable | null): { shown: boolean; frame: number };
  /** Keeps the scene's file text (IndexedDB). */
  persist(text: string): void;
  /** The page's status line. */
  status(text: string): void;
}

/** What the browser tests read (`window.__walkreach.scene`). */
export interface SceneStateView {
  tasks: SceneTask[];
  selected: number | null;
  canUndo: boolean;
  canRedo: boolean;
  planning: boolean;
  /** The last plan's summary (null before one, or after an edit made it stale). */
  summary: SceneSummary | null;
  /** The scene was edited since it was planned. */
  stale: boolean;
  message: string | null;
  /** Every message shown, oldest first. */
  messages: string[];
  /** The last link made ("Copy link"), or null. */
  link: string | null;
  timeline: TimelineView | null;
  /** The scene's motion is the one shown, and at which frame. */
  shown: boolean;
  frame: number;
  plans: number;
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, props: Partial<HTMLElementTagNameMap[K]> = {}): HTMLElementTagNameMap[K] {
  return Object.assign(document.createElement(tag), props);
}

function button(text: string, testid: string, title: string, className = 'button small'): HTMLButtonElement {
  const b = el('button', { type: 'button', className, textContent: text, title });
  b.dataset['testid'] = testid;
  return b;
}

function samePath(a: readonly (readonly [number, number])[], b: readonly (readonly [number, number])[]): boolean {
  return a.length === b.length && a.every((p, i) => p[0] === b[i]![0] && p[1] === b[i]![1]);
}

const DEFAULT_STAND_S = 1.5;
const TASK_MIME = 'application/x-walkreach-task';

export class SceneTool {
  private readonly history = new History<SceneDoc>(EMPTY_SCENE);
  private selected: number | null = null;
  private planning = false;
  private summary: SceneSummary | null = null;
  /** The scene text the summary is of (stale when the scene's text differs). */
  private summaryText: string | null = null;
  private playable: Playable | null = null;
  private message: string | null = null;
  private readonly messages: string[] = [];
  private link: string | null = null;
  private plans = 0;
  /** Walk-tool plans made since the scene was planned make the core's last walk another
   *  motion: an export then plans the scene again first. */
  private coreHoldsScene = false;
  private readonly layer = new SceneLayer();
  private readonly timeline: Timeline;
  private dragFrom: number | null = null;
  /** Until the kept scene is restored, builds must not overwrite it with the empty scene. */
  private restoring = true;
  private readonly ui: {
    list: HTMLOListElement;
    seconds: HTMLInputElement;
    play: HTMLButtonElement;
    undo: HTMLButtonElement;
    redo: HTMLButtonElement;
    message: HTMLParagraphElement;
    linkText: HTMLInputElement;
    fileInput: HTMLInputElement;
    exports: HTMLButtonElement[];
    link: HTMLButtonElement;
  };

  constructor(
    private readonly host: SceneHost,
    panel: HTMLElement,
    before: Element | null,
    timelineRoot: HTMLElement,
    private readonly onFresh: () => Promise<void>,
  ) {
    this.timeline = new Timeline(timelineRoot, (frame) => host.seek(frame));
    host.viewer.add(this.layer.group);
    this.layer.group.visible = false;

    const section = el('section', { className: 'scene-section' });
    section.dataset['testid'] = 'scene-section';
    const head = el('h3', { textContent: 'Scene ' });
    head.append(el('span', { className: 'muted', textContent: 'tasks done in order, as one motion' }));
    const list = el('ol', { className: 'scene-tasks' });
    list.dataset['testid'] = 'scene-tasks';

    const addWalk = button('+ Walk', 'scene-add-walk', 'Add a task: walk along the path drawn on the floor');
    const addReach = button('+ Reach', 'scene-add-reach', 'Add a task: walk to the reach target (the orange sphere) and reach it');
    const addStand = button('+ Stand', 'scene-add-stand', 'Add a task: stand for the seconds beside it');
    const seconds = el('input', { type: 'number', min: '0.1', max: '60', step: '0.5', value: String(DEFAULT_STAND_S) });
    seconds.dataset['testid'] = 'scene-stand-seconds';
    seconds.title = 'Seconds of a stand (the new one, or the stand chosen in the list)';
    const secondsLabel = el('label', { className: 'scene-seconds' });
    secondsLabel.append(seconds, ' s');
    const adds = el('div', { className: 'scene-add' });
    adds.append(addWalk, addReach, addStand, secondsLabel);

    const play = button('Play scene', 'scene-play', 'Plan every task in order from where the last ended, and play the motion', 'button primary small');
    const undo = button('Undo', 'scene-undo', 'Undo the last edit of the scene (Ctrl+Z)');
    const redo = button('Redo', 'scene-redo', 'Redo (Ctrl+Shift+Z)');
    const actions = el('div', { className: 'scene-actions' });
    actions.append(play, undo, redo);

    const message = el('p', { className: 'scene-message' });
    message.dataset['testid'] = 'scene-message';
    message.setAttribute('role', 'status');

    const save = button('Save file', 'scene-save', 'Download the scene as a .walkreach.json file: its tasks, the graph\'s settings and clips (your own clips inside it)');
    const open = button('Open file…', 'scene-open', 'Open a .walkreach.json scene');
    const fileInput = el('input', { type: 'file', accept: '.json,application/json', hidden: true });
    fileInput.dataset['testid'] = 'scene-file-input';
    const link = button('Copy link', 'scene-link', 'A link that opens this scene (scenes on the default library only)');
    const linkText = el('input', { type: 'text', readOnly: true, className: 'scene-link-text', hidden: true });
    linkText.dataset['testid'] = 'scene-link-text';
    linkText.setAttribute('aria-label', 'Link to this scene');
    const files = el('div', { className: 'scene-files' });
    files.append(save, open, fileInput, link);

    const amc = button('Motion .amc', 'scene-export-amc', 'Download the whole scene\'s motion as AMC');
    const bvh = button('.bvh', 'scene-export-bvh', 'Download the whole scene\'s motion as BVH');
    const summary = button('Summary .json', 'scene-export-summary', 'Download per task its plan statistics and reach result');
    const exportRow = el('div', { className: 'scene-files' });
    exportRow.append(amc, bvh, summary);
    const fresh = button('Start fresh', 'scene-fresh', 'Forget the scene and the files you added, here and in the browser\'s storage', 'link-button');

    section.append(
      head,
      list,
      adds,
      actions,
      message,
      files,
      linkText,
      exportRow,
      fresh,
      el('p', {
        className: 'explain',
        innerHTML:
          'A scene is done in order: each task\'s search starts where the last one ended — its first edge leaves the graph ' +
          'node the last walk ended at — and a reach gives the arm back before the next walk sets off (the paper\'s ' +
          'coordination of walking and reaching, repeated). Click a task to edit it on the floor: a walk\'s path with the ' +
          'drawing tools, a reach\'s target with its gizmo. Drag tasks to reorder them. The scene is kept in this browser. ' +
          '(The notes <a class="notes-link" href="algorithms.html#s20" target="_blank" rel="noopener">§20</a>.)',
      }),
    );
    panel.insertBefore(section, before);

    addWalk.addEventListener('click', () => this.addWalk());
    addReach.addEventListener('click', () => this.addReach());
    addStand.addEventListener('click', () => this.addStand());
    seconds.addEventListener('change', () => this.secondsChanged());
    play.addEventListener('click', () => void this.play());
    undo.addEventListener('click', () => this.undo());
    redo.addEventListener('click', () => this.redo());
    save.addEventListener('click', () => void this.save());
    open.addEventListener('click', () => fileInput.click());
    fileInput.addEventListener('change', () => {
      const file = fileInput.files?.[0];
      fileInput.value = '';
      if (file) void this.openFile(file);
    });
    link.addEventListener('click', () => void this.makeLink());
    amc.addEventListener('click', () => void this.exportMotion('amc'));
    bvh.addEventListener('click', () => void this.exportMotion('bvh'));
    summary.addEventListener('click', () => this.exportSummary());
    fresh.addEventListener('click', () => void this.startFresh());
    document.addEventListener('keydown', (e) => this.onKey(e));

    host.walk.onPathChange((path) => this.pathEdited(path));
    host.reach.onTargetChange((target, hand) => this.targetEdited(target, hand));

    this.ui = { list, seconds, play, undo, redo, message, linkText, fileInput, exports: [amc, bvh, summary], link };
    this.render();
  }

  get doc(): SceneDoc {
    return this.history.current;
  }

  get state(): SceneStateView {
    const shown = this.host.playback(this.playable);
    return {
      tasks: JSON.parse(JSON.stringify(this.doc.tasks)) as SceneTask[],
      selected: this.selected,
      canUndo: this.history.canUndo,
      canRedo: this.history.canRedo,
      planning: this.planning,
      summary: this.summary && !this.stale ? (JSON.parse(JSON.stringify(this.summary)) as SceneSummary) : null,
      stale: this.stale,
      message: this.message,
      messages: [...this.messages],
      link: this.link,
      timeline: this.timeline.view,
      shown: shown.shown,
      frame: shown.frame,
      plans: this.plans,
    };
  }

  /** Shows the scene's drawings while the planner is open. */
  setVisible(visible: boolean): void {
    this.layer.group.visible = visible;
  }

  /** The player's frame now (the timeline's playhead follows it). */
  frameShown(frame: number | null): void {
    this.timeline.setFrame(this.playable && this.host.playback(this.playable).shown ? frame : null);
  }

  /** The walk tool planned a walk of its own: the core's last walk is not the scene's now. */
  walkPlanned(): void {
    this.coreHoldsScene = false;
  }

  private get stale(): boolean {
    return this.summaryText === null || this.summaryText !== this.textWithout();
  }

  /** The scene's text with no graph or clips: what tells an edit from none. */
  private textWithout(): string {
    return sceneText(this.doc, null, null);
  }

  // -------------------------------------------------------------------------------------------
  // Edits (each a step of the history)

  private edit(tasks: readonly SceneTask[], selected: number | null = this.selected): void {
    this.history.push({ tasks });
    this.selected = selected !== null && selected < tasks.length ? selected : null;
    this.changed();
  }

  private changed(): void {
    this.keep();
    this.render();
  }

  /** Keeps the scene in the browser with the graph it is on now (after each edit, and after
   *  each build or threshold change: a reload then builds the same graph). */
  keep(): void {
    if (!this.restoring) this.host.persist(sceneText(this.doc, this.host.sceneGraph(), null));
  }

  private addWalk(): void {
    const path = roundPath(this.host.walk.controlPoints);
    if (path.length < 2) {
      this.say('Draw a path on the floor first (Draw or Points), then add it as a walk.');
      return;
    }
    this.say(null);
    const tasks = [...this.doc.tasks, { walk: { path } }];
    this.edit(tasks, tasks.length - 1);
  }

  private addReach(): void {
    const { target, hand } = this.host.reach.targetNow;
    if (!target.every(Number.isFinite)) {
      this.say('The reach target needs three numbers (x, y, z in metres).');
      return;
    }
    this.say(null);
    const tasks: SceneTask[] = [...this.doc.tasks, { reach: { target: roundTarget(target), hand, path: null } }];
    this.edit(tasks, tasks.length - 1);
    this.host.reach.setEnabled(true);
    this.host.reach.setTarget(target, hand);
  }

  private addStand(): void {
    const seconds = Number(this.ui.seconds.value);
    if (!(seconds > 0 && seconds <= 60)) {
      this.say('A stand lasts more than 0 and at most 60 seconds.');
      return;
    }
    this.say(null);
    const tasks = [...this.doc.tasks, { stand: { seconds } }];
    this.edit(tasks, tasks.length - 1);
  }

  private remove(index: number): void {
    const tasks = this.doc.tasks.filter((_, i) => i !== index);
    const selected = this.selected === null ? null : this.selected === index ? null : this.selected > index ? this.selected - 1 : this.selected;
    this.edit(tasks, selected);
  }

  /** Moves task `from` to position `to` (the list's order after the move). */
  move(from: number, to: number): void {
    const n = this.doc.tasks.length;
    if (from === to || from < 0 || from >= n || to < 0 || to >= n) return;
    const tasks = [...this.doc.tasks];
    const [task] = tasks.splice(from, 1);
    tasks.splice(to, 0, task!);
    const sel = this.selected;
    const selected =
      sel === null ? null : sel === from ? to : from < sel && sel <= to ? sel - 1 : to <= sel && sel < from ? sel + 1 : sel;
    this.edit(tasks, selected);
  }

  private secondsChanged(): void {
    const i = this.selected;
    const task = i === null ? null : this.doc.tasks[i];
    if (i === null || !task || !('stand' in task)) return;
    const seconds = Number(this.ui.seconds.value);
    if (!(seconds > 0 && seconds <= 60)) {
      this.say('A stand lasts more than 0 and at most 60 seconds.');
      return;
    }
    if (seconds === task.stand.seconds) return;
    this.edit(this.doc.tasks.map((t, k) => (k === i ? { stand: { seconds } } : t)));
  }

  /** The walk tool's path was made or edited: the walk task being edited follows it. */
  private pathEdited(path: FloorPoint[]): void {
    const i = this.selected;
    const task = i === null ? null : this.doc.tasks[i];
    if (i === null || !task) return;
    const rounded = roundPath(path);
    if ('walk' in task) {
      if (samePath(rounded, task.walk.path)) return;
      this.edit(this.doc.tasks.map((t, k) => (k === i ? { walk: { path: rounded } } : t)));
    } else if ('reach' in task && task.reach.path) {
      if (samePath(rounded, task.reach.path)) return;
      this.edit(this.doc.tasks.map((t, k) => (k === i ? { reach: { ...task.reach, path: rounded } } : t)));
    }
  }

  /** The reach tool's target was moved (or its hand picked): the reach task being edited
   *  follows it. */
  private targetEdited(target: [number, number, number], hand: Hand): void {
    const i = this.selected;
    const task = i === null ? null : this.doc.tasks[i];
    if (i === null || !task || !('reach' in task)) return;
    const t = roundTarget(target);
    if (t.every((v, k) => v === task.reach.target[k]) && hand === task.reach.hand) return;
    this.edit(this.doc.tasks.map((x, k) => (k === i ? { reach: { ...task.reach, target: t, hand } } : x)));
  }

  /** Chooses task `index` for editing: its path goes to the walk tool, its target to the
   *  reach tool, a stand's seconds to the field. */
  select(index: number | null): void {
    this.selected = index !== null && index < this.doc.tasks.length ? index : null;
    const task = this.selected === null ? null : this.doc.tasks[this.selected]!;
    if (task && 'walk' in task) void this.host.walk.editPath(task.walk.path);
    if (task && 'reach' in task) {
      this.host.reach.setEnabled(true);
      this.host.reach.setTarget(task.reach.target, task.reach.hand);
      // Its own path, or none (the approach is straight): another task's path would mislead.
      if (task.reach.path) void this.host.walk.editPath(task.reach.path);
      else this.host.walk.clearPath();
    }
    if (task && 'stand' in task) this.ui.seconds.value = String(task.stand.seconds);
    if (task) {
      const what = 'stand' in task ? 'its seconds are in the field below' : 'the walk shown is the task alone, from the start';
      this.say(`Editing task ${this.selected! + 1} (${what}); Play scene plans it after the tasks before it.`);
    }
    this.render();
  }

  undo(): void {
    if (!this.history.undo()) return;
    this.afterTravel();
  }

  redo(): void {
    if (!this.history.redo()) return;
    this.afterTravel();
  }

  private afterTravel(): void {
    if (this.selected !== null && this.selected >= this.doc.tasks.length) this.selected = null;
    this.changed();
    // The task being edited shows its restored path or target.
    if (this.selected !== null) this.select(this.selected);
  }

  private onKey(e: KeyboardEvent): void {
    const target = e.target as HTMLElement | null;
    if (target?.closest('input, select, textarea')) return;
    // The scene's keys while its panel is shown (the planner open), not behind other views.
    if (this.ui.list.offsetParent === null) return;
    if (!(e.ctrlKey || e.metaKey) || e.altKey) return;
    const key = e.key.toLowerCase();
    if (key === 'z' && !e.shiftKey) {
      e.preventDefault();
      this.undo();
    } else if ((key === 'z' && e.shiftKey) || key === 'y') {
      e.preventDefault();
      this.redo();
    }
  }

  /** Puts back the scene this browser kept (IndexedDB; its clips are the files restored before
   *  it) as the history's first state, no step of its own: read by the core's reader, its graph
   *  built after the builds queued so far (the default library's, the restored files') where it
   *  differs from theirs. One that cannot be read is said, and the scene starts empty. */
  async restoreText(text: string): Promise<void> {
    const name = 'the scene kept in this browser';
    let file: SceneFile;
    try {
      file = await this.readFile(name, text);
    } catch (thrown) {
      this.say(`The scene kept in this browser could not be read (${messageOf(thrown)}): starting with an empty scene.`);
      return;
    }
    await this.host.onQueue(async () => undefined);
    try {
      await this.bringGraph(file);
    } catch (thrown) {
      this.say(`The graph of the scene kept in this browser could not be built (${messageOf(thrown)}): its tasks are kept, on the graph built.`);
    }
    this.history.replace({ tasks: file.tasks });
    this.selected = null;
    this.restoring = false;
    this.render();
  }

  /** Nothing was kept to restore (or it could not be read): edits and builds are kept from now. */
  restored(): void {
    this.restoring = false;
  }

  private say(message: string | null): void {
    this.message = message;
    if (message !== null) this.messages.push(message);
    this.render();
  }

  // -------------------------------------------------------------------------------------------
  // Planning

  /** The file text of the scene as it is, with the graph's settings and clips. */
  private async fileText(): Promise<{ text: string; file: SceneFile }> {
    const graph = this.host.sceneGraph();
    const clips = graph ? await clipList(this.host.library(), this.host.graphClips()) : null;
    const text = sceneText(this.doc, graph, clips);
    return { text, file: JSON.parse(text) as SceneFile };
  }

  /** Plans the scene and plays it; resolves when done (refusals are shown in words). */
  async play(): Promise<void> {
    await this.planOnQueue();
  }

  private async planNow(): Promise<boolean> {
    if (this.doc.tasks.length === 0) {
      this.say('The scene has no tasks: add a walk, a reach or a stand.');
      return false;
    }
    const skeleton = this.host.graphSkeleton();
    if (!skeleton || !this.host.coreUp()) {
      this.say(skeleton ? 'The core is not running.' : 'Build a motion graph first (the inspector\'s "Build graph").');
      return false;
    }
    this.planning = true;
    this.say('Planning the scene…');
    const without = this.textWithout();
    try {
      const { text } = await this.fileText();
      const { summary, poses } = await this.host.client.planScene({ name: 'scene.walkreach.json', text });
      this.plans += 1;
      this.summary = summary;
      this.summaryText = without;
      this.coreHoldsScene = true;
      this.playable = {
        key: -1,
        name: 'Scene',
        poses,
        fps: summary.fps,
        info: { frames: summary.frames, duration: summary.seconds },
        loop: false,
      };
      this.timeline.show(summary);
      this.host.showScene({ playable: this.playable, skeleton });
      const feet =
        summary.skate && summary.raw_skate
          ? ` Feet${summary.cleanup ? ' held' : ' not held'}: ${feetText(summary.skate, summary.raw_skate, summary.cleanup !== null)}.`
          : '';
      this.say(
        `Planned ${summary.tasks.length} task${summary.tasks.length === 1 ? '' : 's'}: ${summary.frames} frames, ` +
          `${summary.seconds.toFixed(1)} s.${feet}`,
      );
      return true;
    } catch (thrown) {
      if (!(thrown instanceof CrashError)) this.say(`The scene could not be planned: ${messageOf(thrown)}`);
      return false;
    } finally {
      this.planning = false;
      this.render();
    }
  }

  // -------------------------------------------------------------------------------------------
  // Files, links, exports

  private download(name: string, text: string, type = 'application/json'): void {
    const url = URL.createObjectURL(new Blob([text], { type }));
    const a = el('a', { href: url, download: name });
    document.body.append(a);
    a.click();
    a.remove();
    window.setTimeout(() => URL.revokeObjectURL(url), 10_000);
  }

  private async save(): Promise<void> {
    try {
      const { text } = await this.fileText();
      this.download('scene.walkreach.json', text);
      this.say('Saved scene.walkreach.json.');
    } catch (thrown) {
      this.say(`The scene could not be saved: ${messageOf(thrown)}`);
    }
  }

  private async makeLink(): Promise<void> {
    try {
      const { file } = await this.fileText();
      if (!linkable(file)) {
        this.say('This scene uses clips you added, which a link cannot carry: save it as a file instead.');
        return;
      }
      const fragment = await encodeLink(JSON.stringify(file));
      const url = new URL(window.location.href);
      url.hash = fragment;
      if (url.href.length > MAX_LINK_CHARS) {
        this.say(`The scene's link would be ${url.href.length} characters, too long to send: save it as a file instead.`);
        return;
      }
      this.link = url.href;
      this.ui.linkText.value = url.href;
      this.ui.linkText.hidden = false;
      this.ui.linkText.select();
      try {
        await navigator.clipboard.writeText(url.href);
        this.say(`Link copied (${url.href.length} characters).`);
      } catch {
        this.say(`The link is in the box below (${url.href.length} characters): copy it from there.`);
      }
    } catch (thrown) {
      this.say(`No link: ${messageOf(thrown)}`);
    }
  }

  /** Opens a scene file the user picked; refused in words with the scene as it was. */
  async openFile(file: File): Promise<void> {
    if (file.size > MAX_FILE_BYTES) {
      this.say(`${file.name} is not opened: it is larger than ${MAX_FILE_BYTES / (1024 * 1024)} MiB.`);
      return;
    }
    await this.openText(file.name, await file.text());
  }

  /** Opens the scene a link's fragment carries, if it carries one. */
  async openFragment(fragment: string): Promise<void> {
    let text: string | null;
    try {
      text = await decodeLink(fragment);
    } catch (thrown) {
      this.say(`The link's scene is not opened: ${messageOf(thrown)}. Your scene is as it was.`);
      return;
    }
    if (text !== null) await this.openText('the link', text);
  }

  /** Reads a scene file's text with the core's reader, adds the user's clips it carries, builds
   *  its graph when it differs, and makes its tasks the scene (a step of the history). Each step
   *  waits for the page's queue (the library and the graph change through it), so it is not run
   *  on the queue itself. */
  async openText(name: string, text: string): Promise<void> {
    const keep = ' Your scene is as it was.';
    let file: SceneFile;
    try {
      file = await this.readFile(name, text);
    } catch (thrown) {
      if (!(thrown instanceof CrashError)) this.say(`${name} is not opened: ${messageOf(thrown)}.${keep}`);
      return;
    }
    if (file.clips && file.clips.length > 0) {
      const add = await clipsToAdd(file.clips, this.host.library());
      if (typeof add === 'string') {
        this.say(`${name} is not opened: ${add}.${keep}`);
        return;
      }
      if (add.length > 0) {
        try {
          await this.host.addFiles(add);
        } catch (thrown) {
          this.say(`${name} is not opened: its clips could not be read: ${messageOf(thrown)}.${keep}`);
          return;
        }
      }
    }
    try {
      await this.bringGraph(file);
    } catch (thrown) {
      this.say(`${name} is not opened: its graph could not be built: ${messageOf(thrown)}.${keep}`);
      return;
    }
    this.edit(file.tasks, null);
    this.say(`Opened ${name}: ${file.tasks.length} task${file.tasks.length === 1 ? '' : 's'}. (Undo goes back to the scene before.)`);
  }

  /** A scene file's text read by the core's reader (`name` names it in the words of a
   *  refusal, thrown as the core's error). */
  private async readFile(name: string, text: string): Promise<SceneFile> {
    return JSON.parse(await this.host.client.readScene({ name, text })) as SceneFile;
  }

  /** Builds the graph `file` records where it differs from the graph built (throws why not). */
  private async bringGraph(file: SceneFile): Promise<void> {
    if (file.graph && !sameGraph(file.graph, this.host.sceneGraph())) await this.host.buildGraph(file.graph);
  }

  private async exportMotion(format: 'amc' | 'bvh'): Promise<void> {
    if (!this.summary || this.stale || !this.coreHoldsScene) {
      // The core's last walk is another motion (or none): plan the scene again, the same
      // scene gives the same motion to the bit.
      if (!(await this.planOnQueue())) return;
    }
    try {
      const text = await this.host.client.walkFile('scene', format);
      this.download(`scene.${format}`, text, 'text/plain');
      this.say(`Saved scene.${format} (${this.summary!.frames} frames).`);
    } catch (thrown) {
      if (!(thrown instanceof CrashError)) this.say(`The scene's motion could not be written as ${format.toUpperCase()}: ${messageOf(thrown)}`);
    }
  }

  private planOnQueue(): Promise<boolean> {
    return this.host.onQueue(() => this.planNow());
  }

  private exportSummary(): void {
    if (!this.summary || this.stale) {
      this.say('Play the scene first: the summary is of the scene as planned.');
      return;
    }
    this.download('scene-summary.json', JSON.stringify(this.summary, null, 2));
    this.say('Saved scene-summary.json.');
  }

  private async startFresh(): Promise<void> {
    if (!window.confirm('Start fresh: forget this scene and the files you added (also in this browser\'s storage)?')) return;
    this.history.push(EMPTY_SCENE);
    this.selected = null;
    this.summary = null;
    this.summaryText = null;
    this.playable = null;
    this.timeline.show(null);
    this.render();
    await this.onFresh();
    this.say('Started fresh: the scene is empty and only the default library is loaded. (Undo brings the tasks back.)');
  }

  // -------------------------------------------------------------------------------------------
  // The panel

  private render(): void {
    const ui = this.ui;
    const tasks = this.doc.tasks;
    const planned = this.summary && !this.stale ? this.summary : null;
    if (tasks.length === 0) {
      const empty = el('li', { className: 'empty', textContent: 'No tasks yet: draw a path and press + Walk.' });
      ui.list.replaceChildren(empty);
    } else {
      ui.list.replaceChildren(...tasks.map((task, i) => this.row(task, i, planned)));
    }
    ui.undo.disabled = !this.history.canUndo;
    ui.redo.disabled = !this.history.canRedo;
    ui.play.disabled = this.planning || tasks.length === 0;
    ui.play.textContent = this.planning ? 'Planning…' : this.summary && this.stale ? 'Play scene (edited)' : 'Play scene';
    for (const b of ui.exports) b.disabled = this.planning || tasks.length === 0;
    ui.message.textContent = this.message ?? '';
    ui.message.hidden = this.message === null;
    this.layer.draw(tasks, this.selected);
    if (!planned) this.timeline.show(null);
    else if (this.timeline.view === null) this.timeline.show(planned);
  }

  private row(task: SceneTask, i: number, planned: SceneSummary | null): HTMLLIElement {
    const kind = taskKind(task);
    const item = el('li', { className: `scene-task ${kind}`, draggable: true, tabIndex: 0 });
    item.dataset['testid'] = 'scene-task';
    item.dataset['index'] = String(i);
    item.setAttribute('aria-selected', String(this.selected === i));
    const grip = el('span', { className: 'grip', textContent: '⠿', title: 'Drag to reorder (or Alt+↑/↓)' });
    const what = el('span', { className: 'what', textContent: `${i + 1}. ${describeTask(task)}` });
    const remove = button('×', 'scene-task-remove', `Remove task ${i + 1}`, 'clip-remove');
    remove.setAttribute('aria-label', `Remove task ${i + 1}`);
    remove.addEventListener('click', (e) => {
      e.stopPropagation();
      this.remove(i);
    });
    item.append(grip, what, remove);
    const plan = planned?.tasks[i];
    if (plan) {
      const parts = [`frames ${plan.from}–${plan.to - 1}`];
      if (plan.mean_deviation_cm !== null) parts.push(`mean ${plan.mean_deviation_cm.toFixed(1)} cm off the path`);
      if (plan.reach) parts.push(plan.reach.error_mm !== null ? `reached, ${plan.reach.error_mm.toFixed(1)} mm, ${plan.reach.hand ?? ''} hand` : plan.reach.result);
      const result = el('span', { className: 'result', textContent: parts.join(' · ') });
      result.dataset['testid'] = 'scene-task-result';
      if (plan.notes.length > 0) result.title = plan.notes.join('\n');
      item.append(result);
    }
    item.addEventListener('click', () => this.select(this.selected === i ? null : i));
    item.addEventListener('keydown', (e) => {
      if (e.altKey && (e.key === 'ArrowUp' || e.key === 'ArrowDown')) {
        e.preventDefault();
        this.move(i, i + (e.key === 'ArrowUp' ? -1 : 1));
      } else if (e.key === 'Enter' || e.key === ' ') {
        e.preventDefault();
        this.select(this.selected === i ? null : i);
      }
    });
    item.addEventListener('dragstart', (e) => {
      this.dragFrom = i;
      e.dataTransfer?.setData(TASK_MIME, String(i));
      if (e.dataTransfer) e.dataTransfer.effectAllowed = 'move';
    });
    item.addEventListener('dragover', (e) => {
      if (this.dragFrom === null) return;
      e.preventDefault();
      e.stopPropagation();
      if (e.dataTransfer) e.dataTransfer.dropEffect = 'move';
      item.classList.add('drop-here');
    });
    item.addEventListener('dragleave', () => item.classList.remove('drop-here'));
    item.addEventListener('drop', (e) => {
      if (this.dragFrom === null) return;
      e.preventDefault();
      e.stopPropagation();
      const from = this.dragFrom;
      this.dragFrom = null;
      this.move(from, i);
    });
    item.addEventListener('dragend', () => (this.dragFrom = null));
    return item;
  }
}
