/**
 * The scene on the floor: every task's path (a thin ribbon in its task's colour) and every
 * reach's target (a small sphere on a stem), so that the whole scene is seen while one task is
 * edited (the walk tool and the reach tool draw the task being edited, with their handles).
 */

import * as THREE from 'three';
import { flatMaterial, ribbonGeometry } from '../walk/path-layer';
import type { SceneTask } from './scene-file';

const WALK = 0x2f6fde;
const REACH = 0x0e8a7e;

export class SceneLayer {
  readonly group = new THREE.Group();
  private readonly walkMaterial = flatMaterial(WALK, 0.35);
  private readonly reachMaterial = flatMaterial(REACH, 0.35);
  private readonly targetMaterial = new THREE.MeshStandardMaterial({ color: REACH, transparent: true, opacity: 0.7 });
  private readonly targetGeometry = new THREE.SphereGeometry(0.035, 16, 12);
  private readonly stemMaterial = new THREE.LineBasicMaterial({ color: REACH, transparent: true, opacity: 0.6 });

  constructor() {
    this.group.name = 'scene-layer';
  }

  /** Draws `tasks`, all but the one at `selected` (its tool draws that one). */
  draw(tasks: readonly SceneTask[], selected: number | null): void {
    for (const child of this.group.children) {
      const own = (child instanceof THREE.Mesh || child instanceof THREE.Line) && child.geometry !== this.targetGeometry;
      if (own) (child as THREE.Mesh).geometry.dispose();
    }
    this.group.clear();
    tasks.forEach((task, i) => {
      if (i === selected) return;
      if ('walk' in task || ('reach' in task && task.reach.path)) {
        const path = 'walk' in task ? task.walk.path : task.reach.path!;
        const ribbon = new THREE.Mesh(ribbonGeometry(path, 0.06, 0.004), 'walk' in task ? this.walkMaterial : this.reachMaterial);
        ribbon.renderOrder = 1;
        this.group.add(ribbon);
      }
      if ('reach' in task) {
        const [x, y, z] = task.reach.target;
        const sphere = new THREE.Mesh(this.targetGeometry, this.targetMaterial);
        sphere.position.set(x, y, z);
        const stem = new THREE.Line(
          new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(x, 0, z), new THREE.Vector3(x, y, z)]),
          this.stemMaterial,
        );
        this.group.add(sphere, stem);
      }
    });
  }
}
