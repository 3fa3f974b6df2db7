/**
 * The 3D view: floor, lights, orbit camera and the mannequin of the current clip.
 *
 * Two cameras that follow: a clip that travels is followed softly by its root (the library's
 * view), and a planned walk by the follow camera (follow-camera.ts: the character at a useful
 * size, at a reach the target too), which only moves the camera while it watches a playback
 * and the user does not hold the camera. The "Follow camera" switch turns both off.
 *
 * Sized for software rendering (headless tests run on SwiftShader): the pixel ratio is capped,
 * there is one shadow-casting light with a small shadow map whose frustum follows the character,
 * and antialiasing can be turned off.
 */

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { TransformControls } from 'three/addons/controls/TransformControls.js';
import type { Footprint, SkeletonInfo } from './core/types';
import { FollowCamera, type FollowMotion, type FreeBand } from './follow-camera';
import { Mannequin } from './mannequin';
import type { FloorPoint } from './walk/path';

const BACKGROUND = 0xd9dfe6;
/** Drawing on change (see `Viewer.dirty`): after input on the page, frames are drawn for this
 *  long (a drag, a typed number, a tool's preview); at rest, one at least this often. */
const INPUT_LIVE_MS = 1500;
const IDLE_DRAW_MS = 250;
/** How fast the camera catches up with the character (1/s; higher is stiffer). */
const FOLLOW_RATE = 2.5;
/** Camera placement for a clip that travels: metres to the side, ahead, and above the root. */
const SIDE_DISTANCE = 3.6;
const AHEAD = 1.3;
const CAMERA_RISE = 0.6;

const FLOOR_SIZE = 200;
/** A footprint: its width, and how far behind the ankle the heel reaches (m). */
const FOOTPRINT_WIDTH = 0.09;
const FOOTPRINT_HEEL = 0.05;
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

/** How `setClip` treats a new motion. */
export interface ClipViewOptions {
  /** Draw the root's path over the ground (default true). */
  trail?: boolean;
  /** Point the camera at the motion's first frame (default true). */
  frame?: boolean;
}

/** Camera pitch over the floor when framing an area of it (the locomotion planner's view). */
const FLOOR_VIEW_PITCH = (56 * Math.PI) / 180;
/** Its azimuth: from behind the area's −Z side, a little to the +X side. */
const FLOOR_VIEW_AZIMUTH = (-160 * Math.PI) / 180;

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  private characterHidden = false;
  private characterGhost = false;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
  private readonly controls: OrbitControls;
  private readonly sun = new THREE.DirectionalLight(0xffffff, 2.2);
  private mannequin: Mannequin | null = null;
  private roleColours: { skeleton: SkeletonInfo; colours: ReadonlyMap<number, number> } | null = null;
  private trail: THREE.Line | null = null;
  /** Footprints of the motion shown (where its feet are planted), and whether they are drawn. */
  private readonly footprints = new THREE.Group();
  private readonly footprintGeometry = new THREE.PlaneGeometry(1, 1).rotateX(-Math.PI / 2);
  private readonly footprintMaterials = {
    left: new THREE.MeshBasicMaterial({ color: 0x3f6fb0, transparent: true, opacity: 0.45, depthWrite: false }),
    right: new THREE.MeshBasicMaterial({ color: 0xc0702a, transparent: true, opacity: 0.45, depthWrite: false }),
  };
  /** Where the camera wants to look: the character's root over the ground, at a steady height. */
  private readonly focus = new THREE.Vector3(0, 0.9, 0);
  private readonly scratch = new THREE.Vector3();
  /** The character's root over the floor (the shadow follows it when the camera does not). */
  private readonly rootAt = new THREE.Vector3();
  private readonly raycaster = new THREE.Raycaster();
  private readonly floorPlane = new THREE.Plane(new THREE.Vector3(0, 1, 0), 0);
  /** The "Follow camera" switch: off, neither the clip follow nor the follow camera moves it. */
  private followOn = true;
  /** The planner's floor view: fog pushed back with the camera's distance, farther zoom; the
   *  clip follow is off and the follow camera watches planned walks. */
  private floorView = false;
  /** The follow camera of planned walks (see follow-camera.ts). */
  private readonly followCam: FollowCamera;
  /** Who owns the left button: 'tool' while a drawing tool of the planner is active. */
  private leftOwner: 'orbit' | 'tool' = 'orbit';
  /** A planned walk plays that the follow camera leaves alone because a drawing tool is
   *  active: it takes over if the user picks Move view while it plays. */
  private unwatched = false;
  /** The pose shown (joints × 3) and its frame (fractional). */
  private pose = new Float32Array(0);
  private cursor = 0;
  /** The hand joint and target of the reach shown, if any (for the test hooks). */
  private reachMarks: { hand: number; target: [number, number, number] } | null = null;
  /** Overlays over the view's top and bottom edges (tool bar, legend): the follow camera keeps
   *  the character out from under them. */
  private overlays: { top: HTMLElement[]; bottom: HTMLElement[] } = { top: [], bottom: [] };
  /** Drawing on change: a frame is drawn when something may have changed since the last —
   *  `invalidate()`d, a new pose, the camera moved, the canvas resized, input on the page in
   *  the last `INPUT_LIVE_MS` — and at least every `IDLE_DRAW_MS` whatever happens (a change
   *  nobody reported shows that late at worst). At rest the view costs next to nothing (a
   *  software renderer spent a core drawing the same frame). */
  private dirty = true;
  private lastDrawn = -Infinity;
  private lastInput = -Infinity;
  private readonly drawnCamera = new THREE.Matrix4();
  private readonly drawnProjection = new THREE.Matrix4();
  /** Frames drawn since the page loaded (the test hooks). */
  drawnFrames = 0;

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
    this.footprints.name = 'footprints';
    this.scene.add(this.footprints);

    this.camera.position.set(2.9, 1.6, 3.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(this.focus);
    this.controls.enableDamping = true;
    this.controls.minDistance = 1;
    this.controls.maxDistance = 25;
    this.controls.maxPolarAngle = Math.PI * 0.495; // stay above the floor
    this.controls.update();

    // The follow camera yields while the user orbits, pans or zooms (and follows again a
    // moment after); a press of a drawing tool on the view (drawing, dragging the path) stops
    // it for the rest of the playback.
    this.followCam = new FollowCamera(this.camera, this.controls.target);
    this.controls.addEventListener('start', () => this.followCam.hold('orbit'));
    this.controls.addEventListener('end', () => this.followCam.release('orbit'));
    this.renderer.domElement.addEventListener('pointerdown', (e) => {
      if (e.button === 0 && this.leftOwner === 'tool') this.leaveToTool();
    });

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    const input = (): void => {
      this.lastInput = performance.now();
    };
    for (const type of ['pointerdown', 'pointermove', 'pointerup', 'wheel', 'keydown', 'keyup', 'input', 'change']) {
      window.addEventListener(type, input, { capture: true, passive: true });
    }
  }

  /** Something drawn in the view changed: the next frame is drawn. */
  invalidate(): void {
    this.dirty = true;
  }

  /** Builds the mannequin for a skeleton (replacing the previous one). */
  setSkeleton(skeleton: SkeletonInfo): void {
    this.dirty = true;
    if (this.mannequin?.skeleton === skeleton) return;
    if (this.mannequin) {
      this.scene.remove(this.mannequin.group);
      this.mannequin.dispose();
    }
    this.mannequin = new Mannequin(skeleton);
    this.mannequin.group.visible = !this.characterHidden;
    this.scene.add(this.mannequin.group);
    if (this.roleColours?.skeleton === skeleton) this.mannequin.setRoleColours(this.roleColours.colours);
    this.mannequin.setGhost(this.characterGhost);
  }

  /** Draws the character faint and see-through (while FABRIK's steps are drawn over it), or
   *  solid again. */
  setCharacterGhost(on: boolean): void {
    this.dirty = true;
    this.characterGhost = on;
    this.mannequin?.setGhost(on);
  }

  get characterGhosted(): boolean {
    return this.mannequin?.ghosted ?? false;
  }

  /** Hides the character (while the distance's point clouds are shown in its place; the camera
   *  then stops following it) or shows it again. */
  setCharacterVisible(visible: boolean): void {
    this.dirty = true;
    this.characterHidden = !visible;
    if (this.mannequin) this.mannequin.group.visible = visible;
  }

  /** The canvas the view draws on (pointer input for the path tool). */
  get canvas(): HTMLCanvasElement {
    return this.renderer.domElement;
  }

  /**
   * A translate gizmo on `object` (the reach target): the camera holds still while it is
   * dragged; `onMove` follows the drag, `onDrop` comes when it ends.
   */
  attachGizmo(object: THREE.Object3D, onMove: () => void, onDrop: () => void): TransformControls {
    this.dirty = true;
    const gizmo = new TransformControls(this.camera, this.renderer.domElement);
    gizmo.setMode('translate');
    gizmo.setSize(0.7);
    gizmo.attach(object);
    gizmo.addEventListener('objectChange', onMove);
    gizmo.addEventListener('change', () => this.invalidate());
    gizmo.addEventListener('dragging-changed', (e) => {
      const dragging = Boolean((e as unknown as { value: boolean }).value);
      this.controls.enabled = !dragging;
      if (dragging) this.followCam.hold('gizmo');
      else this.followCam.release('gizmo');
      if (!dragging) onDrop();
    });
    this.scene.add(gizmo.getHelper());
    return gizmo;
  }

  /** Adds something to the scene (the planner's floor drawings). */
  add(object: THREE.Object3D): void {
    this.dirty = true;
    this.scene.add(object);
  }

  /**
   * Who gets the left mouse button (and one-finger touch): 'orbit' (the camera) or 'tool' (the
   * page's own pointer handlers; the camera then still pans with the right button and zooms
   * with the wheel).
   */
  setLeftButton(owner: 'orbit' | 'tool'): void {
    this.leftOwner = owner;
    // Picking Move view during a walk: the camera follows it; a drawing tool: it stays.
    if (owner === 'orbit' && this.unwatched && this.floorView && this.followOn) {
      this.unwatched = false;
      this.followCam.watch();
    } else if (owner === 'tool') {
      this.leaveToTool();
    }
    this.controls.mouseButtons.LEFT = owner === 'orbit' ? THREE.MOUSE.ROTATE : null;
    this.controls.touches.ONE = owner === 'orbit' ? THREE.TOUCH.ROTATE : null;
  }

  /** The floor point (y = 0) under a pointer at client coordinates, or null (above the horizon). */
  floorPoint(clientX: number, clientY: number): FloorPoint | null {
    const rect = this.canvas.getBoundingClientRect();
    if (rect.width === 0 || rect.height === 0) return null;
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const hit = this.raycaster.ray.intersectPlane(this.floorPlane, this.scratch);
    if (!hit) return null;
    if (hit.distanceTo(this.camera.position) > 150) return null;
    return [hit.x, hit.z];
  }

  /** Where floor point (x, 0, z) is on screen, in client (CSS) pixels; null if behind the camera. */
  floorToScreen(x: number, z: number): { x: number; y: number } | null {
    const rect = this.canvas.getBoundingClientRect();
    this.camera.updateMatrixWorld();
    const v = new THREE.Vector3(x, 0, z).project(this.camera);
    if (v.z < -1 || v.z > 1) return null;
    return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
  }

  /**
   * The planner's floor view on or off: on, the camera stops following the character, may go
   * farther, and the fog keeps its distance; off, the usual follow camera comes back.
   */
  setFloorView(on: boolean): void {
    this.dirty = true;
    this.floorView = on;
    this.followCam.stop();
    this.unwatched = false;
    this.controls.maxDistance = on ? 60 : 25;
    // The last clip's root trail would read as a path on the floor: hidden while planning.
    if (this.trail) this.trail.visible = !on;
    if (!on) {
      const fog = this.scene.fog as THREE.Fog;
      fog.near = 10;
      fog.far = 38;
      this.controls.target.y = this.focus.y;
    }
  }

  /** Looks down at an area of the floor from the planner's angle, so all of it is in view. */
  frameFloor(area: { minX: number; maxX: number; minZ: number; maxZ: number }, margin = 0.6): void {
    const cx = (area.minX + area.maxX) / 2;
    const cz = (area.minZ + area.maxZ) / 2;
    const radius = Math.hypot(area.maxX - area.minX, area.maxZ - area.minZ) / 2 + margin;
    const vertical = THREE.MathUtils.degToRad(this.camera.fov);
    const horizontal = 2 * Math.atan(Math.tan(vertical / 2) * this.camera.aspect);
    const distance = Math.min(55, (radius / Math.sin(Math.min(vertical, horizontal) / 2)) * 0.92);
    const target = new THREE.Vector3(cx, 0, cz);
    const offset = new THREE.Vector3(
      Math.cos(FLOOR_VIEW_PITCH) * Math.sin(FLOOR_VIEW_AZIMUTH),
      Math.sin(FLOOR_VIEW_PITCH),
      Math.cos(FLOOR_VIEW_PITCH) * Math.cos(FLOOR_VIEW_AZIMUTH),
    ).multiplyScalar(distance);
    // The view is placed (the planner opens, Fit view, a direct walk-and-reach): the follow
    // camera lets it be until the next playback.
    this.followCam.stop();
    this.controls.target.copy(target);
    this.camera.position.copy(target).add(offset);
    this.focus.copy(target);
    this.controls.update();
  }

  /**
   * Looks at a sphere (`centre`, `radius`, metres) from the direction `from` (toward the
   * camera; need not be unit): a close-up of a detail, such as FABRIK's steps at the arm. The
   * follow camera lets it be until the next playback.
   */
  frameSphere(centre: readonly [number, number, number], radius: number, from: readonly [number, number, number]): void {
    // Fit the sphere in the band of the view no overlay covers, its centre at the band's middle.
    const band = this.freeBand();
    const tanV = Math.tan(THREE.MathUtils.degToRad(this.camera.fov) / 2);
    const halfBand = Math.max(0.15, (band.top - band.bottom) / 2);
    const vertical = Math.atan(tanV * halfBand);
    const horizontal = Math.atan(tanV * this.camera.aspect);
    const distance = radius / Math.sin(Math.min(vertical, horizontal));
    const dir = new THREE.Vector3(from[0], from[1], from[2]);
    if (!(dir.lengthSq() > 1e-12)) dir.set(0, 0.3, 1);
    dir.normalize();
    const centreV = new THREE.Vector3(centre[0], centre[1], centre[2]);
    // The camera's up on screen, and how far the orbit target must sit from the centre along
    // it for the centre to show at the band's middle (NDC height (top + bottom) / 2).
    const right = new THREE.Vector3().crossVectors(new THREE.Vector3(0, 1, 0), dir).normalize();
    const up = new THREE.Vector3().crossVectors(dir, right).normalize();
    const mid = (band.top + band.bottom) / 2;
    const target = centreV.clone().addScaledVector(up, -mid * tanV * distance);
    this.followCam.stop();
    this.controls.target.copy(target);
    this.camera.position.copy(target).addScaledVector(dir, distance);
    this.focus.copy(target);
    this.controls.update();
  }

  /**
   * Draws the root's path over the ground for the current clip and points the camera at its
   * first frame (unless `options` say otherwise). `rootPath`: frames × 3 positions.
   */
  setClip(rootPath: Float32Array, height: number, options: ClipViewOptions = {}): void {
    this.dirty = true;
    if (this.trail) {
      this.scene.remove(this.trail);
      this.trail.geometry.dispose();
      (this.trail.material as THREE.Material).dispose();
      this.trail = null;
    }
    if (options.trail === false) {
      if (options.frame !== false) this.frameClip(rootPath, height);
      return;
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
    this.trail.visible = !this.floorView;
    this.scene.add(this.trail);
    if (options.frame !== false) this.frameClip(rootPath, height);
  }

  private frameClip(rootPath: Float32Array, height: number): void {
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

  /** Poses the mannequin. `positions`: joints × 3; the root (joint 0) is followed by the camera.
   *  `cursor`: the frame shown (fractional), for the follow camera. */
  setPose(positions: ArrayLike<number>, cursor = 0): void {
    if (!this.dirty && cursor === this.cursor && samePose(this.pose, positions)) return;
    this.dirty = true;
    this.mannequin?.update(positions);
    if (this.pose.length !== positions.length) this.pose = new Float32Array(positions.length);
    this.pose.set(positions);
    this.cursor = cursor;
    this.rootAt.set(positions[0] ?? 0, 0, positions[2] ?? 0);
    // (A hidden character is not followed: what took its place is framed.)
    if (this.characterHidden) return;
    this.focus.x = positions[0] ?? 0;
    this.focus.z = positions[2] ?? 0;
  }

  // -------------------------------------------------------------------------------------------
  // The follow camera

  /** The "Follow camera" switch. Off: the camera stays where it is. */
  setFollowEnabled(on: boolean): void {
    this.followOn = on;
    this.followCam.enabled = on;
  }

  get followEnabled(): boolean {
    return this.followOn;
  }

  /** Whether the follow camera moves the camera now. */
  get following(): boolean {
    return this.floorView && this.followCam.following;
  }

  /** Whether it watches a playback but yields to the user (holding the camera, or a moment
   *  after). */
  get followYielding(): boolean {
    return this.floorView && this.followCam.yielding;
  }

  /** The planned walk shown (null: none): what the follow camera follows. */
  setFollowMotion(motion: FollowMotion | null): void {
    this.followCam.stop();
    this.followCam.setMotion(motion);
    const r = motion?.reach;
    this.reachMarks = r ? { hand: r.hand, target: [...r.target] } : null;
  }

  /**
   * The planned walk starts playing. `asked`: the user asked to see it (Play, space, the Walk
   * or "Walk and reach" button, the switch turned on), rather than a walk that plays by itself
   * once planned after an edit of the path. In Move view every playback is followed; while a
   * drawing tool has the left button, only one the user asked for, until a press on the view:
   * otherwise the camera stays where the user is drawing.
   */
  watchPlayback(asked: boolean): void {
    if (!this.floorView || !this.followOn) return;
    if (this.leftOwner === 'tool' && !asked) {
      this.followCam.stop();
      this.unwatched = true;
      return;
    }
    this.unwatched = false;
    this.followCam.watch();
  }

  /** The playback stopped (pause, its end): the camera stays where it is. */
  stopWatching(): void {
    this.followCam.stop();
    this.unwatched = false;
  }

  /** A drawing tool takes the view: the camera stays where it is for the rest of the walk. */
  private leaveToTool(): void {
    if (this.followCam.isWatching) this.unwatched = true;
    this.followCam.stop();
  }

  /** Which overlays cover the view's top and bottom edges (tool bar, legend). */
  setOverlays(top: HTMLElement[], bottom: HTMLElement[]): void {
    this.overlays = { top, bottom };
  }

  /** The canvas and the part of it no shown overlay covers, client px. */
  viewArea(): { left: number; top: number; right: number; bottom: number; freeTop: number; freeBottom: number } {
    const rect = this.canvas.getBoundingClientRect();
    let freeTop = rect.top;
    let freeBottom = rect.bottom;
    for (const el of this.overlays.top) {
      const r = el.getBoundingClientRect();
      if (r.height > 0 && r.width > 0) freeTop = Math.max(freeTop, Math.min(rect.bottom, r.bottom));
    }
    for (const el of this.overlays.bottom) {
      const r = el.getBoundingClientRect();
      if (r.height > 0 && r.width > 0) freeBottom = Math.min(freeBottom, Math.max(rect.top, r.top));
    }
    if (freeBottom - freeTop < rect.height * 0.3) {
      freeTop = rect.top;
      freeBottom = rect.bottom;
    }
    return { left: rect.left, top: rect.top, right: rect.right, bottom: rect.bottom, freeTop, freeBottom };
  }

  /** The free part of the view as NDC heights, for the follow camera. */
  private freeBand(): FreeBand {
    const a = this.viewArea();
    const h = a.bottom - a.top;
    if (!(h > 0)) return { top: 1, bottom: -1 };
    return { top: 1 - (2 * (a.freeTop - a.top)) / h, bottom: 1 - (2 * (a.freeBottom - a.top)) / h };
  }

  /** Where world point `p` is on screen now, client px; null when behind the camera. */
  project(p: readonly [number, number, number]): { x: number; y: number } | null {
    const rect = this.canvas.getBoundingClientRect();
    this.camera.updateMatrixWorld();
    const v = this.scratch.set(p[0], p[1], p[2]).project(this.camera);
    if (v.z < -1 || v.z > 1) return null;
    return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
  }

  /**
   * The mannequin's box on screen now: every vertex of its meshes projected with the camera,
   * client px, and its height as a share of the view's; null without a mannequin or when part
   * of it is behind the camera.
   */
  characterBox(): { left: number; top: number; right: number; bottom: number; height: number; share: number } | null {
    const m = this.mannequin;
    if (!m) return null;
    const rect = this.canvas.getBoundingClientRect();
    this.camera.updateMatrixWorld();
    m.group.updateMatrixWorld(true);
    let minX = Infinity;
    let minY = Infinity;
    let maxX = -Infinity;
    let maxY = -Infinity;
    const v = this.scratch;
    for (const child of m.group.children) {
      if (!(child instanceof THREE.Mesh)) continue;
      const position = (child.geometry as THREE.BufferGeometry).getAttribute('position');
      if (!position) continue;
      for (let i = 0; i < position.count; i++) {
        v.fromBufferAttribute(position, i).applyMatrix4(child.matrixWorld).project(this.camera);
        if (v.z < -1 || v.z > 1) return null;
        minX = Math.min(minX, v.x);
        maxX = Math.max(maxX, v.x);
        minY = Math.min(minY, v.y);
        maxY = Math.max(maxY, v.y);
      }
    }
    if (!Number.isFinite(minX)) return null;
    const left = rect.left + ((minX + 1) / 2) * rect.width;
    const right = rect.left + ((maxX + 1) / 2) * rect.width;
    const top = rect.top + ((1 - maxY) / 2) * rect.height;
    const bottom = rect.top + ((1 - minY) / 2) * rect.height;
    return { left, top, right, bottom, height: bottom - top, share: (bottom - top) / rect.height };
  }

  /** The reach shown: its hand (from the pose shown) and target on screen now; null without. */
  reachOnScreen(): { hand: { x: number; y: number } | null; target: { x: number; y: number } | null } | null {
    const r = this.reachMarks;
    if (!r) return null;
    const i = r.hand * 3;
    const hand: [number, number, number] = [this.pose[i] ?? 0, this.pose[i + 1] ?? 0, this.pose[i + 2] ?? 0];
    return { hand: this.pose.length > i + 2 ? this.project(hand) : null, target: this.project(r.target) };
  }

  /** The camera's position and orbit target, world metres. */
  get cameraPose(): { position: [number, number, number]; target: [number, number, number] } {
    const p = this.camera.position;
    const t = this.controls.target;
    return { position: [p.x, p.y, p.z], target: [t.x, t.y, t.z] };
  }

  /**
   * Draws footprints where the motion's feet are planted (left blue, right orange), from the
   * heel a little behind the ankle to the toe tip; none for null.
   */
  setFootprints(prints: readonly Footprint[] | null): void {
    this.dirty = true;
    this.footprints.clear();
    for (const p of prints ?? []) {
      const [hx, hz] = p.heel;
      const [tx, tz] = p.toe;
      const length = Math.hypot(tx - hx, tz - hz);
      if (!(length > 1e-3)) continue;
      const ux = (tx - hx) / length;
      const uz = (tz - hz) / length;
      const mesh = new THREE.Mesh(this.footprintGeometry, p.left ? this.footprintMaterials.left : this.footprintMaterials.right);
      const full = length + FOOTPRINT_HEEL;
      mesh.scale.set(FOOTPRINT_WIDTH, 1, full);
      // The plane's length runs along local z: turn it onto the heel→toe direction.
      mesh.rotation.y = Math.atan2(ux, uz);
      mesh.position.set(tx - (ux * full) / 2, 0.003, tz - (uz * full) / 2);
      mesh.renderOrder = 1;
      this.footprints.add(mesh);
    }
  }

  /** Shows or hides the footprints. */
  setFootprintsVisible(visible: boolean): void {
    this.dirty = true;
    this.footprints.visible = visible;
  }

  /** How many footprints are drawn now (0 when hidden), for tests. */
  get footprintCount(): number {
    return this.footprints.visible ? this.footprints.children.length : 0;
  }

  /** Colours the mannequin's bones by role (joint → colour; null: their own colours). Kept for
   *  the skeleton it was given for, and dropped when another skeleton is shown. */
  setRoleColours(skeleton: SkeletonInfo, colours: ReadonlyMap<number, number> | null): void {
    this.dirty = true;
    this.roleColours = colours ? { skeleton, colours } : null;
    if (this.mannequin?.skeleton === skeleton) this.mannequin.setRoleColours(colours);
  }

  /** How many of the mannequin's limbs are drawn as left, right and centre, for tests. */
  get mannequinSides(): { left: number; right: number; centre: number } {
    return this.mannequin?.sides ?? { left: 0, right: 0, centre: 0 };
  }

  /** How many bones the roles view colours now, for tests. */
  get roleColouredBones(): number {
    return this.mannequin?.roleColouredBones ?? 0;
  }

  /** Tints the mannequin (null: its own colours). */
  setTint(color: number | null): void {
    this.dirty = true;
    this.mannequin?.setTint(color);
  }

  /** Advances the camera follow by `dt` seconds and draws a frame. */
  render(dt: number): void {
    const target = this.controls.target;
    const clipFollow = !this.floorView && this.followOn;
    if (this.floorView) {
      if (this.followCam.following || this.followCam.yielding) {
        this.followCam.update(dt, this.pose, this.cursor, this.freeBand());
      }
    } else if (clipFollow) {
      const t = 1 - Math.exp(-FOLLOW_RATE * dt);
      const delta = this.scratch.set(this.focus.x, this.focus.y, this.focus.z).sub(target).multiplyScalar(t);
      target.add(delta);
      this.camera.position.add(delta);
    }
    this.controls.update(dt);
    if (this.floorView) {
      // Looking down from far: push the fog back so the floor under the camera stays clear.
      const distance = this.camera.position.distanceTo(target);
      const fog = this.scene.fog as THREE.Fog;
      fog.near = distance + 4;
      fog.far = distance + 32;
    }

    // The shadow frustum is small; keep it around the character.
    const shadowAt = clipFollow ? target : this.rootAt;
    this.sun.target.position.set(shadowAt.x, 0, shadowAt.z);
    this.sun.position.set(shadowAt.x + 3, 6, shadowAt.z + 2.5);

    const now = performance.now();
    this.camera.updateMatrixWorld();
    // (The follow eases the camera in for ever, by ever less: a move under 0.1 mm since the
    // frame drawn is no move.)
    const moved =
      !near(this.drawnCamera, this.camera.matrixWorld) || !near(this.drawnProjection, this.camera.projectionMatrix);
    if (!this.dirty && !moved && now - this.lastInput > INPUT_LIVE_MS && now - this.lastDrawn < IDLE_DRAW_MS) return;
    this.renderer.render(this.scene, this.camera);
    this.drawnCamera.copy(this.camera.matrixWorld);
    this.drawnProjection.copy(this.camera.projectionMatrix);
    this.dirty = false;
    this.lastDrawn = now;
    this.drawnFrames += 1;
  }

  private resize(): void {
    this.dirty = true;
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }
}

/** Whether pose `a` is `b` to the bit (the player gives the same pose again while paused). */
function samePose(a: Float32Array, b: ArrayLike<number>): boolean {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}

/** Whether matrices `a` and `b` differ by at most 1e-4 in every element (0.1 mm, 0.006°: under a pixel). */
function near(a: THREE.Matrix4, b: THREE.Matrix4): boolean {
  for (let i = 0; i < 16; i++) if (Math.abs(a.elements[i]! - b.elements[i]!) > 1e-4) return false;
  return true;
}
