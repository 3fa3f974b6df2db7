/**
 * FABRIK's step view (the teaching part of the reach, issue 13 §4): the arm chain after one
 * step of the core's traced solve at the placement, over the character, with the two joint
 * constraints the backward pass holds it to drawn at that step's pose — the shoulder's
 * elliptical cone (the humerus's allowed directions about its rest direction in the
 * clavicle's frame) and the elbow's hinge (its axis and the forearm's sweep over the range).
 * A forward pass's points are no pose (the hand is put on the target and the points pulled
 * toward it), so it shows the points alone and says where the limits come in.
 *
 * Everything drawn comes from the core's trace (`ReachTraceStep.constraints`); nothing is
 * recomputed here but the sizes things are drawn at.
 */

import * as THREE from 'three';
import type { ReachTraceStep } from '../core/types';

type Vec3 = [number, number, number];

/** Indices of the chain's points (root first): the shoulder (clavicle's end), elbow, wrist. */
const SHOULDER = 4;
const ELBOW = 5;
const WRIST = 6;
/** The cone and the hinge's sweep are drawn at this share of their bone's length. */
const SCALE = 0.8;

const COLORS = {
  start: 0x24292f,
  forward: 0xff4fd8,
  backward: 0xb36bff,
  cone: 0x3fb950,
  coneOff: 0x8b949e,
  inside: 0x3fb950,
  edge: 0xd29922,
  outside: 0xf85149,
  hinge: 0x2f81f7,
};

/** What the browser tests read of the constraints drawn (world metres, degrees). */
export interface ConstraintsDrawn {
  /** The shoulder's cone: its apex (the step's shoulder point), the rim points drawn, the
   *  humerus drawn from apex to elbow; null when the arm has no cone. */
  cone: { apex: Vec3; rim: Vec3[]; active: boolean; excessDeg: number; humerusTip: Vec3 } | null;
  /** The elbow's hinge: its pivot (the elbow point), the sweep's points drawn, the axis's two
   *  ends, the angle and range. */
  hinge: { pivot: Vec3; sweep: Vec3[]; axis: [Vec3, Vec3]; angleDeg: number; loDeg: number | null; hiDeg: number | null };
}

const v3 = (p: readonly number[]): THREE.Vector3 => new THREE.Vector3(p[0], p[1], p[2]);
const arr = (v: THREE.Vector3): Vec3 => [v.x, v.y, v.z];
/** Degrees to one decimal, without a "-0.0". */
const deg = (a: number): string => `${(Math.abs(a) < 0.05 ? 0 : a).toFixed(1)}°`;

/** Words for the humerus against its cone at one step. */
function shoulderWords(c: NonNullable<NonNullable<ReachTraceStep['constraints']>['shoulder']>): string {
  const [fwd, back, up, down] = c.semi_axes_deg.map(deg);
  const where =
    c.excess_deg > 1e-6
      ? `${deg(c.excess_deg)} outside`
      : c.excess_deg > -1
        ? 'on the boundary'
        : `${deg(-c.excess_deg)} inside`;
  const held = c.active ? '' : ' (not in force this solve: the start lies outside it, or the cone is turned off)';
  return `Shoulder: the upper arm is ${where} its cone (semi-axes ${fwd} / ${back} and ${up} / ${down})${held}.`;
}

function elbowWords(e: NonNullable<ReachTraceStep['constraints']>['elbow']): string {
  const range = e.lo_deg === null || e.hi_deg === null ? 'no limits' : `range ${deg(e.lo_deg)} to ${deg(e.hi_deg)}`;
  const at =
    e.lo_deg !== null && Math.abs(e.angle_deg - e.lo_deg) < 0.05
      ? ', at its lower limit'
      : e.hi_deg !== null && Math.abs(e.angle_deg - e.hi_deg) < 0.05
        ? ', at its upper limit'
        : '';
  return `Elbow: bent ${deg(e.angle_deg)} about its hinge (${range}${at}).`;
}

/** One line from `a` to `b` drawn over the character. */
function line(points: THREE.Vector3[], color: number, loop = false): THREE.Line {
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  const material = new THREE.LineBasicMaterial({ color, depthTest: false });
  const l = loop ? new THREE.LineLoop(geometry, material) : new THREE.Line(geometry, material);
  l.renderOrder = 13;
  return l;
}

/** A translucent fan of triangles from `apex` through the points of `rim`. */
function fan(apex: THREE.Vector3, rim: THREE.Vector3[], color: number, closed: boolean, opacity = 0.2): THREE.Mesh {
  const pos: number[] = [];
  const n = closed ? rim.length : rim.length - 1;
  for (let i = 0; i < n; i++) {
    const a = rim[i]!;
    const b = rim[(i + 1) % rim.length]!;
    pos.push(apex.x, apex.y, apex.z, a.x, a.y, a.z, b.x, b.y, b.z);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  const mesh = new THREE.Mesh(
    geometry,
    new THREE.MeshBasicMaterial({ color, transparent: true, opacity, side: THREE.DoubleSide, depthTest: false, depthWrite: false }),
  );
  mesh.renderOrder = 12;
  return mesh;
}

export class FabrikSteps {
  private drawn: ConstraintsDrawn | null = null;
  private words = '';

  constructor(private readonly group: THREE.Group) {}

  /** The constraints drawn now (null when none: no step, or a forward pass). */
  get constraints(): ConstraintsDrawn | null {
    return this.drawn ? (JSON.parse(JSON.stringify(this.drawn)) as ConstraintsDrawn) : null;
  }

  /** The caption of the constraints at the step shown. */
  get caption(): string {
    return this.words;
  }

  /**
   * Where to look at the arm of `s` from: a sphere round the shoulder, elbow, hand and the
   * target, seen from the side of the reach (perpendicular, on the floor, to the line from the
   * chain's root to the target, on the reaching shoulder's side) and a little above.
   */
  static closeUp(s: ReachTraceStep, target: readonly number[]): { centre: Vec3; radius: number; from: Vec3 } {
    const pts = [...s.points.slice(SHOULDER).map(v3), v3(target)];
    const box = new THREE.Box3().setFromPoints(pts);
    const sphere = box.getBoundingSphere(new THREE.Sphere());
    const root = v3(s.points[0]!);
    const reach = v3(target).sub(root).setY(0);
    const side = new THREE.Vector3(-reach.z, 0, reach.x).normalize();
    if (side.dot(v3(s.points[SHOULDER]!).sub(root)) < 0) side.negate();
    const from = side.multiplyScalar(0.85).add(reach.normalize().multiplyScalar(0.35)).setY(0.35);
    return { centre: arr(sphere.center), radius: Math.max(0.45, sphere.radius * 1.25), from: arr(from) };
  }

  /** Draws step `s` (null: nothing). */
  show(s: ReachTraceStep | null): void {
    this.clear();
    this.drawn = null;
    this.words = '';
    if (!s) return;
    const pts = s.points.map(v3);
    const color = s.kind === 'Forward' ? COLORS.forward : s.kind === 'Start' ? COLORS.start : COLORS.backward;
    this.group.add(line(pts, color));
    pts.forEach((p, i) => {
      const m = new THREE.Mesh(
        new THREE.SphereGeometry(i === 0 ? 0.025 : 0.018, 10, 8),
        new THREE.MeshBasicMaterial({ color: i === 0 ? 0x000000 : color, depthTest: false }),
      );
      m.renderOrder = 14;
      m.position.copy(p);
      this.group.add(m);
    });
    const c = s.constraints;
    if (!c) {
      this.words =
        'Forward pass: the hand is put on the target and each point pulled along the line to the next, root last ' +
        '(off its place). These are points only: the joints\' limits (the shoulder\'s cone, the elbow\'s range) are ' +
        'applied on the way back, in the backward pass.';
      return;
    }
    const shoulder = pts[SHOULDER]!;
    const elbow = pts[ELBOW]!;
    const upper = shoulder.distanceTo(elbow) * SCALE;
    let cone: ConstraintsDrawn['cone'] = null;
    const words: string[] = [];
    if (c.shoulder) {
      const k = c.shoulder;
      const rim = k.boundary.map((d) => shoulder.clone().addScaledVector(v3(d), upper));
      const tint = k.active ? COLORS.cone : COLORS.coneOff;
      this.group.add(fan(shoulder, rim, tint, true, 0.1), line(rim, tint, true));
      // Spokes every eighth of the way round: the cone's surface reads from any side.
      for (let i = 0; i < rim.length; i += rim.length / 8) this.group.add(line([shoulder, rim[Math.floor(i)]!], tint));
      this.group.add(line([shoulder, shoulder.clone().addScaledVector(v3(k.axis), upper)], tint));
      const state = k.excess_deg > 1e-6 ? COLORS.outside : k.excess_deg > -1 ? COLORS.edge : COLORS.inside;
      const tip = shoulder.clone().addScaledVector(v3(k.humerus), shoulder.distanceTo(elbow));
      const humerus = line([shoulder, tip], state);
      humerus.renderOrder = 15;
      this.group.add(humerus);
      cone = { apex: arr(shoulder), rim: rim.map(arr), active: k.active, excessDeg: k.excess_deg, humerusTip: arr(tip) };
      words.push(shoulderWords(k));
    } else {
      words.push('Shoulder: the upper arm\'s limits give no cone (only its angle limits hold).');
    }
    const e = c.elbow;
    const fore = elbow.distanceTo(pts[WRIST]!) * SCALE;
    const sweep = e.arc.map((d) => elbow.clone().addScaledVector(v3(d), fore));
    this.group.add(fan(elbow, sweep, COLORS.hinge, false), line(sweep, COLORS.hinge));
    const half = 0.06;
    const ends: [THREE.Vector3, THREE.Vector3] = [
      elbow.clone().addScaledVector(v3(e.axis), -half),
      elbow.clone().addScaledVector(v3(e.axis), half),
    ];
    this.group.add(line(ends, COLORS.hinge));
    const now = line([elbow, elbow.clone().addScaledVector(v3(e.forearm), fore)], 0xffffff);
    now.renderOrder = 15;
    this.group.add(now);
    words.push(elbowWords(e));
    this.drawn = {
      cone,
      hinge: { pivot: arr(elbow), sweep: sweep.map(arr), axis: [arr(ends[0]), arr(ends[1])], angleDeg: e.angle_deg, loDeg: e.lo_deg, hiDeg: e.hi_deg },
    };
    this.words = words.join(' ');
  }

  private clear(): void {
    for (const child of [...this.group.children]) {
      this.group.remove(child);
      if (child instanceof THREE.Mesh || child instanceof THREE.Line) {
        child.geometry.dispose();
        (child.material as THREE.Material).dispose();
      }
    }
  }
}
