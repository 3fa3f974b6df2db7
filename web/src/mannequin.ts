/**
 * A mannequin drawn from a skeleton: one tapered capsule per bone, from the parent joint to the
 * joint, and a sphere for the head. It reads joint world positions only (bone lengths are fixed,
 * so each limb's geometry is built once and only moved and turned per frame).
 *
 * Limb thickness comes from the bone's name (CMU/ASF naming: lfemur, rtibia, thorax, …) and falls
 * back to a fraction of its length for names it does not know. Left limbs are tinted blue and
 * right limbs coral, which makes mirrored gaits easy to read.
 */

import * as THREE from 'three';
import type { SkeletonInfo } from './core/types';

/** Bone radii in metres at the parent end and the joint end, by body part (first match wins). */
const RADII: [part: RegExp, start: number, end: number][] = [
  [/hipjoint|^hip$/, 0.075, 0.07],
  [/femur|thigh|upleg/, 0.07, 0.048],
  [/tibia|shin|calf|leg/, 0.048, 0.034],
  [/foot|ankle/, 0.034, 0.03],
  [/toe/, 0.028, 0.022],
  [/lowerback|pelvis|^spine$/, 0.11, 0.115],
  [/upperback|chest|^spine1$/, 0.115, 0.125],
  [/thorax|^spine2$/, 0.125, 0.11],
  [/neck/, 0.045, 0.042],
  [/clavicle|shoulder|collar/, 0.045, 0.05],
  [/humerus|upperarm/, 0.047, 0.036],
  [/radius|forearm/, 0.036, 0.028],
  [/^arm$/, 0.047, 0.036],
  [/wrist/, 0.028, 0.028],
  [/hand/, 0.03, 0.026],
  [/finger/, 0.022, 0.016],
  [/thumb/, 0.016, 0.012],
];

/** Parts that come in left/right pairs, as named after the side prefix. */
const PAIRED =
  /^(hipjoint|hip|femur|thigh|upleg|tibia|shin|calf|leg|foot|ankle|toe|clavicle|shoulder|collar|humerus|upperarm|arm|radius|forearm|wrist|hand|finger|thumb)/;
const HEAD = /head$/;
/** A bone no role claims, in the roles view. */
const UNASSIGNED = 0x8a8f98;
/** Bones shorter than this are not drawn (CMU has a few zero-length bones). */
const MIN_LENGTH = 0.01;

type Side = 'left' | 'right' | 'centre';

/** "lfemur" → left femur, "RightUpLeg" → right upleg, "mixamorig:LeftArm" → left arm (a
 *  namespace before ':' is dropped), "lowerback" → centre lowerback. */
function splitSide(name: string): { side: Side; part: string } {
  const lower = name.toLowerCase().replace(/^.*:/, '');
  const match = /^(left|right|l|r)[_\s-]?(.*)$/.exec(lower);
  const rest = match?.[2] ?? '';
  if (match && PAIRED.test(rest)) {
    return { side: match[1]!.startsWith('l') ? 'left' : 'right', part: rest };
  }
  return { side: 'centre', part: lower };
}

function radiiOf(part: string, length: number): [number, number] {
  for (const [pattern, start, end] of RADII) if (pattern.test(part)) return [start, end];
  const r = THREE.MathUtils.clamp(length * 0.12, 0.015, 0.05);
  return [r, r * 0.85];
}

/**
 * A capsule whose two ends have different radii, along +Y from y = 0 to y = length (the
 * spherical caps extend past both ends), built as a lathe of its outline.
 */
function taperedCapsule(r0: number, r1: number, length: number): THREE.BufferGeometry {
  const outline: THREE.Vector2[] = [];
  const capSteps = 5;
  for (let i = 0; i <= capSteps; i++) {
    const a = -Math.PI / 2 + (i / capSteps) * (Math.PI / 2);
    outline.push(new THREE.Vector2(Math.cos(a) * r0, Math.sin(a) * r0));
  }
  for (let i = 0; i <= capSteps; i++) {
    const a = (i / capSteps) * (Math.PI / 2);
    outline.push(new THREE.Vector2(Math.cos(a) * r1, length + Math.sin(a) * r1));
  }
  // The lathe's first and last points lie on the axis; nudge them off so normals stay defined.
  outline[0]!.x = 1e-4;
  outline[outline.length - 1]!.x = 1e-4;
  const geometry = new THREE.LatheGeometry(outline, 14);
  geometry.computeVertexNormals();
  return geometry;
}

interface Limb {
  joint: number;
  parent: number;
  mesh: THREE.Mesh;
  side: Side;
}

const UP = new THREE.Vector3(0, 1, 0);
const scratchA = new THREE.Vector3();
const scratchB = new THREE.Vector3();
const scratchDir = new THREE.Vector3();

export class Mannequin {
  readonly group = new THREE.Group();
  private readonly limbs: Limb[] = [];
  private head: { joint: number; parent: number; mesh: THREE.Mesh } | null = null;
  private readonly materials: THREE.MeshStandardMaterial[] = [];
  private ghost = false;
  private tint: number | null = null;
  private readonly geometries: THREE.BufferGeometry[] = [];
  /** The roles view: a material per colour, and each bone's own to go back to. */
  private roleMaterials: Map<number, THREE.MeshStandardMaterial> | null = null;
  private readonly ownMaterial = new Map<number, THREE.MeshStandardMaterial>();
  private roleColours = 0;

  constructor(readonly skeleton: SkeletonInfo) {
    const material = (color: number): THREE.MeshStandardMaterial => {
      const m = new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.0 });
      this.materials.push(m);
      return m;
    };
    const bySide: Record<Side, THREE.MeshStandardMaterial> = {
      centre: material(0xd8d2c8),
      left: material(0x7fa6d6),
      right: material(0xe39a78),
    };

    skeleton.joints.forEach((name, joint) => {
      const parent = skeleton.parents[joint] ?? -1;
      const length = skeleton.lengths[joint] ?? 0;
      if (parent < 0 || length < MIN_LENGTH) return;
      const { side, part } = splitSide(name);
      if (HEAD.test(part)) {
        const radius = THREE.MathUtils.clamp(length * 0.8, 0.09, 0.105);
        const geometry = new THREE.SphereGeometry(radius, 20, 14);
        this.geometries.push(geometry);
        const mesh = new THREE.Mesh(geometry, bySide.centre);
        mesh.castShadow = true;
        mesh.name = name;
        this.group.add(mesh);
        this.head = { joint, parent, mesh };
        return;
      }
      const [r0, r1] = radiiOf(part, length);
      const geometry = taperedCapsule(r0, r1, length);
      this.geometries.push(geometry);
      const mesh = new THREE.Mesh(geometry, bySide[side]);
      mesh.castShadow = true;
      mesh.name = name;
      this.group.add(mesh);
      this.limbs.push({ joint, parent, mesh, side });
    });
  }

  /** Places every limb. `positions`: joints × 3 world positions (metres, Y up). */
  update(positions: ArrayLike<number>): void {
    for (const limb of this.limbs) {
      read(positions, limb.parent, scratchA);
      read(positions, limb.joint, scratchB);
      scratchDir.subVectors(scratchB, scratchA);
      const length = scratchDir.length();
      limb.mesh.position.copy(scratchA);
      if (length > 1e-6) limb.mesh.quaternion.setFromUnitVectors(UP, scratchDir.divideScalar(length));
    }
    if (this.head) {
      read(positions, this.head.parent, scratchA);
      read(positions, this.head.joint, scratchB);
      // The head sphere sits a little above the head bone's middle, on its axis.
      this.head.mesh.position.lerpVectors(scratchA, scratchB, 0.6);
    }
  }

  /** Draws the bones of `colours` (joint → colour: the bone that ends at that joint) in those
   *  colours and every other bone grey (the roles view), or gives each its own again (null). */
  setRoleColours(colours: ReadonlyMap<number, number> | null): void {
    if (!this.roleMaterials) {
      this.roleMaterials = new Map();
      for (const limb of this.limbs) this.ownMaterial.set(limb.joint, limb.mesh.material as THREE.MeshStandardMaterial);
      if (this.head) this.ownMaterial.set(this.head.joint, this.head.mesh.material as THREE.MeshStandardMaterial);
    }
    const material = (color: number): THREE.MeshStandardMaterial => {
      let m = this.roleMaterials!.get(color);
      if (!m) {
        m = new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.0 });
        this.roleMaterials!.set(color, m);
        this.materials.push(m);
      }
      return m;
    };
    const meshes = [...this.limbs, ...(this.head ? [this.head] : [])];
    for (const part of meshes) {
      part.mesh.material = colours
        ? material(colours.get(part.joint) ?? UNASSIGNED)
        : this.ownMaterial.get(part.joint)!;
    }
    this.roleColours = colours ? meshes.filter((p) => colours.has(p.joint)).length : 0;
  }

  /** How many limbs are drawn as left, right and centre (their own colours), for tests. */
  get sides(): Record<Side, number> {
    const count: Record<Side, number> = { left: 0, right: 0, centre: 0 };
    for (const limb of this.limbs) count[limb.side] += 1;
    return count;
  }

  /** How many bones the roles view colours now (0 when it is off), for tests. */
  get roleColouredBones(): number {
    return this.roleColours;
  }

  /** Tints the whole body (e.g. while a transition blends), or removes the tint with null. */
  setTint(color: number | null): void {
    if (this.tint === color) return;
    this.tint = color;
    for (const m of this.materials) {
      m.emissive.setHex(color ?? 0x000000);
      m.emissiveIntensity = color === null ? 0 : 0.45;
    }
  }

  /** Draws the body faint and see-through (a teaching view's drawing over it reads first), or
   *  solid again. */
  setGhost(on: boolean): void {
    if (this.ghost === on) return;
    this.ghost = on;
    for (const m of this.materials) {
      m.transparent = on;
      m.opacity = on ? 0.28 : 1;
      m.depthWrite = !on;
      m.needsUpdate = true;
    }
  }

  get ghosted(): boolean {
    return this.ghost;
  }

  dispose(): void {
    for (const g of this.geometries) g.dispose();
    for (const m of this.materials) m.dispose();
  }
}

function read(positions: ArrayLike<number>, joint: number, into: THREE.Vector3): THREE.Vector3 {
  const i = joint * 3;
  return into.set(positions[i] ?? 0, positions[i + 1] ?? 0, positions[i + 2] ?? 0);
}
