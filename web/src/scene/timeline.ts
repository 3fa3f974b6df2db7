/**
 * The scene's timeline under the player (issue 14 §1): one band per task, as long as its
 * frames, and inside it the pieces its motion is made of — clip pieces in their clip's colour
 * (the inspector's), transitions dark, the reach teal — as the core's plan lists them (`SceneTaskPlan.pieces`). A click on a piece, or
 * on a task's label, puts the player at its first frame; the playhead follows playback.
 */

import type { SceneSummary } from '../core/types';
import { clipColor } from '../inspector/colors';

/** What the tests read of the timeline drawn. */
export interface TimelineView {
  frames: number;
  tasks: { kind: string; from: number; to: number; pieces: number }[];
}

const TASK_COLORS: Record<string, string> = { walk: '#2f6fde', reach: '#0e8a7e', stand: '#7d8590' };

export class Timeline {
  private summary: SceneSummary | null = null;
  private readonly head: HTMLDivElement;
  private readonly track: HTMLDivElement;
  private readonly bands: HTMLDivElement;

  constructor(
    private readonly root: HTMLElement,
    private readonly seek: (frame: number) => void,
  ) {
    root.classList.add('scene-timeline');
    this.track = document.createElement('div');
    this.track.className = 'timeline-track';
    this.bands = document.createElement('div');
    this.bands.className = 'timeline-bands';
    this.head = document.createElement('div');
    this.head.className = 'timeline-head';
    this.head.dataset['testid'] = 'timeline-head';
    this.track.append(this.bands, this.head);
    root.replaceChildren(this.track);
    root.hidden = true;
  }

  get view(): TimelineView | null {
    const s = this.summary;
    if (!s) return null;
    return { frames: s.frames, tasks: s.tasks.map((t) => ({ kind: t.kind, from: t.from, to: t.to, pieces: t.pieces.length })) };
  }

  /** Draws the timeline of a planned scene (null: hides it). */
  show(summary: SceneSummary | null): void {
    this.summary = summary;
    this.root.hidden = summary === null || summary.frames === 0;
    if (!summary || summary.frames === 0) {
      this.bands.replaceChildren();
      return;
    }
    const share = (frames: number) => `${(100 * frames) / summary.frames}%`;
    const seconds = (frame: number) => (frame / summary.fps).toFixed(2);
    this.bands.replaceChildren(
      ...summary.tasks.map((task, i) => {
        const band = document.createElement('div');
        band.className = `timeline-task ${task.kind}`;
        band.dataset['testid'] = 'timeline-task';
        band.style.width = share(task.to - task.from);
        band.style.setProperty('--task', TASK_COLORS[task.kind] ?? '#888');
        const label = document.createElement('button');
        label.type = 'button';
        label.className = 'timeline-label';
        label.textContent = `${i + 1} ${task.kind}`;
        label.title = `Task ${i + 1}, ${task.kind}: frames ${task.from}–${task.to - 1} (${seconds(task.from)}–${seconds(task.to)} s)`;
        label.addEventListener('click', () => this.seek(task.from));
        const pieces = document.createElement('div');
        pieces.className = 'timeline-pieces';
        const length = Math.max(1, task.to - task.from);
        for (const piece of task.pieces) {
          const b = document.createElement('button');
          b.type = 'button';
          b.className = `timeline-piece ${piece.kind}`;
          b.dataset['testid'] = 'timeline-piece';
          b.dataset['from'] = String(piece.from);
          b.style.width = `${(100 * (piece.to - piece.from)) / length}%`;
          // A clip piece in its clip's colour, as the inspector's graph draws the clip.
          if (piece.kind === 'clip' && piece.clip !== null) b.style.background = clipColor(piece.clip);
          const of = piece.source ? `, its frames ${piece.source[0]}–${piece.source[1] - 1}` : '';
          b.title = `${piece.label}${of}: frames ${piece.from}–${piece.to - 1} of the scene (${seconds(piece.from)}–${seconds(piece.to)} s)`;
          b.setAttribute('aria-label', b.title);
          b.addEventListener('click', () => this.seek(piece.from));
          pieces.append(b);
        }
        band.append(label, pieces);
        return band;
      }),
    );
  }

  /** Moves the playhead to `frame` of the scene's motion (the player shows it). */
  setFrame(frame: number | null): void {
    const s = this.summary;
    if (!s || frame === null || s.frames === 0) {
      this.head.hidden = true;
      return;
    }
    this.head.hidden = false;
    this.head.style.left = `${(100 * Math.min(frame, s.frames)) / s.frames}%`;
  }
}
