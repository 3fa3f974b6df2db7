/**
 * The 3D view: floor, lights, orbit camera and the mannequin of the current clip.
 *
 * Sized for software rendering (headless tests run on SwiftShader): the pixel ratio is capped,
 * there is one shadow-casting light with a small shadow map whose frustum follows the character,
 * and antialiasing can be turned off.
 */

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import type { SkeletonInfo } from './core/types';
import { Mannequin } from './mannequin';

const BACKGROUND = 0xd9dfe6;
/** How fast the camera catches up with the character (1/s; higher is stiffer). */
const FOLLOW_RATE = 2.5;
/** Camera placement for a clip that travels: metres to the side, ahead, and above the root. */
const SIDE_DISTANCE = 3.6;
const AHEAD = 1.3;
const CAMERA_RISE = 0.6;

const FLOOR_SIZE = 200;
/** Metres covered by one tile of the grid texture: five 1 m cells, a darker line every 5 m. */
const GRID_TILE = 5;

/** One tile of the floor grid: light floor, thin lines every metre, stronger ones at the edges. */
function gridTexture(): THREE.CanvasTexture {
  const size = 512;
  const cell = size / GRID_TILE;
  const canvas = document.createElement('canvas');
  canvas.width = size;
  canvas.height = size;
  const g = canvas.getContext('2d');
  if (g) {
    g.fillStyle = '#eef0f3';
    g.fillRect(0, 0, size, size);
    g.fillStyle = '#d3d8de';
    for (let i = 1; i < GRID_TILE; i++) {
      g.fillRect(i * cell - 1, 0, 2, size);
      g.fillRect(0, i * cell - 1, size, 2);
    }
    // Half of each 5 m line on either edge, so neighbouring tiles join into one line.
    g.fillStyle = '#b8c0c9';
    g.fillRect(0, 0, 2, size);
    g.fillRect(size - 2, 0, 2, size);
    g.fillRect(0, 0, size, 2);
    g.fillRect(0, size - 2, size, 2);
  }
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  texture.wrapS = THREE.RepeatWrapping;
  texture.wrapT = THREE.RepeatWrapping;
  return texture;
}

export interface ViewerOptions {
  antialias: boolean;
}

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
  private readonly controls: OrbitControls;
  private readonly sun = new THREE.DirectionalLight(0xffffff, 2.2);
  private mannequin: Mannequin | null = null;
  private trail: THREE.Line | null = null;
  /** Where the camera wants to look: the character's root over the ground, at a steady height. */
  private readonly focus = new THREE.Vector3(0, 0.9, 0);
  private readonly scratch = new THREE.Vector3();

  constructor(private readonly container: HTMLElement, options: ViewerOptions) {
    this.renderer = new THREE.WebGLRenderer({ antialias: options.antialias, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 1.5));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.renderer.toneMapping = THREE.NeutralToneMapping;
    this.renderer.domElement.setAttribute('aria-label', '3D view of the current clip');
    container.appendChild(this.renderer.domElement);

    this.scene.background = new THREE.Color(BACKGROUND);
    this.scene.fog = new THREE.Fog(BACKGROUND, 10, 38);

    this.scene.add(new THREE.HemisphereLight(0xf4f6fb, 0xb9b2a6, 1.5));
    this.sun.position.set(3, 6, 2.5);
    this.sun.castShadow = true;
    this.sun.shadow.mapSize.set(1024, 1024);
    const s = this.sun.shadow.camera;
    s.left = -2.5;
    s.right = 2.5;
    s.top = 2.5;
    s.bottom = -2.5;
    s.near = 0.5;
    s.far = 15;
    this.sun.shadow.bias = -0.0005;
    this.sun.shadow.normalBias = 0.02;
    this.sun.shadow.radius = 3;
    this.scene.add(this.sun, this.sun.target);

    // The grid is a texture on the floor rather than a GridHelper: SwiftShader drops GL lines
    // that cross the near plane, which loses every grid line that passes under the camera.
    const grid = gridTexture();
    grid.anisotropy = Math.min(8, this.renderer.capabilities.getMaxAnisotropy());
    grid.repeat.set(FLOOR_SIZE / GRID_TILE, FLOOR_SIZE / GRID_TILE);
    const floor = new THREE.Mesh(
      new THREE.PlaneGeometry(FLOOR_SIZE, FLOOR_SIZE),
      new THREE.MeshStandardMaterial({ map: grid, roughness: 1 }),
    );
    floor.rotation.x = -Math.PI / 2;
    floor.receiveShadow = true;
    this.scene.add(floor);

    this.camera.position.set(2.9, 1.6, 3.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(this.focus);
    this.controls.enableDamping = true;
    this.controls.minDistance = 1;
    this.controls.maxDistance = 25;
    this.controls.maxPolarAngle = Math.PI * 0.495; // stay above the floor
    this.controls.update();

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  /** Builds the mannequin for a skeleton (replacing the previous one). */
  setSkeleton(skeleton: SkeletonInfo): void {
    if (this.mannequin?.skeleton === skeleton) return;
    if (this.mannequin) {
      this.scene.remove(this.mannequin.group);
      this.mannequin.dispose();
    }
    this.mannequin = new Mannequin(skeleton);
    this.scene.add(this.mannequin.group);
  }

  /**
   * Draws the root's path over the ground for the current clip and points the camera at its
   * first frame. `rootPath`: frames × 3 positions.
   */
  setClip(rootPath: Float32Array, height: number): void {
    if (this.trail) {
      this.scene.remove(this.trail);
      this.trail.geometry.dispose();
      (this.trail.material as THREE.Material).dispose();
    }
    const points = new Float32Array(rootPath.length);
    for (let i = 0; i < rootPath.length; i += 3) {
      points[i] = rootPath[i] ?? 0;
      points[i + 1] = 0.004;
      points[i + 2] = rootPath[i + 2] ?? 0;
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(points, 3));
    this.trail = new THREE.Line(
      geometry,
      new THREE.LineBasicMaterial({ color: 0x5b7fa8, transparent: true, opacity: 0.55 }),
    );
    this.scene.add(this.trail);

    // Frame the new clip: look at its first frame; for a clip that travels, from the side and a
    // little ahead, where a gait reads best (from the side the camera was already on).
    const offset = this.scratch.subVectors(this.camera.position, this.controls.target);
    const frames = rootPath.length / 3;
    const dx = (rootPath[(frames - 1) * 3] ?? 0) - (rootPath[0] ?? 0);
    const dz = (rootPath[(frames - 1) * 3 + 2] ?? 0) - (rootPath[2] ?? 0);
    const travel = Math.hypot(dx, dz);
    if (travel > 0.5) {
      const fx = dx / travel;
      const fz = dz / travel;
      const side = offset.x * -fz + offset.z * fx >= 0 ? 1 : -1;
      offset.set(side * -fz * SIDE_DISTANCE + fx * AHEAD, CAMERA_RISE, side * fx * SIDE_DISTANCE + fz * AHEAD);
    }
    this.controls.target.set(rootPath[0] ?? 0, height, rootPath[2] ?? 0);
    this.camera.position.copy(this.controls.target).add(offset);
    this.focus.copy(this.controls.target);
  }

  /** Poses the mannequin. `positions`: joints × 3; the root (joint 0) is followed by the camera. */
  setPose(positions: ArrayLike<number>): void {
    this.mannequin?.update(positions);
    this.focus.x = positions[0] ?? 0;
    this.focus.z = positions[2] ?? 0;
  }

  /** Tints the mannequin (null: its own colours). */
  setTint(color: number | null): void {
    this.mannequin?.setTint(color);
  }

  /** Advances the camera follow by `dt` seconds and draws a frame. */
  render(dt: number): void {
    const t = 1 - Math.exp(-FOLLOW_RATE * dt);
    const target = this.controls.target;
    const delta = this.scratch.set(this.focus.x, this.focus.y, this.focus.z).sub(target).multiplyScalar(t);
    target.add(delta);
    this.camera.position.add(delta);
    this.controls.update(dt);

    // The shadow frustum is small; keep it around the character.
    this.sun.target.position.set(target.x, 0, target.z);
    this.sun.position.set(target.x + 3, 6, target.z + 2.5);

    this.renderer.render(this.scene, this.camera);
  }

  private resize(): void {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }
}
