/**
 * `window.__walkreach`: a small, read-only view of the page's state for the Playwright tests
 * (and for curious students in the devtools console). Tests assert on this, not on pixels.
 */

import type { ClipSource } from './library';

export interface WalkreachTestHooks {
  /** The core is up and the default library has been loaded (or failed to load). False while a
   *  crashed core restarts. */
  readonly ready: boolean;
  /** The library, in list order. `source`: 'default' (public/clips/) or 'user' (dropped/picked). */
  readonly clips: { name: string; frames: number; fps: number; source: ClipSource }[];
  /** The clip shown now (`clip` is its name; null before any), the whole frame shown, and
   *  whether it plays. */
  readonly current: { clip: string | null; frame: number; playing: boolean };
  /** Joint world positions of the current frame, flat: joints × (x, y, z), metres, Y up. */
  pose(): number[];
  /** Every error message shown in the error panel since the page loaded, oldest first. */
  readonly errors: string[];
  /** The panic message of the last core crash, or null if the core has not crashed. */
  readonly crashed: string | null;
  /** Asks the worker to call the core's `debug_panic()` (the crash path). */
  debugPanic(): void;
}

declare global {
  interface Window {
    __walkreach?: WalkreachTestHooks;
  }
}

export function expose(hooks: WalkreachTestHooks): void {
  window.__walkreach = hooks;
}
