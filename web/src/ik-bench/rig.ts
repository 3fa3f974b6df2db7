/**
 * The walkreach arm chain as a three.js bone hierarchy, for three's CCDIKSolver: the same
 * bones, lengths, start pose and (as far as CCDIKSolver can say them) the same limits.
 *
 * The chain's description comes from the core (`IkArm.chain_json`). ASF bone k turns by
 * L = C·M·C⁻¹, M composed from its dof angles (first dof applied first), C its axis frame;
 * the ASF limits are a box in those angles. So each three.js bone here is placed in the
 * bone's *axis frame* (world orientation G·C) and its quaternion is M itself (a fixed bone
 * holding C_prev⁻¹·C is put in between where consecutive axis frames differ). Then
 * three's Euler angles of the bone, in the order that composes like the ASF dofs (the dof
 * letters reversed: "rx ry rz" → 'ZYX', since three's 'ZYX' is Rz·Ry·Rx), are exactly the
 * dof angles, and CCDIKSolver's rotationMin/rotationMax are exactly the solver's box
 * (missing dofs held at 0). What CCDIKSolver cannot express is the humerus's elliptical
 * cone (walkreach holds it; CCD gets the looser box alone) and the spine bending as one.
 */
import {
  Bone,
  BufferGeometry,
  Euler,
  type EulerOrder,
  MeshBasicMaterial,
  Quaternion,
  Skeleton,
  SkinnedMesh,
  Vector3,
} from 'three';
import { CCDIKSolver, type IK } from 'three/examples/jsm/animation/CCDIKSolver.js';

type V3 = [number, number, number];
type Q4 = [number, number, number, number];

/** `IkArm.chain_json()` and its links (generated from rust-core/src/ik/report.rs). */
export type { ChainJson, ChainLink } from '../core/generated/ik';
import type { ChainJson } from '../core/generated/ik';

const q = (a: Q4): Quaternion => new Quaternion(a[0], a[1], a[2], a[3]);
const v = (a: V3): Vector3 => new Vector3(a[0], a[1], a[2]);
const AXES = ['x', 'y', 'z'] as const;

/** three's Euler order composing like the ASF dofs: the dof letters reversed, the missing
 *  axes (held at 0) after them. */
export function eulerOrder(dofs: readonly string[]): EulerOrder {
  const letters = dofs.map((d) => d.slice(1).toUpperCase()).reverse();
  for (const a of ['X', 'Y', 'Z']) if (!letters.includes(a)) letters.push(a);
  return letters.join('') as EulerOrder;
}

export interface Rig {
  mesh: SkinnedMesh;
  /** The three.js bones of the chain's links, root side first (lowerback … hand). */
  links: Bone[];
  effector: Bone;
  target: Bone;
  /** Each link's start quaternion (M of its start angles). */
  start: Quaternion[];
  /** Largest distance between the rig's start joints and the core's start points, metres. */
  startError: number;
  /** Largest difference between the rig's start Euler angles and the core's, radians. */
  angleError: number;
  /** The CCD config, links from the hand side to the root (solved links only). */
  ikFor(iteration: number): IK;
  /** Puts the start pose back. */
  reset(): void;
  /** Joint positions now (world, metres): the nine chain points. */
  points(): Vector3[];
}

export function buildRig(chain: ChainJson): Rig {
  const bones: Bone[] = [];
  const add = (parent: Bone | SkinnedMesh, name: string): Bone => {
    const b = new Bone();
    b.name = name;
    parent.add(b);
    bones.push(b);
    return b;
  };
  const mesh = new SkinnedMesh(new BufferGeometry(), new MeshBasicMaterial());
  const root = add(mesh, 'root');
  root.position.copy(v(chain.rootPosition));
  root.quaternion.copy(q(chain.rootRotation));
  const links: Bone[] = [];
  const start: Quaternion[] = [];
  let parent = root;
  let prevAxis = new Quaternion();
  let offset = new Vector3();
  for (const link of chain.links) {
    const c = q(link.axis);
    // The fixed turn from the previous bone's axis frame into this one's.
    const fixed = prevAxis.clone().invert().multiply(c);
    let holder = parent;
    if (1 - Math.abs(fixed.w) > 1e-12) {
      holder = add(parent, `${link.name} axis`);
      holder.position.copy(offset);
      holder.quaternion.copy(fixed);
      offset = new Vector3();
    }
    const bone = add(holder, link.name);
    bone.position.copy(offset);
    bone.rotation.order = eulerOrder(link.dofs);
    // M = C⁻¹·L·C.
    const m = c.clone().invert().multiply(q(link.startLocal)).multiply(c);
    bone.quaternion.copy(m);
    links.push(bone);
    start.push(m.clone());
    // The next bone starts at this one's end: length·direction (global rest frame) seen
    // from this bone's axis frame.
    offset = v(link.direction).multiplyScalar(link.length).applyQuaternion(c.clone().invert());
    parent = bone;
    prevAxis = c;
  }
  const hand = add(parent, 'hand end');
  hand.position.copy(offset);
  mesh.updateMatrixWorld(true);
  // The effector: the hand's end, made a child of the last solved link (the wrist and hand
  // are rigid with the forearm), so that CCDIKSolver's links are each other's parents.
  const solved = chain.links.filter((l) => l.solved).length;
  const last = links[solved - 1]!;
  const effector = add(last, 'effector');
  effector.position.copy(last.worldToLocal(hand.getWorldPosition(new Vector3())));
  const target = add(mesh, 'target');
  mesh.bind(new Skeleton(bones));
  mesh.updateMatrixWorld(true);

  const points = (): Vector3[] => [
    root.getWorldPosition(new Vector3()),
    ...links.slice(1).map((b) => b.getWorldPosition(new Vector3())),
    hand.getWorldPosition(new Vector3()),
  ];
  let startError = 0;
  points().forEach((p, k) => {
    startError = Math.max(startError, p.distanceTo(v(chain.startPoints[k]!)));
  });
  let angleError = 0;
  chain.links.forEach((link, k) => {
    if (!link.solved) return;
    const e = new Euler().setFromQuaternion(start[k]!, eulerOrder(link.dofs));
    link.dofs.forEach((d, i) => {
      const axis = d.slice(1) as 'x' | 'y' | 'z';
      const diff = Math.atan2(Math.sin(e[axis] - link.startAngles[i]!), Math.cos(e[axis] - link.startAngles[i]!));
      angleError = Math.max(angleError, Math.abs(diff));
    });
  });

  const ikFor = (iteration: number): IK => ({
    target: bones.indexOf(target),
    effector: bones.indexOf(effector),
    iteration,
    links: chain.links
      .map((link, k) => ({ link, k }))
      .filter(({ link }) => link.solved)
      .reverse()
      .map(({ link, k }) => {
        const min = new Vector3();
        const max = new Vector3();
        for (const axis of AXES) {
          const i = link.dofs.indexOf(`r${axis}`);
          // A missing dof is held at 0; an unlimited one gets the whole circle.
          min[axis] = i < 0 ? 0 : Math.max(link.lo[i]!, -Math.PI);
          max[axis] = i < 0 ? 0 : Math.min(link.hi[i]!, Math.PI);
        }
        return { index: bones.indexOf(links[k]!), rotationMin: min, rotationMax: max };
      }),
  });

  const reset = (): void => {
    links.forEach((b, k) => b.quaternion.copy(start[k]!));
    root.updateMatrixWorld(true);
  };

  return { mesh, links, effector, target, start, startError, angleError, ikFor, reset, points };
}

/** A CCDIKSolver on the rig with `iteration` iterations per solve. */
export function ccdSolver(rig: Rig, iteration: number): CCDIKSolver {
  return new CCDIKSolver(rig.mesh, [rig.ikFor(iteration)]);
}
