// The 3D view (three.js, z up): particles sized by mass, pinned ones marked, springs coloured by
// strain, floor planes, a fading trail of the top's axis-role particle, the top's axis and
// angular-momentum vector, and an optional ghost (the compared integrator). Picking by click.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import type { Loaded } from './protocol';
import { fillStrainColors, strainScale } from './strain_palette';

const TRAIL = 900;          // points in the trail ring buffer
const DEFAULT_DIR = new THREE.Vector3(0.8, -1, 0.45).normalize(); // from the target to the camera on load
const FIT_MARGIN = 1.1;     // fitted sphere radius over the body's half diagonal
const FOLLOW_EDGE = 0.97;   // refit when a box corner projects past this (NDC) in x or y
const FOLLOW_GROW = 3;      // the framed region stops growing at this many body diagonals
const GLIDE_MS = 350;       // time the camera takes to glide to a new fitted view

export type Pick = { kind: 'particle'; index: number } | { kind: 'spring'; index: number } | null;

interface Body {
  group: THREE.Group;
  balls: THREE.InstancedMesh;
  lines: THREE.LineSegments;
  linePos: Float32Array;
  lineCol: Float32Array;
}

export class View3D {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();  // spin_view.ts adds its trails here
  private camera: THREE.PerspectiveCamera;
  private controls: OrbitControls;
  private model: Loaded | null = null;
  private body: Body | null = null;
  private ghost: Body | null = null;
  private pinMarks = new THREE.Group();
  private floors = new THREE.Group();
  private trail: THREE.Line;
  private trailPos = new Float32Array(TRAIL * 3);
  private trailCol = new Float32Array(TRAIL * 3);
  private trailCount = 0;
  private axisArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, 0x33cc66);
  private lArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, 0xffaa22);
  private selected = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), new THREE.MeshBasicMaterial({ color: 0xffff00, wireframe: true }));
  private selectedSpring = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xffff00 }));
  private radius: number[] = [];
  private sceneSize = 1;
  private lastPositions: Float32Array | null = null;
  private raycaster = new THREE.Raycaster();
  private lScale = 1;
  private needFit = false;   // fit the camera on the first frame with real positions
  // fitted view being glided to, from where the glide started at time t0 [ms]
  private goal: { target: THREE.Vector3; position: THREE.Vector3; fromTarget: THREE.Vector3; fromPosition: THREE.Vector3; t0: number } | null = null;
  private framed: THREE.Box3 | null = null; // region the current fit covers
  private dragging = false;
  followOn = true;           // keep the body in view (the page's "follow" box)
  trackIndex = -1;          // particle whose trail is drawn (-1: none)
  trailMax = TRAIL;         // points of the trail drawn (fewer with prefers-reduced-motion)
  glideMs = GLIDE_MS;       // camera glide to a new fit (0: jump, with prefers-reduced-motion)
  private light = false;    // the light (projector) theme's colours

  constructor(private host: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    host.appendChild(this.renderer.domElement);
    this.scene.background = new THREE.Color(0x10141c);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
    this.camera.up.set(0, 0, 1); // z is up
    this.camera.position.set(3, -4, 2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    // the user's orbit, pan or zoom wins over a glide in progress and pauses following
    this.controls.addEventListener('start', () => { this.dragging = true; this.goal = null; });
    this.controls.addEventListener('end', () => { this.dragging = false; });
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun, this.floors, this.pinMarks, this.axisArrow, this.lArrow, this.selected, this.selectedSpring);
    const tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(this.trailPos, 3));
    tg.setAttribute('color', new THREE.BufferAttribute(this.trailCol, 3));
    this.trail = new THREE.Line(tg, new THREE.LineBasicMaterial({ vertexColors: true }));
    this.trail.frustumCulled = false;
    this.scene.add(this.trail);
    this.axisArrow.visible = this.lArrow.visible = this.selected.visible = this.selectedSpring.visible = false;
    new ResizeObserver(() => this.resize()).observe(host);
    this.resize();
  }

  private resize(): void {
    const w = Math.max(1, this.host.clientWidth), h = Math.max(1, this.host.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (this.lastPositions && this.model && this.lastPositions.length >= 3 * this.model.ids.length) this.follow(this.lastPositions);
  }

  private makeBody(m: Loaded, opacity: number): Body {
    const group = new THREE.Group();
    const geo = new THREE.SphereGeometry(1, 20, 14);
    const mat = new THREE.MeshStandardMaterial({ color: 0xffffff, roughness: 0.5, transparent: opacity < 1, opacity });
    const balls = new THREE.InstancedMesh(geo, mat, Math.max(1, m.ids.length));
    balls.count = m.ids.length;
    balls.frustumCulled = false;
    const c = new THREE.Color();
    for (let i = 0; i < m.ids.length; i++) {
      c.set(opacity < 1 ? 0x88aaff : m.pinned[i] ? (this.light ? 0xc0182a : 0xff4455) : (this.light ? 0x3c4350 : 0xd8dde6));
      balls.setColorAt(i, c);
    }
    const linePos = new Float32Array(m.springs.length * 6);
    const lineCol = new Float32Array(m.springs.length * 6).fill(0.6);
    const lg = new THREE.BufferGeometry();
    lg.setAttribute('position', new THREE.BufferAttribute(linePos, 3));
    lg.setAttribute('color', new THREE.BufferAttribute(lineCol, 3));
    const lines = new THREE.LineSegments(lg, new THREE.LineBasicMaterial({ vertexColors: true, transparent: opacity < 1, opacity }));
    lines.frustumCulled = false;
    group.add(balls, lines);
    this.scene.add(group);
    return { group, balls, lines, linePos, lineCol };
  }

  private dropBody(b: Body | null): void {
    if (!b) return;
    this.scene.remove(b.group);
    b.balls.geometry.dispose();
    b.lines.geometry.dispose();
  }

  /// A new model (load, reset, restore, structural edit). `refit` moves the camera to fit it.
  setModel(m: Loaded, positions: Float32Array | null, refit: boolean): void {
    this.model = m;
    this.dropBody(this.body);
    this.body = this.makeBody(m, 1);
    const pos = positions ?? new Float32Array(m.ids.length * 3);
    // Size of the scene from the springs' rest lengths (a stable scale while things move).
    const rest = m.rest.length ? m.rest.slice().sort((a, b) => a - b)[Math.floor(m.rest.length / 2)] : 0.2;
    const maxMass = Math.max(...m.mass, 1e-12);
    this.radius = m.mass.map((mm) => 0.12 * rest * Math.max(0.35, Math.cbrt(mm / maxMass)));
    this.pinMarks.clear();
    for (let i = 0; i < m.ids.length; i++) {
      if (!m.pinned[i]) continue;
      const r = this.radius[i] * 1.7;
      const ring = new THREE.Mesh(new THREE.TorusGeometry(r, r * 0.18, 8, 24), new THREE.MeshBasicMaterial({ color: 0xff4455 }));
      ring.position.set(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
      ring.userData.index = i;
      this.pinMarks.add(ring);
    }
    this.rest = rest;
    const isTop = m.roles.pivot !== undefined && m.roles.axis !== undefined;
    this.trackIndex = isTop ? m.roles.axis! : -1;
    this.axisArrow.visible = this.lArrow.visible = isTop;
    if (m.reason !== 'edit') { this.clearTrail(); strainScale.reset(); }
    this.needFit = refit;
    if (positions) this.update(pos, null, null);
  }

  /// Floors and camera from the first real positions of a new scene.
  private layout(pos: Float32Array, refit: boolean): void {
    const m = this.model!;
    const box = new THREE.Box3();
    for (let i = 0; i < m.ids.length; i++) box.expandByPoint(new THREE.Vector3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]));
    const size = box.getSize(new THREE.Vector3());
    this.sceneSize = Math.max(size.x, size.y, size.z, this.rest, 0.1);
    this.floors.clear();
    this.addFloors(m, box);
    if (refit) {
      this.framed = this.bodyBox(pos);
      this.fit(this.framed);
      this.jumpToGoal();
    }
  }

  private jumpToGoal(): void {
    if (!this.goal) return;
    this.controls.target.copy(this.goal.target);
    this.camera.position.copy(this.goal.position);
    this.goal = null;
    this.controls.update();
  }
  private rest = 0.2;

  private addFloors(m: Loaded, box: THREE.Box3): void {
    const extent = this.sceneSize * 6;
    for (const p of m.planes) {
      const n = new THREE.Vector3(p.normal[0], p.normal[1], p.normal[2]).normalize();
      const plane = new THREE.Mesh(new THREE.PlaneGeometry(extent, extent),
        new THREE.MeshStandardMaterial({ color: this.light ? 0xc9d1dc : 0x2a3340, side: THREE.DoubleSide, transparent: true, opacity: 0.85 }));
      plane.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
      plane.position.set(p.point[0], p.point[1], p.point[2]);
      const grid = new THREE.GridHelper(extent, 24, this.light ? 0x7d8898 : 0x556677, this.light ? 0xa9b3c1 : 0x3a4450);
      grid.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), n);
      grid.position.copy(plane.position).addScaledVector(n, 1e-3);
      this.floors.add(plane, grid);
    }
    if (m.planes.length === 0) {
      // No floor in the model: a reference grid below the body (drawn only, no physics).
      const grid = new THREE.GridHelper(extent, 24, this.light ? 0x9aa5b4 : 0x3a4656, this.light ? 0xc3cbd6 : 0x262e3a);
      grid.rotation.x = Math.PI / 2;
      grid.position.set((box.min.x + box.max.x) / 2, (box.min.y + box.max.y) / 2, box.min.z - this.sceneSize);
      this.floors.add(grid);
    }
  }

  /// Aim the camera at the box's bounding sphere from `dir` (unit, target to camera), at the
  /// distance where the sphere fits inside both the vertical and the horizontal field of view.
  private fit(box: THREE.Box3, dir = DEFAULT_DIR): void {
    const c = box.getCenter(new THREE.Vector3());
    const r = Math.max(box.getSize(new THREE.Vector3()).length() / 2, this.rest * 0.5, 0.05) * FIT_MARGIN;
    const vfov = THREE.MathUtils.degToRad(this.camera.fov);
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * this.camera.aspect);
    const d = r / Math.sin(Math.min(vfov, hfov) / 2);
    this.goal = { target: c, position: c.clone().addScaledVector(dir, d), fromTarget: this.controls.target.clone(), fromPosition: this.camera.position.clone(), t0: performance.now() };
    this.camera.near = d / 200;
    this.camera.far = d * 100;
    this.camera.updateProjectionMatrix();
  }

  /// The body's box: its particles' positions grown by the largest drawn radius.
  private bodyBox(pos: Float32Array): THREE.Box3 {
    const m = this.model!;
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    for (let i = 0; i < m.ids.length; i++) box.expandByPoint(v.set(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]));
    return box.expandByScalar(Math.max(0, ...this.radius));
  }

  /// Fit the view to the body where it is now, keeping the direction the user looks from.
  fitNow(): void {
    if (!this.lastPositions || !this.model) return;
    this.framed = this.bodyBox(this.lastPositions);
    this.fit(this.framed, this.viewDir());
  }

  private viewDir(): THREE.Vector3 {
    const d = (this.goal ? this.goal.position.clone().sub(this.goal.target) : this.camera.position.clone().sub(this.controls.target));
    return d.lengthSq() > 0 ? d.normalize() : DEFAULT_DIR.clone();
  }

  /// Whether every corner of the box projects inside the inner part of the view.
  private inView(box: THREE.Box3): boolean {
    const cam = this.goal ? null : this.camera;
    if (!cam) return true; // still moving to a fitted view
    const v = new THREE.Vector3();
    for (let k = 0; k < 8; k++) {
      v.set(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z).project(cam);
      if (v.z >= 1 || v.z <= -1 || Math.abs(v.x) > FOLLOW_EDGE || Math.abs(v.y) > FOLLOW_EDGE) return false;
    }
    return true;
  }

  /// Follow: when the body reaches the edge of the view, refit to the region it has moved through
  /// since the last fit (a swinging body is then framed over its whole swing and the camera settles);
  /// a body that travels far is followed by its own box.
  private follow(pos: Float32Array): void {
    if (!this.followOn || this.dragging) return;
    const box = this.bodyBox(pos);
    if (this.inView(box)) return;
    const grown = (this.framed ?? box.clone()).union(box);
    const s = box.getSize(new THREE.Vector3()).length();
    this.framed = grown.getSize(new THREE.Vector3()).length() > FOLLOW_GROW * s ? box : grown;
    this.fit(this.framed, this.viewDir());
  }

  /// The second integrator's body, drawn translucent over the first; null removes it.
  setGhost(m: Loaded | null): void {
    this.dropBody(this.ghost);
    this.ghost = m ? this.makeBody(m, 0.35) : null;
  }

  private place(b: Body, pos: Float32Array, strains: Float32Array | null): void {
    const m = this.model!;
    const mtx = new THREE.Matrix4();
    for (let i = 0; i < b.balls.count; i++) {
      const r = this.radius[i] ?? 0.02;
      mtx.makeScale(r, r, r).setPosition(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
      b.balls.setMatrixAt(i, mtx);
    }
    b.balls.instanceMatrix.needsUpdate = true;
    if (b.balls.instanceColor) b.balls.instanceColor.needsUpdate = true;
    const lp = b.linePos, lc = b.lineCol;
    for (let s = 0; s < m.springs.length; s++) {
      const [a, c] = m.springs[s];
      lp.set(pos.subarray(3 * a, 3 * a + 3), 6 * s);
      lp.set(pos.subarray(3 * c, 3 * c + 3), 6 * s + 3);
    }
    // compression blue, rest neutral, tension orange, on the page's strain scale (strain_palette.ts)
    if (strains && b === this.body) fillStrainColors(strains, lc, m.springs.length);
    b.lines.geometry.attributes.position.needsUpdate = true;
    b.lines.geometry.attributes.color.needsUpdate = true;
  }

  /// Newest frame: positions (model order), strains (scene spring order), angular momentum.
  update(pos: Float32Array, strains: Float32Array | null, L: number[] | null): void {
    const m = this.model;
    if (!this.body || !m || pos.length < 3 * m.ids.length) return;
    this.lastPositions = pos;
    if (this.needFit) { this.needFit = false; this.layout(pos, true); }
    this.place(this.body, pos, strains);
    for (const ring of this.pinMarks.children) {
      const i = ring.userData.index as number;
      ring.position.set(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    }
    if (this.trackIndex >= 0) this.pushTrail(pos, this.trackIndex);
    this.follow(pos);
    if (this.axisArrow.visible && m.roles.pivot !== undefined && m.roles.axis !== undefined) {
      const v = new THREE.Vector3().fromArray(pos, 3 * m.roles.pivot);
      const p = new THREE.Vector3().fromArray(pos, 3 * m.roles.axis);
      const axis = p.clone().sub(v);
      const len = axis.length();
      this.axisArrow.position.copy(v);
      this.axisArrow.setDirection(axis.normalize());
      this.axisArrow.setLength(len * 1.35, len * 0.12, len * 0.06);
      if (L) {
        const lv = new THREE.Vector3(L[0], L[1], L[2]);
        const ll = lv.length();
        if (ll > 0) {
          if (this.lScale === 1) this.lScale = (len * 1.1) / ll; // first frame sets the scale [m per kg m^2/s]
          this.lArrow.position.copy(v);
          this.lArrow.setDirection(lv.normalize());
          this.lArrow.setLength(ll * this.lScale, len * 0.1, len * 0.05);
        }
      }
    }
    this.updateSelection();
  }

  updateGhost(pos: Float32Array): void {
    if (this.ghost && this.model && pos.length >= 3 * this.model.ids.length) this.place(this.ghost, pos, null);
  }

  private pushTrail(pos: Float32Array, i: number): void {
    // newest point at the front; colours fade with age
    this.trailPos.copyWithin(3, 0, (TRAIL - 1) * 3);
    this.trailPos[0] = pos[3 * i]; this.trailPos[1] = pos[3 * i + 1]; this.trailPos[2] = pos[3 * i + 2];
    this.trailCount = Math.min(this.trailMax, this.trailCount + 1);
    for (let k = 0; k < this.trailCount; k++) {
      const a = 1 - k / this.trailMax;
      this.trailCol[3 * k] = 0.2 + 0.8 * a; this.trailCol[3 * k + 1] = 0.35 + 0.5 * a; this.trailCol[3 * k + 2] = 0.1 + 0.1 * a;
    }
    this.trail.geometry.setDrawRange(0, this.trailCount);
    this.trail.geometry.attributes.position.needsUpdate = true;
    this.trail.geometry.attributes.color.needsUpdate = true;
  }

  clearTrail(): void {
    this.trailCount = 0;
    this.lScale = 1;
    this.trail.geometry.setDrawRange(0, 0);
  }

  private sel: Pick = null;
  select(p: Pick): void { this.sel = p; this.updateSelection(); }
  get selection(): Pick { return this.sel; }

  private updateSelection(): void {
    const pos = this.lastPositions, m = this.model;
    this.selected.visible = this.selectedSpring.visible = false;
    if (!pos || !m || !this.sel) return;
    if (this.sel.kind === 'particle' && this.sel.index < m.ids.length) {
      const i = this.sel.index, r = (this.radius[i] ?? 0.02) * 1.6;
      this.selected.position.set(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
      this.selected.scale.set(r, r, r);
      this.selected.visible = true;
    } else if (this.sel.kind === 'spring' && this.sel.index < m.springs.length) {
      const [a, b] = m.springs[this.sel.index];
      this.selectedSpring.geometry.setFromPoints([new THREE.Vector3().fromArray(pos, 3 * a), new THREE.Vector3().fromArray(pos, 3 * b)]);
      this.selectedSpring.visible = true;
    }
  }

  /// What is under the pointer (client coordinates): a particle first, else the nearest spring.
  pick(clientX: number, clientY: number): Pick {
    if (!this.body || !this.model) return null;
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const hit = this.raycaster.intersectObject(this.body.balls, false)[0];
    if (hit && hit.instanceId !== undefined) return { kind: 'particle', index: hit.instanceId };
    this.raycaster.params.Line = { threshold: this.sceneSize * 0.02 };
    const lh = this.raycaster.intersectObject(this.body.lines, false)[0];
    if (lh && lh.index !== undefined) return { kind: 'spring', index: Math.floor(lh.index / 2) };
    return null;
  }

  /// The three.js objects, for the tools that draw into the view and cast rays (drag.ts, tools.ts).
  get parts(): { scene: THREE.Scene; camera: THREE.PerspectiveCamera; controls: OrbitControls; canvas: HTMLCanvasElement; positions: Float32Array | null; model: Loaded | null; sceneSize: number } {
    return { scene: this.scene, camera: this.camera, controls: this.controls, canvas: this.renderer.domElement, positions: this.lastPositions, model: this.model, sceneSize: this.sceneSize };
  }

  /// Screen position of a particle (client coordinates), for tests and tooltips.
  screenOf(i: number): { x: number; y: number } | null {
    if (!this.lastPositions) return null;
    const v = new THREE.Vector3().fromArray(this.lastPositions, 3 * i).project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
  }

  /// The body's 3D bounding box (particles grown by their drawn radius) projected to client
  /// coordinates, with the canvas rectangle; `behind` if a corner is behind the camera.
  projectedBox(): { left: number; right: number; top: number; bottom: number; behind: boolean; canvas: { left: number; top: number; right: number; bottom: number } } | null {
    if (!this.lastPositions || !this.model) return null;
    const box = this.bodyBox(this.lastPositions);
    const rect = this.renderer.domElement.getBoundingClientRect();
    const out = { left: Infinity, right: -Infinity, top: Infinity, bottom: -Infinity, behind: false,
      canvas: { left: rect.left, top: rect.top, right: rect.right, bottom: rect.bottom } };
    const v = new THREE.Vector3();
    for (let k = 0; k < 8; k++) {
      v.set(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z).project(this.camera);
      if (v.z >= 1) out.behind = true;
      const x = rect.left + ((v.x + 1) / 2) * rect.width, y = rect.top + ((1 - v.y) / 2) * rect.height;
      out.left = Math.min(out.left, x); out.right = Math.max(out.right, x);
      out.top = Math.min(out.top, y); out.bottom = Math.max(out.bottom, y);
    }
    return out;
  }

  /// The light (projector) theme or the dark one: background and particle colours.
  setTheme(light: boolean): void {
    this.light = light;
    this.scene.background = new THREE.Color(light ? 0xf4f6f9 : 0x10141c);
    this.selected.material.color.set(light ? 0x7a00c2 : 0xffff00);
    (this.selectedSpring.material as THREE.LineBasicMaterial).color.set(light ? 0x7a00c2 : 0xffff00);
    if (this.model) {
      const m = this.model, c = new THREE.Color();
      for (let i = 0; i < m.ids.length && this.body; i++) this.body.balls.setColorAt(i, c.set(m.pinned[i] ? (light ? 0xc0182a : 0xff4455) : (light ? 0x3c4350 : 0xd8dde6)));
      if (this.body?.balls.instanceColor) this.body.balls.instanceColor.needsUpdate = true;
      if (this.lastPositions) { this.floors.clear(); const box = this.bodyBox(this.lastPositions); this.addFloors(m, box); }
    }
  }

  /// Keyboard orbit: arrow keys on the focused view rotate it (shift: pan), +/- zoom.
  keyOrbit(key: string, shift: boolean): boolean {
    const d = this.camera.position.clone().sub(this.controls.target);
    const step = Math.PI / 36;
    if (shift && key.startsWith('Arrow')) {
      const right = new THREE.Vector3().crossVectors(d, this.camera.up).normalize().multiplyScalar(d.length() * 0.05);
      const up = this.camera.up.clone().multiplyScalar(d.length() * 0.05);
      const move = key === 'ArrowLeft' ? right : key === 'ArrowRight' ? right.negate() : key === 'ArrowUp' ? up.negate() : up;
      this.controls.target.add(move); this.camera.position.add(move);
    } else if (key === 'ArrowLeft' || key === 'ArrowRight') {
      d.applyAxisAngle(this.camera.up, key === 'ArrowLeft' ? -step : step);
      this.camera.position.copy(this.controls.target).add(d);
    } else if (key === 'ArrowUp' || key === 'ArrowDown') {
      const right = new THREE.Vector3().crossVectors(this.camera.up, d).normalize();
      const nd = d.clone().applyAxisAngle(right, key === 'ArrowUp' ? -step : step);
      if (Math.abs(nd.clone().normalize().dot(this.camera.up)) < 0.98) this.camera.position.copy(this.controls.target).add(nd);
    } else if (key === '+' || key === '=' || key === '-') {
      this.camera.position.copy(this.controls.target).addScaledVector(d, key === '-' ? 1.1 : 1 / 1.1);
    } else return false;
    this.goal = null;
    this.controls.update();
    return true;
  }

  /// A glide to a new fitted view is under way (render() moves the camera a step further).
  get gliding(): boolean { return this.goal !== null; }

  render(): void {
    if (this.goal) {
      const g = this.goal, a = this.glideMs > 0 ? Math.min(1, (performance.now() - g.t0) / this.glideMs) : 1, e = a * a * (3 - 2 * a);
      if (a >= 1) this.jumpToGoal();
      else {
        this.controls.target.lerpVectors(g.fromTarget, g.target, e);
        this.camera.position.lerpVectors(g.fromPosition, g.position, e);
      }
    }
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }
}
