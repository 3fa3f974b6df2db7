/**
 * What the page keeps across reloads (issue 14 §2), in the browser's IndexedDB (through
 * idb-keyval): the files the user dropped, as they were read (their text, capture rate, units,
 * the roles picked by hand on their skeletons), and the current scene as its file text. Nothing else: the default library comes from the
 * server each time, and the graph is rebuilt from the scene's settings.
 *
 * Writes happen after each change; a failed write (private windows, a full disk) is reported
 * once in words and the page goes on without persistence. "Start fresh" clears it all.
 */

import { createStore, del, get, set, type UseStore } from 'idb-keyval';
import type { RoleJoints } from '../core/types';

/** A file of the user's library, enough to read it again as it was read. */
export interface StoredFile {
  name: string;
  kind: 'asf' | 'amc' | 'bvh';
  text: string;
  /** An AMC's capture rate. */
  fps: number | null;
  /** A BVH file's length unit as it was read ("cm", "m", "in", "cmu"). */
  units: string | null;
  /** An AMC's skeleton: the name of its ASF among the stored files. */
  skeleton: string | null;
  /** An ASF's (or a BVH skeleton's) joints picked by hand for its roles, if any. */
  roles?: RoleJoints;
}

/** The layout of what is stored; a page that finds another layout starts fresh (and says so). */
export const STORE_LAYOUT = 1;

interface Stored {
  layout: number;
  files: StoredFile[];
}

const KEYS = { library: 'library', scene: 'scene' } as const;

export class PageStore {
  private readonly store: UseStore | null;
  private failed: string | null = null;

  constructor(private readonly onFailure: (message: string) => void) {
    let store: UseStore | null = null;
    try {
      store = typeof indexedDB === 'undefined' ? null : createStore('walkreach', 'page');
    } catch (thrown) {
      this.fail(thrown);
    }
    this.store = store;
  }

  /** Whether the browser keeps what this page stores. */
  get available(): boolean {
    return this.store !== null && this.failed === null;
  }

  private fail(thrown: unknown): void {
    if (this.failed !== null) return;
    this.failed = thrown instanceof Error ? thrown.message : String(thrown);
    this.onFailure(`This browser does not keep the page's state (IndexedDB: ${this.failed}): a reload starts fresh.`);
  }

  async loadFiles(): Promise<StoredFile[]> {
    if (!this.store) return [];
    try {
      const stored = await get<Stored>(KEYS.library, this.store);
      if (!stored) return [];
      if (stored.layout !== STORE_LAYOUT || !Array.isArray(stored.files)) return [];
      return stored.files;
    } catch (thrown) {
      this.fail(thrown);
      return [];
    }
  }

  async saveFiles(files: StoredFile[]): Promise<void> {
    if (!this.available) return;
    try {
      await set(KEYS.library, { layout: STORE_LAYOUT, files } satisfies Stored, this.store!);
    } catch (thrown) {
      this.fail(thrown);
    }
  }

  /** The scene file text stored last, or null. */
  async loadScene(): Promise<string | null> {
    if (!this.store) return null;
    try {
      const text = await get<string>(KEYS.scene, this.store);
      return typeof text === 'string' ? text : null;
    } catch (thrown) {
      this.fail(thrown);
      return null;
    }
  }

  async saveScene(text: string): Promise<void> {
    if (!this.available) return;
    try {
      await set(KEYS.scene, text, this.store!);
    } catch (thrown) {
      this.fail(thrown);
    }
  }

  /** Forgets everything stored ("Start fresh"). */
  async clear(): Promise<void> {
    if (!this.store) return;
    try {
      await del(KEYS.library, this.store);
      await del(KEYS.scene, this.store);
    } catch (thrown) {
      this.fail(thrown);
    }
  }
}
