/**
 * The manipulation planner's page (the paper's §4.2): a target on a pedestal that the user drags
 * (a translate gizmo) or types; "Walk and reach" plans a walk to it — along the drawn path if
 * there is one, else straight toward it — and FABRIK places the hand at the walk's candidate
 * placements until one converges. Shown on the floor: the approach, every candidate placement
 * FABRIK was tried at (green: converged, amber: converged but refused for leaning, red: failed), the chosen one, and the reach range (where
 * the chain root must stand for the target to be within Σd). The arm chain is highlighted in the
 * solved pose.
 *
 * It lives inside the locomotion planner's panel and plans through it (WalkTool.attachReach):
 * one queue, one walk shown, one download.
 */

import * as THREE from 'three';
import type { ReachCandidate, ReachParamsIn, ReachPlan, WalkPlan } from '../core/types';
import { POSE_STRIDE } from '../core/types';
import type { Viewer } from '../viewer';
import type { WalkTool } from '../walk/walk-tool';
import { FabrikSteps, type ConstraintsDrawn } from './fabrik-steps';

/** What the browser tests read (`window.__walkreach.reach`). */
export interface ReachStateView {
  enabled: boolean;
  target: [number, number, number];
  hand: ReachParamsIn['hand'];
  /** The last walk-and-reach's `reach` part (null before one, or after a plain walk). */
  result: ReachPlan | null;
  /** The hand's world position in the motion's last frame (from the pose buffer shown). */
  handFinal: [number, number, number] | null;
  /** |handFinal − target| in mm. */
  handErrorMm: number | null;
  /** The teaching view: the FABRIK step shown (index into result.trace), or null when off. */
  step: number | null;
  /** The joint constraints drawn at that step (null with no step, or at a forward pass), and
   *  their caption. */
  constraints: ConstraintsDrawn | null;
  constraintsCaption: string;
  /** Whether the character is drawn faint (while a step is shown). */
  characterGhosted: boolean;
  /** The candidate dots drawn now, by colour: accepted (green), converged but refused for
   *  leaning (amber), failed (red). */
  dots: Record<DotKind, number>;
}

type DotKind = 'accepted' | 'refused' | 'failed';

/** How a candidate placement is drawn: green where it counts, amber where FABRIK converged
 *  but only by turning the thorax more than the core allows (refused), red where it failed. */
function dotKind(c: ReachCandidate): DotKind {
  if (c.accepted) return 'accepted';
  return c.status === 'Converged' ? 'refused' : 'failed';
}

const COLORS = { ok: 0x3fb950, refused: 0xd29922, fail: 0xf85149, chosen: 0xffd33d, chain: 0x58a6ff, target: 0xff9f1c };

function el<K extends keyof HTMLElementTagNameMap>(tag: K, props: Partial<HTMLElementTagNameMap[K]> = {}): HTMLElementTagNameMap[K] {
  return Object.assign(document.createElement(tag), props);
}

export class ReachTool {
  private enabled = false;
  private target: [number, number, number] = [0.5, 1.0, 3.0];
  private hand: ReachParamsIn['hand'] = 'auto';
  private result: ReachPlan | null = null;
  private dots: Record<DotKind, number> = { accepted: 0, refused: 0, failed: 0 };
  private handFinal: [number, number, number] | null = null;
  private fps = 30;
  /** The FABRIK step the teaching view shows, or null. */
  private step: number | null = null;
  private readonly stepGroup = new THREE.Group();
  private readonly steps = new FabrikSteps(this.stepGroup);

  private readonly group = new THREE.Group();
  private readonly marker = new THREE.Group();
  private readonly sphere: THREE.Mesh;
  private readonly pedestal: THREE.Mesh;
  private readonly overlay = new THREE.Group();
  private readonly ui: {
    enable: HTMLInputElement;
    xyz: HTMLInputElement[];
    hand: HTMLSelectElement;
    go: HTMLButtonElement;
    message: HTMLParagraphElement;
    stats: HTMLDListElement;
    teach: HTMLDivElement;
    prev: HTMLButtonElement;
    next: HTMLButtonElement;
    stepLabel: HTMLSpanElement;
    constraints: HTMLParagraphElement;
  };

  constructor(
    private readonly viewer: Viewer,
    private readonly walk: WalkTool,
    panel: HTMLElement,
    /** Pauses the walk shown at a frame (the step view holds the character at the frame of its
     *  step: the walk's own pose at the placement for the start, the reach held after). */
    private readonly holdAt: (frame: number) => void,
  ) {
    this.sphere = new THREE.Mesh(
      new THREE.SphereGeometry(0.04, 24, 16),
      new THREE.MeshStandardMaterial({ color: COLORS.target, emissive: 0x552200 }),
    );
    this.pedestal = new THREE.Mesh(
      new THREE.CylinderGeometry(0.12, 0.16, 1, 24),
      new THREE.MeshStandardMaterial({ color: 0x8b949e, roughness: 0.8 }),
    );
    this.pedestal.receiveShadow = true;
    this.pedestal.castShadow = true;
    this.marker.add(this.sphere);
    this.group.add(this.marker, this.pedestal, this.overlay, this.stepGroup);
    this.group.visible = false;
    viewer.add(this.group);
    const gizmo = viewer.attachGizmo(
      this.marker,
      () => this.fromMarker(),
      () => {
        this.targetChanged();
        if (this.enabled) void this.plan();
      },
    );
    gizmo.enabled = false;
    gizmo.getHelper().visible = false;

    const section = el('section', { className: 'reach-section' });
    section.dataset['testid'] = 'reach-section';
    section.append(el('h3', { textContent: 'Reach' }));
    const enableLabel = el('label', { className: 'reach-enable' });
    const enable = el('input', { type: 'checkbox' });
    enable.dataset['testid'] = 'reach-enable';
    enableLabel.append(enable, ' Walk, then reach the target');
    section.append(enableLabel);
    const row = el('div', { className: 'reach-target' });
    const xyz = ['x', 'y', 'z'].map((axis, i) => {
      const label = el('label', { textContent: `${axis} ` });
      const input = el('input', { type: 'number', step: '0.05', value: String(this.target[i]) });
      input.dataset['testid'] = `reach-${axis}`;
      input.addEventListener('change', () => {
        this.target[i] = Number(input.value);
        this.placeMarker();
        this.targetChanged();
        if (this.enabled) void this.plan();
      });
      label.append(input);
      row.append(label);
      return input;
    });
    row.append(' m');
    section.append(row);
    const handLabel = el('label', { textContent: 'Hand ' });
    const hand = el('select');
    for (const h of ['auto', 'left', 'right']) hand.append(el('option', { value: h, textContent: h }));
    hand.addEventListener('change', () => {
      this.hand = hand.value as ReachParamsIn['hand'];
      this.targetChanged();
      if (this.enabled) void this.plan();
    });
    handLabel.append(hand);
    const go = el('button', { type: 'button', className: 'button primary small', textContent: 'Walk and reach' });
    go.dataset['testid'] = 'reach-go';
    go.addEventListener('click', () => {
      this.setEnabled(true);
      void this.plan();
    });
    const actions = el('div', { className: 'reach-actions' });
    actions.append(handLabel, go);
    section.append(actions);
    const message = el('p', { className: 'reach-message' });
    message.dataset['testid'] = 'reach-message';
    const stats = el('dl', { className: 'walk-stats' });
    stats.dataset['testid'] = 'reach-stats';
    // Teaching: FABRIK at the placement, one pass at a time.
    const teach = el('div', { className: 'reach-teach' });
    teach.dataset['testid'] = 'reach-teach';
    const prev = el('button', { type: 'button', className: 'button small', textContent: '◀ Pass' });
    const next = el('button', { type: 'button', className: 'button small', textContent: 'Pass ▶' });
    prev.dataset['testid'] = 'reach-prev';
    next.dataset['testid'] = 'reach-next';
    const stepLabel = el('span', { className: 'reach-step' });
    stepLabel.dataset['testid'] = 'reach-step';
    prev.addEventListener('click', () => this.showStep(this.step === null ? 0 : this.step - 1));
    next.addEventListener('click', () => this.showStep(this.step === null ? 0 : this.step + 1));
    const frame = el('button', { type: 'button', className: 'button small', textContent: 'Close up' });
    frame.dataset['testid'] = 'reach-frame';
    frame.title = 'Bring the camera to the arm, seen from the side of the reach';
    frame.addEventListener('click', () => this.frameArm());
    const constraints = el('p', { className: 'reach-constraints' });
    constraints.dataset['testid'] = 'reach-constraints';
    teach.append(
      el('strong', { textContent: 'FABRIK step by step ' }),
      prev,
      next,
      frame,
      stepLabel,
      constraints,
      el('p', {
        className: 'explain',
        innerHTML:
          'At each pose the joints\' limits are drawn where they act: the <b>shoulder\'s cone</b> (green) holds the ' +
          'upper arm — its semi-axes are the limits of the arm\'s two swing angles about its rest direction, in the ' +
          'collarbone\'s frame (Aristidou, Chrysanthou &amp; Lasenby 2016) — and the line from the shoulder is the upper ' +
          'arm, green inside, amber on the boundary; the <b>elbow\'s hinge</b> (blue) turns the forearm about one axis, ' +
          'and the blue fan is its range; the white line is the forearm now. (The notes ' +
          '<a class="notes-link" href="algorithms.html#s17" target="_blank" rel="noopener">§17</a>.)',
      }),
    );
    teach.hidden = true;
    section.append(message, stats, teach);
    section.append(
      el('p', {
        className: 'explain',
        innerHTML:
          'Drag the orange target (or type it). The walk goes along your path, or straight toward the target. ' +
          'While the locomotion search runs, the end of every branch that brings the chain root (the hips) within ' +
          'the arm chain\'s length Σd of the target is a <b>candidate placement</b>: FABRIK tries the hand there ' +
          '(green dots: converged; amber: converged only by leaning the upper body too far, refused; red: failed). ' +
          'Where it converges the walk is complete; where it fails or is refused the search ' +
          'goes on. When the library can stand, only places where the body stands count, so the character stops to reach. ' +
          'The yellow ring is the chosen placement; the dashed circle is the <b>reach range</b>, where the root must ' +
          'stand at the target\'s height; the blue line is the arm chain root → spine → clavicle → shoulder → elbow → ' +
          'wrist → hand. (The paper\'s §4.2; Aristidou & Lasenby 2011; the project\'s notes ' +
          '<a class="notes-link" href="algorithms.html#s17" target="_blank" rel="noopener" data-testid="notes-s17">§17</a> and ' +
          '<a class="notes-link" href="algorithms.html#s18" target="_blank" rel="noopener" data-testid="notes-s18">§18</a>.)',
      }),
    );
    panel.append(section);
    enable.addEventListener('change', () => this.setEnabled(enable.checked));
    this.ui = { enable, xyz, hand, go, message, stats, teach, prev, next, stepLabel, constraints };
    this.gizmo = gizmo;
    walk.attachReach({
      request: () => (this.enabled ? { target: [...this.target], hand: this.hand } : null),
      result: (plan, poses, joints) => this.onResult(plan, poses, joints),
    });
    this.placeMarker();
    this.render();
  }

  private readonly gizmo: ReturnType<Viewer['attachGizmo']>;
  private readonly targetListeners: ((target: [number, number, number], hand: ReachParamsIn['hand']) => void)[] = [];

  /** Calls `listener` after the user moves the target (let go of the gizmo, typed) or picks a
   *  hand (the scene's task list follows the reach task being edited). */
  onTargetChange(listener: (target: [number, number, number], hand: ReachParamsIn['hand']) => void): void {
    this.targetListeners.push(listener);
  }

  private targetChanged(): void {
    for (const listener of this.targetListeners) listener([...this.target], this.hand);
  }

  /** The target and hand now. */
  get targetNow(): { target: [number, number, number]; hand: ReachParamsIn['hand'] } {
    return { target: [...this.target], hand: this.hand };
  }

  /** Puts a target up for editing (a reach task chosen in the scene), without planning. */
  setTarget(target: readonly [number, number, number], hand: ReachParamsIn['hand']): void {
    this.target = [target[0], target[1], target[2]];
    this.hand = hand;
    this.ui.hand.value = hand;
    this.ui.xyz.forEach((input, i) => (input.value = String(this.target[i])));
    this.placeMarker();
    this.setVisible(true);
  }

  get state(): ReachStateView {
    const t = this.target;
    const h = this.handFinal;
    return {
      enabled: this.enabled,
      target: [...t],
      hand: this.hand,
      result: this.result ? (JSON.parse(JSON.stringify(this.result)) as ReachPlan) : null,
      handFinal: h ? [...h] : null,
      handErrorMm: h ? Math.hypot(h[0] - t[0], h[1] - t[1], h[2] - t[2]) * 1000 : null,
      step: this.step,
      constraints: this.steps.constraints,
      constraintsCaption: this.steps.caption,
      characterGhosted: this.viewer.characterGhosted,
      dots: { ...this.dots },
    };
  }

  /**
   * The teaching view: shows FABRIK's chain after step `index` of the trace (clamped), in
   * magenta over the character — a forward pass puts the hand on the target and pulls the root
   * off its place, a backward pass puts the root back and the joints inside their limits (the
   * shoulder's cone and the elbow's hinge drawn at that pose: ./fabrik-steps.ts). `null` hides it.
   */
  showStep(index: number | null): void {
    const trace = this.result?.trace ?? [];
    const opening = this.step === null;
    this.step = index === null || trace.length === 0 ? null : Math.max(0, Math.min(trace.length - 1, index));
    if (opening && this.step !== null) this.frameArm();
    this.viewer.setCharacterGhost(this.step !== null);
    const r = this.result;
    if (r && this.step !== null) {
      const start = trace[this.step]!.kind === 'Start';
      this.holdAt(start ? Math.max(0, r.walk_frames - 1) : r.hold_from);
    }
    this.steps.show(this.step === null ? null : trace[this.step]!);
    this.renderTeach();
  }

  /** Brings the camera close to the arm of the step shown (or the first), seen from the side. */
  frameArm(): void {
    const r = this.result;
    const s = r?.trace[this.step ?? 0];
    if (!r || !s) return;
    const view = FabrikSteps.closeUp(s, r.target);
    this.viewer.frameSphere(view.centre, view.radius, view.from);
  }

  private renderTeach(): void {
    const trace = this.result?.trace ?? [];
    const ui = this.ui;
    ui.teach.hidden = trace.length === 0;
    ui.prev.disabled = this.step === null || this.step <= 0;
    ui.next.disabled = this.step !== null && this.step >= trace.length - 1;
    const s = this.step === null ? null : trace[this.step];
    ui.stepLabel.textContent = s
      ? ` ${this.step! + 1}/${trace.length}: ${s.label} — hand ${s.error_mm.toFixed(1)} mm from the target`
      : ` ${trace.length} steps: press Pass ▶ to start`;
    const moving = s && this.result?.on_the_move
      ? ' On the move: these are FABRIK\'s steps at the frame the hand arrives; the blue chain is the last frame it holds.'
      : '';
    ui.constraints.textContent = this.steps.caption + moving;
    ui.constraints.hidden = !this.steps.caption;
  }

  /** Shows the reach tool's 3D parts with the planner. */
  setVisible(visible: boolean): void {
    this.group.visible = visible && this.enabled;
    this.gizmo.enabled = visible && this.enabled;
    this.gizmo.getHelper().visible = visible && this.enabled;
  }

  setEnabled(on: boolean): void {
    this.enabled = on;
    this.ui.enable.checked = on;
    this.setVisible(this.walk.isOpen || on);
    this.render();
  }

  /** Sets the target (tests, the console) and plans the walk and reach; resolves when done. */
  async reachFor(target: [number, number, number], hand: ReachParamsIn['hand'] = 'auto'): Promise<void> {
    this.target = [Number(target[0]), Number(target[1]), Number(target[2])];
    this.hand = hand;
    this.ui.hand.value = hand;
    this.ui.xyz.forEach((input, i) => (input.value = String(this.target[i])));
    this.placeMarker();
    this.setEnabled(true);
    await this.plan();
  }

  private plan(): Promise<void> {
    return this.walk.planNow();
  }

  private fromMarker(): void {
    const p = this.marker.position;
    p.y = Math.max(0.05, p.y);
    this.target = [p.x, p.y, p.z].map((v) => Math.round(v * 1000) / 1000) as [number, number, number];
    this.ui.xyz.forEach((input, i) => (input.value = String(this.target[i])));
    this.placePedestal();
  }

  private placeMarker(): void {
    const [x, y, z] = this.target;
    if ([x, y, z].every(Number.isFinite)) this.marker.position.set(x, y, z);
    this.placePedestal();
  }

  private placePedestal(): void {
    const p = this.marker.position;
    const h = Math.max(0.01, p.y - 0.05);
    this.pedestal.scale.set(1, h, 1);
    this.pedestal.position.set(p.x, h / 2, p.z);
  }

  private onResult(plan: WalkPlan, poses: Float32Array, joints: number): void {
    this.result = plan.reach ?? null;
    this.fps = plan.fps;
    this.handFinal = null;
    const r = this.result;
    if (r?.chain_joints && r.result === 'Reached') {
      const hand = r.chain_joints[r.chain_joints.length - 1]!;
      const frames = Math.floor(poses.length / (joints * POSE_STRIDE));
      const at = ((frames - 1) * joints + hand) * POSE_STRIDE;
      this.handFinal = [poses[at]!, poses[at + 1]!, poses[at + 2]!];
    }
    this.drawOverlay();
    this.showStep(null);
    this.render();
  }

  private drawOverlay(): void {
    for (const child of [...this.overlay.children]) {
      this.overlay.remove(child);
      child.traverse((o) => {
        if (o instanceof THREE.Mesh || o instanceof THREE.Line) o.geometry.dispose();
      });
    }
    this.dots = { accepted: 0, refused: 0, failed: 0 };
    const r = this.result;
    if (!r) return;
    const lift = 0.012;
    // The approach (a direct approach is not drawn by the path layer).
    const approach = new THREE.Line(
      new THREE.BufferGeometry().setFromPoints(r.path.map(([x, z]) => new THREE.Vector3(x, lift, z))),
      new THREE.LineDashedMaterial({ color: 0xc9d1d9, dashSize: 0.12, gapSize: 0.08 }),
    );
    approach.computeLineDistances();
    this.overlay.add(approach);
    // Candidate placements: the chain root's floor point at each frame FABRIK was tried at.
    const dot = new THREE.CircleGeometry(0.025, 12).rotateX(-Math.PI / 2);
    const color: Record<DotKind, number> = { accepted: COLORS.ok, refused: COLORS.refused, failed: COLORS.fail };
    for (const c of r.candidates) {
      const kind = dotKind(c);
      this.dots[kind] += 1;
      const m = new THREE.Mesh(dot, new THREE.MeshBasicMaterial({ color: color[kind] }));
      m.position.set(c.root[0], lift + (c.side === 'Right' ? 0.002 : 0), c.root[2]);
      this.overlay.add(m);
    }
    // The reach range at the target's height: where the root may stand (per chain tried).
    const [tx, ty, tz] = r.target;
    // At the chosen placement's root height (the chain's first point), else a tried one's.
    const rootHeight = r.chain?.[0]?.[1] ?? r.candidates[0]?.root[1] ?? 0.95;
    for (const [, sum] of r.reach_m) {
      const dy = ty - rootHeight;
      if (Math.abs(dy) >= sum) continue;
      const radius = Math.sqrt(sum * sum - dy * dy);
      const ring = new THREE.Line(
        new THREE.BufferGeometry().setFromPoints(
          Array.from({ length: 97 }, (_, i) => {
            const a = (i / 96) * Math.PI * 2;
            return new THREE.Vector3(tx + radius * Math.cos(a), lift, tz + radius * Math.sin(a));
          }),
        ),
        new THREE.LineDashedMaterial({ color: COLORS.target, dashSize: 0.08, gapSize: 0.06 }),
      );
      ring.computeLineDistances();
      this.overlay.add(ring);
    }
    if (r.placement !== null) {
      const c = r.candidates.find((k) => k.frame === r.placement && k.side === r.hand);
      if (c) {
        const ring = new THREE.Mesh(
          new THREE.RingGeometry(0.06, 0.085, 32).rotateX(-Math.PI / 2),
          new THREE.MeshBasicMaterial({ color: COLORS.chosen }),
        );
        ring.position.set(c.root[0], lift + 0.004, c.root[2]);
        this.overlay.add(ring);
      }
    }
    // The arm chain in its solved pose.
    if (r.chain) {
      const pts = r.chain.map(([x, y, z]) => new THREE.Vector3(x, y, z));
      const line = new THREE.Line(
        new THREE.BufferGeometry().setFromPoints(pts),
        new THREE.LineBasicMaterial({ color: COLORS.chain, depthTest: false }),
      );
      line.renderOrder = 10;
      this.overlay.add(line);
      const joint = new THREE.SphereGeometry(0.015, 10, 8);
      for (const p of pts) {
        const m = new THREE.Mesh(joint, new THREE.MeshBasicMaterial({ color: COLORS.chain, depthTest: false }));
        m.renderOrder = 11;
        m.position.copy(p);
        this.overlay.add(m);
      }
    }
  }

  private render(): void {
    const r = this.result;
    const ui = this.ui;
    ui.message.textContent = r ? r.message : this.enabled ? 'Press "Walk and reach" or drag the target.' : '';
    ui.message.classList.toggle('error', !!r && r.result !== 'Reached');
    ui.stats.replaceChildren();
    if (!r) return;
    const fps = this.fps;
    const rows: [string, string][] = [
      ['result', r.result],
      ['hand', r.hand ?? '–'],
      ['placement', r.placement === null ? '–' : `walk frame ${r.placement} (${(r.placement / fps).toFixed(2)} s)`],
      ['FABRIK', r.status ? `${r.status}, ${r.iterations} iterations, ${r.error_mm?.toFixed(2)} mm` : '–'],
      ['candidates', `${r.tried} FABRIK solves at ${r.candidates.length} placements (${r.candidates.filter((c) => c.status === 'Converged').length} converged, ${r.candidates.filter((c) => dotKind(c) === 'refused').length} of them refused for leaning)`],
      ['reach Σd', r.reach_m.map(([s, m]) => `${s} ${m.toFixed(2)} m`).join(', ')],
    ];
    if (this.handFinal) {
      const h = this.handFinal;
      const t = this.target;
      rows.push(['hand at end', `${(Math.hypot(h[0] - t[0], h[1] - t[1], h[2] - t[2]) * 1000).toFixed(1)} mm from the target`]);
    }
    for (const [k, v] of rows) ui.stats.append(el('dt', { textContent: k }), el('dd', { textContent: v }));
  }
}
