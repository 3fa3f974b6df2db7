/**
 * The skeleton's roles (issue 12 §2): what the planners use of the skeleton shown — each arm's
 * FABRIK chain, each leg's thigh, shank, foot and toes, the bones that turn the head — found by
 * the core from the bones' names or the rest pose. The panel lists each limb's chain, colours
 * the mannequin by role on request, and lets the user pick the joint a limb is found from (the
 * wrist, the ankle, the head's top) where the core got it wrong. Picks are stored with the
 * skeleton in the page's library (and given to a restarted core again); a change to the graph's
 * skeleton rebuilds the graph (its feet plants depend on the legs).
 */

import type { CoreClient } from './core-client';
import type { RoleFound, RoleJoints, RolesReport, SkeletonInfo } from './core/types';
import type { Library, SkeletonEntry } from './library';
import { messageOf } from './util';

/** A limb the user can pick: its field in `RoleJoints` and `RolesReport`, and its words. */
interface Limb {
  pick: keyof RoleJoints;
  found: 'left_arm' | 'right_arm' | 'left_leg' | 'right_leg' | 'head';
  label: string;
  /** What the picked joint is. */
  joint: string;
  colour: number;
}

const LIMBS: Limb[] = [
  { pick: 'left_wrist', found: 'left_arm', label: 'Left arm', joint: 'wrist', colour: 0x3f7fe0 },
  { pick: 'right_wrist', found: 'right_arm', label: 'Right arm', joint: 'wrist', colour: 0xe0533f },
  { pick: 'left_ankle', found: 'left_leg', label: 'Left leg', joint: 'ankle', colour: 0x2bb3a3 },
  { pick: 'right_ankle', found: 'right_leg', label: 'Right leg', joint: 'ankle', colour: 0xf0902a },
  { pick: 'head_top', found: 'head', label: 'Head', joint: 'head top', colour: 0x58b24a },
];
/** The three spine bones of the arms' chains. */
const SPINE_COLOUR = 0xe3c23a;

/** What the browser tests read (`window.__walkreach.roles`). */
export interface RolesStateView {
  /** The page key of the skeleton shown, or null, and its joint names. */
  skeletonKey: number | null;
  joints: string[];
  report: RolesReport | null;
  colouring: boolean;
  /** Bones the mannequin shows in role colours now. */
  colouredBones: number;
  /** The mannequin's limbs drawn as left, right and centre in its own colours. */
  sides: { left: number; right: number; centre: number };
  /** The message shown (a refused pick), or null. */
  error: string | null;
}

export interface RolesHost {
  client: CoreClient;
  library: Library;
  /** Colours the mannequin of `skeleton` by role (null: its own colours). */
  setRoleColours(skeleton: SkeletonInfo, colours: ReadonlyMap<number, number> | null): void;
  colouredBones(): number;
  /** The mannequin's limbs by side (their own colours). */
  sides(): { left: number; right: number; centre: number };
  /** The picks of skeleton `entry` changed (the graph on it must be built again). */
  rolesChanged(entry: SkeletonEntry): void;
}

const byId = <T extends HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`missing #${id}`);
  return el as T;
};

export class RolesPanel {
  private readonly ui = {
    skeleton: byId<HTMLSpanElement>('roles-skeleton'),
    rows: byId<HTMLDivElement>('roles-rows'),
    colour: byId<HTMLInputElement>('roles-colour'),
    message: byId<HTMLParagraphElement>('roles-message'),
  };
  private entry: SkeletonEntry | null = null;
  private report: RolesReport | null = null;
  private error: string | null = null;
  /** Bumped per request: a reply for a skeleton no longer shown is dropped. */
  private generation = 0;

  constructor(private readonly host: RolesHost) {
    this.ui.colour.addEventListener('change', () => this.applyColours());
  }

  /** The roles of the skeleton shown (fetched from the core). */
  async show(entry: SkeletonEntry | null): Promise<void> {
    if (entry === this.entry && this.report) return;
    this.entry = entry;
    this.report = null;
    this.error = null;
    const generation = ++this.generation;
    this.render();
    if (!entry) return;
    try {
      const report = await this.host.client.roles(entry.coreId);
      if (generation !== this.generation) return;
      this.report = report;
    } catch (thrown) {
      if (generation !== this.generation) return;
      this.error = `The roles could not be read: ${messageOf(thrown)}`;
    }
    this.render();
  }

  /** Picks `joint` for `limb` (null: found from the names and the rest pose again). */
  async pick(limb: keyof RoleJoints, joint: number | null): Promise<void> {
    const entry = this.entry;
    if (!entry) return;
    const picked: RoleJoints = { ...(entry.roles ?? emptyPicks()), [limb]: joint };
    const generation = ++this.generation;
    try {
      const report = await this.host.client.roles(entry.coreId, picked);
      if (generation !== this.generation) return;
      entry.roles = report.picked;
      this.report = report;
      this.error = null;
      this.host.rolesChanged(entry);
    } catch (thrown) {
      if (generation !== this.generation) return;
      // The core refused the pick and changed nothing: the panel keeps what it had.
      this.error = messageOf(thrown);
    }
    this.render();
  }

  /** The core was restarted: give it the picks again, skeleton by skeleton. */
  async coreRestarted(): Promise<void> {
    for (const s of this.host.library.skeletons) {
      if (s.roles) await this.host.client.roles(s.coreId, s.roles);
    }
    const entry = this.entry;
    this.entry = null;
    await this.show(entry);
  }

  get state(): RolesStateView {
    return {
      skeletonKey: this.entry?.key ?? null,
      joints: [...(this.entry?.info.joints ?? [])],
      report: this.report ? structuredClone(this.report) : null,
      colouring: this.ui.colour.checked,
      colouredBones: this.host.colouredBones(),
      sides: this.host.sides(),
      error: this.error,
    };
  }

  private render(): void {
    const { ui, entry, report } = this;
    ui.skeleton.textContent = entry ? entry.info.name || entry.file.name : '';
    ui.rows.replaceChildren();
    ui.message.hidden = this.error === null;
    ui.message.textContent = this.error ?? '';
    if (!entry || !report) {
      this.applyColours();
      return;
    }
    const names = entry.info.joints;
    for (const limb of LIMBS) {
      const found: RoleFound = report[limb.found];
      const row = document.createElement('div');
      row.className = 'roles-row';
      row.dataset['testid'] = `role-${limb.pick}`;
      const swatch = document.createElement('span');
      swatch.className = 'roles-swatch';
      swatch.style.background = `#${limb.colour.toString(16).padStart(6, '0')}`;
      const label = document.createElement('label');
      label.textContent = `${limb.label}, ${limb.joint} `;
      const select = document.createElement('select');
      select.setAttribute('aria-label', `${limb.label}: the joint at the ${limb.joint}`);
      select.dataset['testid'] = `role-pick-${limb.pick}`;
      const auto = document.createElement('option');
      auto.value = '';
      const picked = report.picked[limb.pick];
      auto.textContent = picked === null && found.key !== null ? `${names[found.key]} (found)` : 'find it';
      select.append(auto);
      names.forEach((name, joint) => {
        if (joint === 0) return;
        const option = document.createElement('option');
        option.value = String(joint);
        option.textContent = name;
        select.append(option);
      });
      select.value = picked === null ? '' : String(picked);
      select.addEventListener('change', () => void this.pick(limb.pick, select.value === '' ? null : Number(select.value)));
      label.append(select);
      const chain = document.createElement('p');
      chain.className = found.error ? 'roles-chain roles-missing' : 'roles-chain muted';
      chain.textContent = found.error ?? found.joints.map((j) => names[j]).join(' → ');
      row.append(swatch, label, chain);
      ui.rows.append(row);
    }
    this.applyColours();
  }

  /** The mannequin in role colours when the switch is on: the arms' spine, each limb. */
  private applyColours(): void {
    const { entry, report } = this;
    if (!entry) return;
    if (!this.ui.colour.checked || !report) {
      this.host.setRoleColours(entry.info, null);
      return;
    }
    const colours = new Map<number, number>();
    for (const limb of LIMBS) {
      const joints = report[limb.found].joints;
      const arm = limb.found === 'left_arm' || limb.found === 'right_arm';
      joints.forEach((j, i) => colours.set(j, arm && i < 3 ? SPINE_COLOUR : limb.colour));
    }
    this.host.setRoleColours(entry.info, colours);
  }
}

function emptyPicks(): RoleJoints {
  return { left_wrist: null, right_wrist: null, left_ankle: null, right_ankle: null, head_top: null };
}
