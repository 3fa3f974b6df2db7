/**
 * The guided tour (issue 13 §5): on a first visit (and from the "?" button), a card walks
 * through the stages of both planners in the order the data flows — clips, distance, minima,
 * graph and pruning, path, search, placement, FABRIK — each step opening the view it talks
 * about and naming where the method comes from. Skippable; that it was seen is kept in the
 * browser (localStorage), so it does not come back on reload.
 *
 * The steps only open views; what they show is the page's own (the tour holds no data).
 */

import { byId } from './util';

/** Where the tour's "seen" mark is kept. */
export const TOUR_KEY = 'walkreach.tour';

export interface TourStep {
  title: string;
  /** Where the method comes from (papers, and the project's notes). */
  source: string;
  text: string;
  /** Opens the view the step talks about. */
  open(): void;
}

/** What the tests read (`window.__walkreach.tour`). */
export interface TourState {
  open: boolean;
  /** The step shown (0-based), its title, and how many there are. */
  step: number;
  title: string;
  steps: number;
}

export class Tour {
  private step = 0;
  private readonly ui = {
    root: byId<HTMLDivElement>('tour'),
    count: byId<HTMLSpanElement>('tour-count'),
    title: byId<HTMLHeadingElement>('tour-title'),
    source: byId<HTMLParagraphElement>('tour-source'),
    text: byId<HTMLParagraphElement>('tour-text'),
    back: byId<HTMLButtonElement>('tour-back'),
    next: byId<HTMLButtonElement>('tour-next'),
    skip: byId<HTMLButtonElement>('tour-skip'),
    open: byId<HTMLButtonElement>('tour-open'),
  };

  constructor(private readonly steps: TourStep[]) {
    this.ui.back.addEventListener('click', () => this.show(this.step - 1));
    this.ui.next.addEventListener('click', () => (this.step + 1 < this.steps.length ? this.show(this.step + 1) : this.close()));
    this.ui.skip.addEventListener('click', () => this.close());
    this.ui.open.addEventListener('click', () => this.start());
    document.addEventListener('keydown', (event) => {
      if (event.key === 'Escape' && !this.ui.root.hidden) this.close();
    });
  }

  get state(): TourState {
    return { open: !this.ui.root.hidden, step: this.step, title: this.steps[this.step]?.title ?? '', steps: this.steps.length };
  }

  /** Starts the tour on a first visit (nothing kept says it was seen). */
  startIfNew(): void {
    let seen = false;
    try {
      seen = localStorage.getItem(TOUR_KEY) === 'seen';
    } catch {
      // Storage refused (a private window): show it, once per page.
    }
    if (!seen) this.start();
  }

  start(): void {
    this.ui.root.hidden = false;
    this.show(0);
  }

  close(): void {
    this.ui.root.hidden = true;
    try {
      localStorage.setItem(TOUR_KEY, 'seen');
    } catch {
      // (Then it comes back on the next visit.)
    }
  }

  show(index: number): void {
    const step = this.steps[Math.max(0, Math.min(index, this.steps.length - 1))]!;
    this.step = this.steps.indexOf(step);
    this.ui.count.textContent = `${this.step + 1} of ${this.steps.length}`;
    this.ui.title.textContent = step.title;
    this.ui.source.textContent = step.source;
    this.ui.text.textContent = step.text;
    this.ui.back.disabled = this.step === 0;
    this.ui.next.textContent = this.step + 1 < this.steps.length ? 'Next' : 'Finish';
    step.open();
  }
}
