/**
 * What the locomotion planner draws on the floor of the 3D view: the target path (a teal
 * ribbon, with a start ring, an arrow for the start direction, an end ring and drag handles),
 * and the planned root trajectory (a magenta ribbon beside it). Ribbons are flat meshes a few
 * millimetres above y = 0, not GL lines: SwiftShader draws lines one pixel wide and drops those
 * that cross the near plane.
 */

import * as THREE from 'three';
import { startDirection, type FloorPoint } from './path';

/** Colours shared with the legend (style.css uses the same values). */
export const TARGET_COLOR = '#0e8a7e';
export const PLANNED_COLOR = '#c2417f';
const HANDLE_HOT = 0xf29d38;

const TARGET_WIDTH = 0.1;
const PLANNED_WIDTH = 0.045;

/** A flat strip of `width` along `points` at height `y` (mitred joins, capped at 3× width). */
export function ribbonGeometry(points: readonly FloorPoint[], width: number, y: number): THREE.BufferGeometry {
  const n = points.length;
  const geometry = new THREE.BufferGeometry();
  if (n < 2) return geometry;
  const positions = new Float32Array(n * 2 * 3);
  const half = width / 2;
  for (let i = 0; i < n; i++) {
    const p = points[i]!;
    const prev = points[Math.max(0, i - 1)]!;
    const next = points[Math.min(n - 1, i + 1)]!;
    // Tangent: the mean of the neighbouring segments' directions.
    let tx = 0;
    let tz = 0;
    const add = (a: FloorPoint, b: FloorPoint): void => {
      const len = Math.hypot(b[0] - a[0], b[1] - a[1]);
      if (len > 1e-9) {
        tx += (b[0] - a[0]) / len;
        tz += (b[1] - a[1]) / len;
      }
    };
    add(prev, p);
    add(p, next);
    const tl = Math.hypot(tx, tz) || 1;
    tx /= tl;
    tz /= tl;
    // Mitre: the offset grows as 1 / cos(half the turn), capped.
    let scale = 1;
    if (i > 0 && i < n - 1) {
      const len = Math.hypot(p[0] - prev[0], p[1] - prev[1]);
      if (len > 1e-9) {
        const cos = ((p[0] - prev[0]) * tx + (p[1] - prev[1]) * tz) / len;
        scale = Math.min(3, 1 / Math.max(cos, 1e-3));
      }
    }
    const nx = -tz * half * scale;
    const nz = tx * half * scale;
    positions.set([p[0] + nx, y, p[1] + nz, p[0] - nx, y, p[1] - nz], i * 6);
  }
  const index: number[] = [];
  for (let i = 0; i < n - 1; i++) {
    const a = i * 2;
    index.push(a, a + 1, a + 2, a + 1, a + 3, a + 2);
  }
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setIndex(index);
  return geometry;
}

export function flatMaterial(color: THREE.ColorRepresentation, opacity = 1): THREE.MeshBasicMaterial {
  return new THREE.MeshBasicMaterial({
    color,
    transparent: opacity < 1,
    opacity,
    depthWrite: false,
    toneMapped: false,
    side: THREE.DoubleSide,
    polygonOffset: true,
    polygonOffsetFactor: -2,
    polygonOffsetUnits: -2,
  });
}

/** Lies a flat mesh (made in the XY plane) on the floor at height y. */
function onFloor<T extends THREE.Object3D>(object: T, y: number, renderOrder: number): T {
  object.rotation.x = -Math.PI / 2;
  object.position.y = y;
  object.renderOrder = renderOrder;
  return object;
}

export class PathLayer {
  readonly group = new THREE.Group();
  private readonly target: THREE.Mesh;
  private readonly planned: THREE.Mesh;
  private readonly preview: THREE.Mesh;
  private readonly start: THREE.Group;
  private readonly end: THREE.Mesh;
  private readonly handles = new THREE.Group();
  private readonly handleGeometry = new THREE.CircleGeometry(0.075, 20);
  private readonly handleRing = new THREE.RingGeometry(0.075, 0.1, 20);
  private readonly handleMaterial = flatMaterial(0xffffff);
  private readonly handleRingMaterial = flatMaterial(TARGET_COLOR);
  private readonly handleHotMaterial = flatMaterial(HANDLE_HOT);
  private hot = -1;
  private handleIndices: number[] = [];

  constructor() {
    this.group.name = 'walk-path-layer';
    this.target = new THREE.Mesh(new THREE.BufferGeometry(), flatMaterial(TARGET_COLOR, 0.6));
    this.target.renderOrder = 2;
    this.planned = new THREE.Mesh(new THREE.BufferGeometry(), flatMaterial(PLANNED_COLOR, 0.95));
    this.planned.renderOrder = 3;
    this.preview = new THREE.Mesh(new THREE.BufferGeometry(), flatMaterial(TARGET_COLOR, 0.45));
    this.preview.renderOrder = 2;

    // Start: a ring round the first point and an arrow along the first segment (+X of the group).
    this.start = new THREE.Group();
    const ring = onFloor(new THREE.Mesh(new THREE.RingGeometry(0.13, 0.19, 32), flatMaterial(TARGET_COLOR)), 0.007, 4);
    const arrowShape = new THREE.Shape();
    arrowShape.moveTo(0.42, 0);
    arrowShape.lineTo(0.22, 0.11);
    arrowShape.lineTo(0.22, -0.11);
    arrowShape.closePath();
    const arrow = onFloor(new THREE.Mesh(new THREE.ShapeGeometry(arrowShape), flatMaterial(TARGET_COLOR)), 0.007, 4);
    this.start.add(ring, arrow);
    this.end = onFloor(new THREE.Mesh(new THREE.RingGeometry(0.09, 0.19, 32), flatMaterial(TARGET_COLOR, 0.9)), 0.007, 4);

    this.group.add(this.target, this.planned, this.preview, this.start, this.end, this.handles);
    this.setTarget([]);
    this.setPlanned(null);
    this.setPreview([]);
  }

  /** The target path (the ribbon, start ring and arrow, end ring). */
  setTarget(points: readonly FloorPoint[]): void {
    this.replace(this.target, ribbonGeometry(points, TARGET_WIDTH, 0.005));
    const first = points[0];
    const dir = startDirection(points);
    this.start.visible = !!first;
    if (first) {
      this.start.position.set(first[0], 0, first[1]);
      // The arrow points along +X in the group: turn the group to the first segment's heading.
      this.start.rotation.set(0, dir ? Math.atan2(-dir[1], dir[0]) : 0, 0);
      this.start.children[1]!.visible = !!dir;
    }
    const last = points.at(-1);
    this.end.visible = points.length > 1 && !!last;
    if (last) this.end.position.set(last[0], 0.007, last[1]);
  }

  /** The planned root trajectory (null: none). */
  setPlanned(points: readonly FloorPoint[] | null): void {
    this.replace(this.planned, ribbonGeometry(points ?? [], PLANNED_WIDTH, 0.009));
  }

  /** A faint ribbon: the stroke or polyline being drawn, before it becomes the path. */
  setPreview(points: readonly FloorPoint[]): void {
    this.replace(this.preview, ribbonGeometry(points, TARGET_WIDTH, 0.006));
  }

  /** Drag handles at these points of `points` (indices). */
  setHandles(points: readonly FloorPoint[], indices: readonly number[]): void {
    this.handles.clear();
    this.handleIndices = [...indices];
    for (const i of indices) {
      const p = points[i];
      if (!p) continue;
      const handle = new THREE.Group();
      handle.add(
        onFloor(new THREE.Mesh(this.handleGeometry, this.handleMaterial), 0.011, 5),
        onFloor(new THREE.Mesh(this.handleRing, this.handleRingMaterial), 0.011, 5),
      );
      handle.position.set(p[0], 0, p[1]);
      this.handles.add(handle);
    }
    this.hot = -1;
  }

  /** Marks the handle at path index `index` as the one under the pointer (-1: none). */
  setHot(index: number): void {
    if (index === this.hot) return;
    this.hot = index;
    this.handles.children.forEach((handle, k) => {
      const on = this.handleIndices[k] === index;
      handle.scale.setScalar(on ? 1.5 : 1);
      const ring = handle.children[1] as THREE.Mesh;
      ring.material = on ? this.handleHotMaterial : this.handleRingMaterial;
    });
  }

  private replace(mesh: THREE.Mesh, geometry: THREE.BufferGeometry): void {
    mesh.geometry.dispose();
    mesh.geometry = geometry;
    mesh.visible = geometry.getAttribute('position') !== undefined;
  }
}
