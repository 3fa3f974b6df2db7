/**
 * Over the 3D view while a transition plays: which clips and frames it joins, its distance, a
 * strip of its three parts (source clip · blend · target clip) with the playhead, and a
 * "blending" badge lit during the blended frames.
 */

import type { TransitionPlayback } from './inspector/inspector';

/** Kovar's blend weight of the source clip at blended frame p of k (docs/algorithms §3). */
function alpha(p: number, k: number): number {
  const t = (p + 1) / k;
  return 2 * t * t * t - 3 * t * t + 1;
}

export class TransitionOverlay {
  private readonly root = document.createElement('div');
  private readonly title = document.createElement('div');
  private readonly badge = document.createElement('span');
  private readonly strip = document.createElement('div');
  private readonly head = document.createElement('i');
  private readonly now = document.createElement('div');
  private readonly parts = {
    before: document.createElement('span'),
    blend: document.createElement('span'),
    after: document.createElement('span'),
  };
  private playback: TransitionPlayback | null = null;
  private shownFrame = -1;

  constructor(container: HTMLElement) {
    this.root.className = 'transition-overlay';
    this.root.dataset['testid'] = 'transition-overlay';
    this.root.hidden = true;
    this.title.className = 'to-title';
    this.badge.className = 'to-badge';
    this.badge.textContent = 'blending';
    this.strip.className = 'to-strip';
    this.parts.before.className = 'to-part';
    this.parts.blend.className = 'to-part to-blend';
    this.parts.after.className = 'to-part';
    this.head.className = 'to-head';
    this.strip.append(this.parts.before, this.parts.blend, this.parts.after, this.head);
    this.now.className = 'to-now';
    const top = document.createElement('div');
    top.className = 'to-top';
    top.append(this.title, this.badge);
    this.root.append(top, this.strip, this.now);
    container.append(this.root);
  }

  show(p: TransitionPlayback): void {
    this.playback = p;
    this.shownFrame = -1;
    const { info } = p;
    const before = info.blend_start;
    const blend = info.blend_end - info.blend_start;
    const after = info.frames - info.blend_end;
    this.title.replaceChildren();
    const a = document.createElement('b');
    a.textContent = p.fromName;
    a.style.color = p.fromColor;
    const b = document.createElement('b');
    b.textContent = p.toName;
    b.style.color = p.toColor;
    this.title.append(
      `Transition #${p.index}: `,
      a,
      ` frame ${info.i} → `,
      b,
      ` frame ${info.j} · ${info.rms_cm.toFixed(2)} cm RMS`,
    );
    const set = (el: HTMLElement, frames: number, text: string, color: string | null): void => {
      el.style.flexGrow = String(Math.max(frames, 0.0001));
      el.textContent = frames >= 4 ? text : '';
      el.title = text;
      if (color) el.style.background = color;
    };
    set(this.parts.before, before, `${p.fromName} (${before} frames)`, p.fromColor);
    set(this.parts.blend, blend, `blend (${blend})`, null);
    set(this.parts.after, after, `${p.toName} (${after} frames)`, p.toColor);
    this.root.hidden = false;
  }

  hide(): void {
    this.playback = null;
    this.root.hidden = true;
  }

  /** Whether `frame` (of the transition's motion) is a blended frame. */
  inBlend(frame: number): boolean {
    const info = this.playback?.info;
    return !!info && frame >= info.blend_start && frame < info.blend_end;
  }

  /** Moves the playhead to `cursor` (fractional frame) and says what frame `frame` shows. */
  update(cursor: number, frame: number): void {
    const p = this.playback;
    if (!p) return;
    const { info } = p;
    this.head.style.left = `${(Math.min(cursor, info.frames - 1) / Math.max(1, info.frames - 1)) * 100}%`;
    if (frame === this.shownFrame) return;
    this.shownFrame = frame;
    const blending = this.inBlend(frame);
    this.badge.classList.toggle('on', blending);
    this.root.classList.toggle('blending', blending);
    const k = info.blend_end - info.blend_start;
    if (frame < info.blend_start) {
      this.now.textContent = `${p.fromName} frame ${info.i - info.blend_start + frame}`;
    } else if (blending) {
      const q = frame - info.blend_start;
      const w = alpha(q, k);
      this.now.textContent = `blend ${q + 1} of ${k}: ${p.fromName} ${info.i + q} × ${w.toFixed(2)} + ${p.toName} ${info.j - k + 1 + q} × ${(1 - w).toFixed(2)}`;
    } else {
      this.now.textContent = `${p.toName} frame ${info.j + 1 + frame - info.blend_end}`;
    }
  }
}
