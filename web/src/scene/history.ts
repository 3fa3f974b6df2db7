/**
 * Undo and redo for the scene (issue 14 §1): every edit of the scene is a new state pushed
 * here, and Ctrl+Z / Ctrl+Shift+Z walk back and forth through them. States are whole values
 * (a scene is small: a few tasks of a few hundred points), never mutated once pushed, so undo
 * is a pointer move and cannot drift from what was shown.
 */

/** The states kept at most; the oldest go first. */
export const HISTORY_LIMIT = 200;

export class History<T> {
  private states: T[];
  private at = 0;

  constructor(initial: T) {
    this.states = [initial];
  }

  get current(): T {
    return this.states[this.at]!;
  }

  get canUndo(): boolean {
    return this.at > 0;
  }

  get canRedo(): boolean {
    return this.at < this.states.length - 1;
  }

  /** How many states back and forward there are (the page shows it beside the buttons). */
  get depth(): { back: number; forward: number } {
    return { back: this.at, forward: this.states.length - 1 - this.at };
  }

  /** Makes `state` the current one; the states undone before it are dropped (a new edit after
   *  an undo starts a new branch, as in every editor). */
  push(state: T): void {
    this.states = this.states.slice(0, this.at + 1);
    this.states.push(state);
    if (this.states.length > HISTORY_LIMIT) this.states.shift();
    this.at = this.states.length - 1;
  }

  /** Replaces the current state without a step of its own (a live drag: only where it was let
   *  go becomes a step). */
  replace(state: T): void {
    this.states[this.at] = state;
  }

  undo(): T | null {
    if (!this.canUndo) return null;
    this.at -= 1;
    return this.current;
  }

  redo(): T | null {
    if (!this.canRedo) return null;
    this.at += 1;
    return this.current;
  }
}
