// Drag a particle with the pointer (mouse, pen or finger): a user spring from the particle to the
// pointer, added to the model by the core only while dragging ("grab", "drag", "release";
// docs/protocol.md). The pointer moves on the drag plane: through the grabbed particle, facing the
// camera. A press on the body (a particle or a spring) grabs the free particle nearest to the
// pointer on screen, so the whole body follows through its springs; a press on empty space within
// 30 px of a free particle grabs that one; anywhere else the press orbits the camera as before.
import * as THREE from 'three';
import type { SimClient } from './app';
import type { View3D } from './view3d';

const MOVE_PX = 4;         // a press becomes a drag after moving this far (a shorter one is a click)
const NEAR_PX = 30;        // grab a free particle this close to the pointer on empty space
const SEND_MS = 33;        // at most ~30 "drag" messages per second (the server allows 100)

export class DragTool {
  enabled = true;
  /// The particle being dragged (model index) and its drag plane, while a drag is on.
  active: { index: number; id: string; plane: THREE.Plane; target: THREE.Vector3 } | null = null;
  private pending: { x: number; y: number; index: number; pointerId: number } | null = null;
  private lastSend = 0;
  private timer = 0;
  private line: THREE.Line;
  private ray = new THREE.Raycaster();

  constructor(private view: View3D, private client: () => SimClient, private readOnly: () => boolean) {
    const { scene, canvas } = view.parts;
    this.line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
      new THREE.LineDashedMaterial({ color: 0x66ddff, dashSize: 0.02, gapSize: 0.01 }));
    this.line.visible = false;
    this.line.frustumCulled = false;
    scene.add(this.line);
    // capture: runs before the orbit controls' own pointerdown, which it then disables for this press
    canvas.addEventListener('pointerdown', (e) => this.down(e), { capture: true });
    window.addEventListener('pointermove', (e) => this.move(e));
    window.addEventListener('pointerup', () => this.up());
    window.addEventListener('pointercancel', () => this.up());
  }

  /// The free particle nearest to the pointer on screen (model index), within `px` pixels; -1 none.
  nearestFree(clientX: number, clientY: number, px = Infinity): number {
    const m = this.view.parts.model;
    if (!m) return -1;
    let best = -1, bestD = px;
    for (let i = 0; i < m.ids.length; i++) {
      if (m.pinned[i]) continue;
      const s = this.view.screenOf(i);
      if (!s) continue;
      const d = Math.hypot(s.x - clientX, s.y - clientY);
      if (d <= bestD) { bestD = d; best = i; }
    }
    return best;
  }

  private down(e: PointerEvent): void {
    if (!this.enabled || this.readOnly() || e.button !== 0 || e.shiftKey || e.altKey || e.ctrlKey || e.metaKey) return;
    const c = this.client();
    if (!c?.model || c.status === 'unstable') return;
    const hit = this.view.pick(e.clientX, e.clientY);
    const index = hit ? this.nearestFree(e.clientX, e.clientY) : this.nearestFree(e.clientX, e.clientY, NEAR_PX);
    if (index < 0) return;
    this.view.parts.controls.enabled = false;  // this press drags the particle, not the camera
    this.pending = { x: e.clientX, y: e.clientY, index, pointerId: e.pointerId };
  }

  private pointerTarget(clientX: number, clientY: number, plane: THREE.Plane): THREE.Vector3 | null {
    const { canvas, camera } = this.view.parts;
    const r = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    this.ray.setFromCamera(ndc, camera);
    return this.ray.ray.intersectPlane(plane, new THREE.Vector3());
  }

  private move(e: PointerEvent): void {
    const p = this.pending;
    if (p && !this.active && e.pointerId === p.pointerId && Math.hypot(e.clientX - p.x, e.clientY - p.y) >= MOVE_PX) {
      const { positions, model, camera } = this.view.parts;
      if (!positions || !model) { this.up(); return; }
      const at = new THREE.Vector3().fromArray(positions, 3 * p.index);
      const normal = camera.getWorldDirection(new THREE.Vector3());
      const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, at);
      this.active = { index: p.index, id: model.ids[p.index], plane, target: at.clone() };
      this.client().send({ type: 'grab', particle: model.ids[p.index], target: [at.x, at.y, at.z] });
    }
    if (!this.active || !p || e.pointerId !== p.pointerId) return;
    const t = this.pointerTarget(e.clientX, e.clientY, this.active.plane);
    if (!t) return;
    this.active.target.copy(t);
    this.schedule();
  }

  /// Send the newest target, at most every SEND_MS.
  private schedule(): void {
    if (this.timer) return;
    const wait = Math.max(0, this.lastSend + SEND_MS - performance.now());
    this.timer = window.setTimeout(() => {
      this.timer = 0;
      if (!this.active) return;
      this.lastSend = performance.now();
      const t = this.active.target;
      this.client().send({ type: 'drag', target: [t.x, t.y, t.z] });
    }, wait);
  }

  private up(): void {
    if (this.active) {
      if (this.timer) { clearTimeout(this.timer); this.timer = 0; }
      const t = this.active.target;
      this.client().send({ type: 'drag', target: [t.x, t.y, t.z] });
      this.client().send({ type: 'release' });
    }
    this.active = null;
    this.pending = null;
    this.view.parts.controls.enabled = true;
    this.line.visible = false;
  }

  /// Keyboard drag (key_drag.ts): grab particle `index` with the target at its current position.
  /// False when it cannot be grabbed (read-only, pinned, nothing drawn yet, a pointer drag on).
  keyGrab(index: number): boolean {
    const c = this.client(), { positions, model, camera } = this.view.parts;
    if (this.readOnly() || this.active || !c?.model || c.status === 'unstable' || !positions || !model || model.pinned[index]) return false;
    const at = new THREE.Vector3().fromArray(positions, 3 * index);
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(camera.getWorldDirection(new THREE.Vector3()), at);
    this.active = { index, id: model.ids[index], plane, target: at.clone() };
    c.send({ type: 'grab', particle: model.ids[index], target: [at.x, at.y, at.z] });
    return true;
  }

  /// Keyboard drag: move the target by `right`, `up` (in the view plane) and `toward` (the camera)
  /// metres; the drag plane follows the target.
  keyMove(right: number, up: number, toward: number): void {
    const a = this.active;
    if (!a) return;
    const cam = this.view.parts.camera;
    const dir = cam.getWorldDirection(new THREE.Vector3());
    const r = new THREE.Vector3().crossVectors(dir, cam.up).normalize();
    const u = new THREE.Vector3().crossVectors(r, dir).normalize();
    a.target.addScaledVector(r, right).addScaledVector(u, up).addScaledVector(dir, -toward);
    a.plane.setFromNormalAndCoplanarPoint(dir, a.target);
    this.schedule();
  }

  /// Let go (pointer or keyboard drag).
  release(): void { this.up(); }

  /// Draw the user's spring from the particle to the pointer (each displayed frame).
  tick(): void {
    const a = this.active, pos = this.view.parts.positions;
    if (!a || !pos) { this.line.visible = false; return; }
    const g = this.line.geometry as THREE.BufferGeometry;
    g.setFromPoints([new THREE.Vector3().fromArray(pos, 3 * a.index), a.target]);
    this.line.computeLineDistances();
    this.line.visible = true;
  }
}
