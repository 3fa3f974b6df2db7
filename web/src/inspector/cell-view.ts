/**
 * One cell of the distance matrix, explained (issue 13 §1; docs/algorithms.md §2): the k frames
 * of A's window and of B's as point clouds in the 3D view (a sphere per joint and frame, its
 * size by the joint's weight; A orange, B blue), B first as captured and then moved by the
 * closed-form floor alignment (θ, x0, z0: the slider, or animated), with a line from each of
 * A's points to B's matching one (what D sums, squared and weighted). Beside it the formula with
 * the core's terms. A second slider picks one frame of the window.
 *
 * The terms, the alignment and the points are the core's (Library.distance_cell); the page
 * only moves B's points by a share of the alignment for the animation, and sums what the lines
 * show for the alignment drawn (at a share of 1 that sum is the core's D).
 */

import * as THREE from 'three';
import type { CoreClient } from '../core-client';
import type { DistanceCell } from '../core/types';
import type { Viewer } from '../viewer';
import { byId, messageOf } from '../util';

const A_COLOR = 0xe07b1f;
const B_COLOR = 0x2a6fdb;
/** An animation of the alignment takes this long (s). */
const ANIMATE_S = 1.6;

/** What the tests read (`window.__walkreach.cell`). */
export interface CellViewState {
  open: boolean;
  loading: boolean;
  error: string | null;
  cell: DistanceCell | null;
  /** Share of the alignment drawn (0: as captured, 1: aligned), and the frame of the window
   *  shown alone (null: all k). */
  alignment: number;
  frame: number | null;
  /** Σ w·|a − T(b)|² over the points drawn, for the alignment drawn. */
  residual: number | null;
}

export class CellView {
  private cell: DistanceCell | null = null;
  private error: string | null = null;
  private loading = false;
  private alignment = 0;
  private frame: number | null = null;
  private animation: number | null = null;
  private token = 0;
  /** B's window's floor centre and where the alignment takes it (of the cell shown). */
  private centre: { c: [number, number]; tc: [number, number] } = { c: [0, 0], tc: [0, 0] };
  /** Σ w·|a − T_t(b)|² over the points drawn, as last drawn. */
  private residual = 0;

  private readonly group = new THREE.Group();
  private readonly sphere = new THREE.SphereGeometry(1, 10, 8);
  private aPoints: THREE.InstancedMesh | null = null;
  private bPoints: THREE.InstancedMesh | null = null;
  private readonly links = new THREE.LineSegments(
    new THREE.BufferGeometry(),
    new THREE.LineBasicMaterial({ color: 0x555b66, transparent: true, opacity: 0.7 }),
  );

  private readonly ui = {
    root: byId<HTMLDivElement>('g-cell'),
    title: byId<HTMLElement>('g-cell-title'),
    close: byId<HTMLButtonElement>('g-cell-close'),
    align: byId<HTMLInputElement>('g-cell-align'),
    animate: byId<HTMLButtonElement>('g-cell-animate'),
    frame: byId<HTMLInputElement>('g-cell-frame'),
    frameLabel: byId<HTMLSpanElement>('g-cell-frame-label'),
    formula: byId<HTMLDivElement>('g-cell-formula'),
  };

  /** `names`: the graph's clip names; `hold`: stops what plays in the 3D view (the clouds
   *  take the character's place). */
  constructor(
    private readonly client: CoreClient,
    private readonly viewer: Viewer,
    private readonly names: () => string[],
    private readonly hold: () => void,
  ) {
    this.group.name = 'distance-cell';
    this.group.visible = false;
    this.links.renderOrder = 5;
    this.group.add(this.links);
    viewer.add(this.group);
    this.ui.close.addEventListener('click', () => this.close());
    this.ui.align.addEventListener('input', () => {
      this.stopAnimation();
      this.setAlignment(Number(this.ui.align.value) / 1000);
    });
    this.ui.animate.addEventListener('click', () => this.animate());
    this.ui.frame.addEventListener('input', () => {
      const f = Number(this.ui.frame.value);
      this.setFrame(f < 0 ? null : f);
    });
  }

  get state(): CellViewState {
    return {
      open: !this.ui.root.hidden,
      loading: this.loading,
      error: this.error,
      cell: this.cell,
      alignment: this.alignment,
      frame: this.frame,
      residual: this.cell ? this.residual : null,
    };
  }

  /** Shows cell (i, j) of the pair (a, b): fetched from the core, drawn as captured. */
  async open(a: number, b: number, i: number, j: number): Promise<void> {
    const token = ++this.token;
    this.loading = true;
    this.error = null;
    this.ui.root.hidden = false;
    try {
      const cell = await this.client.distanceCell(a, b, i, j);
      if (token !== this.token) return;
      this.cell = cell;
      this.frame = null;
      this.build(cell);
      this.hold();
      this.viewer.setCharacterVisible(false);
      this.group.visible = true;
      this.frameView(cell);
      this.setAlignment(0);
    } catch (thrown) {
      if (token !== this.token) return;
      this.error = messageOf(thrown);
      this.ui.formula.textContent = this.error;
    } finally {
      if (token === this.token) this.loading = false;
    }
  }

  close(): void {
    this.token++;
    this.stopAnimation();
    this.ui.root.hidden = true;
    this.group.visible = false;
    this.viewer.setCharacterVisible(true);
  }

  /** Draws B moved by share `t` of the alignment. */
  setAlignment(t: number): void {
    this.alignment = Math.min(1, Math.max(0, t));
    this.ui.align.value = String(Math.round(this.alignment * 1000));
    this.place();
  }

  /** Shows frame `f` of the window alone (null: all of them). */
  setFrame(f: number | null): void {
    const k = this.cell?.k ?? 0;
    this.frame = f === null || k === 0 ? null : Math.min(k - 1, Math.max(0, Math.round(f)));
    this.ui.frame.value = String(this.frame ?? -1);
    this.place();
  }

  /** Plays the alignment from as captured to aligned. */
  animate(): void {
    this.stopAnimation();
    const start = performance.now();
    const tick = (now: number): void => {
      const t = (now - start) / 1000 / ANIMATE_S;
      this.setAlignment(t);
      this.animation = t < 1 ? requestAnimationFrame(tick) : null;
    };
    this.animation = requestAnimationFrame(tick);
  }

  private stopAnimation(): void {
    if (this.animation !== null) cancelAnimationFrame(this.animation);
    this.animation = null;
  }

  private build(cell: DistanceCell): void {
    for (const m of [this.aPoints, this.bPoints]) {
      if (m) {
        this.group.remove(m);
        m.dispose();
      }
    }
    const n = cell.k * cell.joints;
    const make = (color: number): THREE.InstancedMesh => {
      const mesh = new THREE.InstancedMesh(this.sphere, new THREE.MeshStandardMaterial({ color, roughness: 0.6 }), n);
      this.group.add(mesh);
      return mesh;
    };
    this.aPoints = make(A_COLOR);
    this.bPoints = make(B_COLOR);
    this.links.geometry.dispose();
    this.links.geometry = new THREE.BufferGeometry();
    this.links.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(n * 6), 3));
    this.centre = CellView.centres(cell);
    this.ui.frame.min = '-1';
    this.ui.frame.max = String(cell.k - 1);
    const names = this.names();
    this.ui.title.textContent = `D(${cell.i}, ${cell.j}): ${names[cell.a] ?? '?'} frames ${cell.i}…${cell.i + cell.k - 1} against ${names[cell.b] ?? '?'} frames ${cell.j - cell.k + 1}…${cell.j}`;
  }

  /** B's point `p` (x, z) moved by share `t` of the alignment: turned by t·θ about B's window's
   *  floor centre c, which moves to t of the way to T(c) (at t = 1: T itself). */
  private moved(x: number, z: number, t: number, c: [number, number], tc: [number, number]): [number, number] {
    const cell = this.cell!;
    const th = cell.theta * t;
    const [s, co] = [Math.sin(th), Math.cos(th)];
    const [dx, dz] = [x - c[0], z - c[1]];
    return [dx * co + dz * s + c[0] + t * (tc[0] - c[0]), -dx * s + dz * co + c[1] + t * (tc[1] - c[1])];
  }

  /** B's window's floor centre and where the alignment takes it. */
  private static centres(cell: DistanceCell): { c: [number, number]; tc: [number, number] } {
    let [x, z] = [0, 0];
    const n = cell.k * cell.joints;
    for (let p = 0; p < n; p++) {
      x += cell.b_points[p * 3]!;
      z += cell.b_points[p * 3 + 2]!;
    }
    const c: [number, number] = [x / n, z / n];
    const [s, co] = [Math.sin(cell.theta), Math.cos(cell.theta)];
    return { c, tc: [c[0] * co + c[1] * s + cell.x0, -c[0] * s + c[1] * co + cell.z0] };
  }

  private place(): void {
    this.viewer.invalidate();
    const cell = this.cell;
    if (!cell || !this.aPoints || !this.bPoints) return;
    const { c, tc } = this.centre;
    const m = new THREE.Matrix4();
    const links = this.links.geometry.getAttribute('position') as THREE.BufferAttribute;
    const maxW = Math.max(...cell.weights, 1e-9);
    let shown = 0;
    this.residual = 0;
    for (let f = 0; f < cell.k; f++) {
      const inFrame = this.frame === null || this.frame === f;
      for (let q = 0; q < cell.joints; q++) {
        const p = f * cell.joints + q;
        const w = cell.weights[q]!;
        const visible = w > 0 && inFrame;
        const r = visible ? 0.012 + 0.018 * Math.sqrt(w / maxW) : 0;
        const a = [cell.a_points[p * 3]!, cell.a_points[p * 3 + 1]!, cell.a_points[p * 3 + 2]!];
        const [bx, bz] = this.moved(cell.b_points[p * 3]!, cell.b_points[p * 3 + 2]!, this.alignment, c, tc);
        const by = cell.b_points[p * 3 + 1]!;
        this.aPoints.setMatrixAt(p, m.makeScale(r, r, r).setPosition(a[0]!, a[1]!, a[2]!));
        this.bPoints.setMatrixAt(p, m.makeScale(r, r, r).setPosition(bx, by, bz));
        if (visible) {
          links.array.set([a[0]!, a[1]!, a[2]!, bx, by, bz], shown * 6);
          shown++;
          this.residual += w * ((a[0]! - bx) ** 2 + (a[1]! - by) ** 2 + (a[2]! - bz) ** 2);
        }
      }
    }
    this.aPoints.instanceMatrix.needsUpdate = true;
    this.bPoints.instanceMatrix.needsUpdate = true;
    links.needsUpdate = true;
    this.links.geometry.setDrawRange(0, shown * 2);
    this.ui.frameLabel.textContent = this.frame === null ? `all ${cell.k} frames` : `frame ${this.frame + 1} of ${cell.k}`;
    this.formula();
  }

  private formula(): void {
    const cell = this.cell!;
    const t = cell.terms;
    const f = (v: number, d = 4): string => v.toFixed(d);
    const root = Math.sqrt(t.big_a * t.big_a + t.big_b * t.big_b);
    const deg = (cell.theta * 180) / Math.PI;
    const r = this.residual;
    const which = this.frame === null ? 'all the window' : `frame ${this.frame + 1} alone`;
    this.ui.formula.replaceChildren(
      line('D(i, j) = min over θ, x₀, z₀ of Σₜ Σ_q w_q·|a_q(i+t) − T(b_q(j−k+1+t))|² = Y + S_A + S_B − 2·√(A² + B²)'),
      line(`Y = Σ w·(y_a − y_b)² = ${f(t.y)}   (heights: no floor motion changes them)`),
      line(`S_A = ${f(t.sa)},  S_B = ${f(t.sb)}   (each window's spread on the floor about its centre)`),
      line(`A = ${f(t.big_a)},  B = ${f(t.big_b)},  √(A² + B²) = ${f(root)}`),
      line(`D = ${f(t.y)} + ${f(t.sa)} + ${f(t.sb)} − 2·${f(root)} = ${f(t.d)}   (W = k·Σw = ${f(t.w, 1)})`),
      line(`RMS = √(D / W) = ${cell.rms_cm.toFixed(2)} cm`),
      line(`θ = atan2(A, B) = ${deg.toFixed(2)}°,  x₀ = ${f(cell.x0, 3)} m,  z₀ = ${f(cell.z0, 3)} m`),
      line(
        `Drawn: ${(this.alignment * 100).toFixed(0)} % of the alignment; Σ w·|a − T(b)|² over ${which} = ${f(r)}` +
          (this.alignment === 1 && this.frame === null ? ' (= D: the alignment is the minimum)' : ''),
      ),
    );
  }

  /** Looks at A's window from the planner's angle. */
  private frameView(cell: DistanceCell): void {
    let [minX, maxX, minZ, maxZ] = [Infinity, -Infinity, Infinity, -Infinity];
    for (const pts of [cell.a_points, cell.b_points]) {
      for (let p = 0; p < pts.length; p += 3) {
        minX = Math.min(minX, pts[p]!);
        maxX = Math.max(maxX, pts[p]!);
        minZ = Math.min(minZ, pts[p + 2]!);
        maxZ = Math.max(maxZ, pts[p + 2]!);
      }
    }
    this.viewer.frameFloor({ minX, maxX, minZ, maxZ }, 1.2);
  }
}

function line(text: string): HTMLParagraphElement {
  const p = document.createElement('p');
  p.textContent = text;
  return p;
}
