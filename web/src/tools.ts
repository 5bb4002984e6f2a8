// The hands-on panel: drag (drag.ts), step by a useful amount, slow motion, the core's live
// readouts (period, nutation, precession, the hand's work), the centre-of-mass marker and trail, a
// stopwatch and a ruler in the view, selection (shift-click, shift-drag box, all springs) with bulk
// edits of k, c, m and pinned, building (add a particle where you click, connect two, delete) and
// plane edits. Every value shown comes from the core (frames, events); every change is a protocol
// message. Every control is a real <button>/<input>/<select> with a visible label.
import * as THREE from 'three';
import type { SimClient } from './app';
import { DragTool } from './drag';
import { KeyDrag } from './key_drag';
import { Scrubber } from './scrubber';
import type { View3D } from './view3d';
import { localDecimal, t } from './i18n';

const COM_TRAIL = 600;  // points of the centre-of-mass trail

type El = HTMLElement;
function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text = ''): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}
function button(id: string, text: string, title = ''): HTMLButtonElement {
  const b = el('button', { id, type: 'button' }, text);
  if (title) b.title = title;
  return b;
}
/// A labelled input: <label>text <input></label>.
function labelled(text: string, input: HTMLInputElement | HTMLSelectElement, after = ''): HTMLLabelElement {
  const l = el('label');
  l.append(`${text} `, input);
  if (after) l.append(` ${after}`);
  return l;
}
function num(id: string, value: string, step = 'any'): HTMLInputElement {
  return el('input', { id, type: 'number', step, value });
}
function fmt(x: number | undefined, digits = 6): string {
  return x === undefined || !Number.isFinite(x) ? '–' : localDecimal(Number(x.toPrecision(digits)).toString());
}

export class HandsOn {
  readonly drag: DragTool;
  readonly keyDrag: KeyDrag;
  readonly scrubber: Scrubber;
  /// Selection: particles by model index, springs by scene index.
  readonly selParticles = new Set<number>();
  readonly selSprings = new Set<number>();
  private root: HTMLElement;
  private overlay: HTMLElement;
  private box: HTMLElement;
  private boxStart: { x: number; y: number } | null = null;
  private selMarks: THREE.Points;
  private comMark: THREE.Mesh;
  private comTrail: THREE.Line;
  private comPos = new Float32Array(COM_TRAIL * 3);
  private comCount = 0;
  private ruler: THREE.Line;
  private watch = { running: false, start: 0, stop: 0 };
  private lastSeq = -1;
  private modelRev = -1;
  /// The session this panel asked for the live readouts (the core computes them only on request).
  private readoutsFor: unknown = null;
  private measure = (): void => {};
  private q = <T extends El = HTMLInputElement>(id: string) => this.root.querySelector(`#${id}`) as T;

  /// `compare`: the comparison session, if one runs: steps and rates go to it too (one rate for both).
  constructor(private view: View3D, private client: () => SimClient, private readOnly: () => boolean, private toast: (t: string) => void,
    private compare: () => SimClient | null = () => null) {
    this.drag = new DragTool(view, client, readOnly);
    this.keyDrag = new KeyDrag(view, this.drag, client, () => [...this.selParticles][0]);
    this.root = el('section', { id: 'hands-on' });
    this.build();
    document.getElementById('controls')?.after(this.root);
    // Space and Enter on a control of this panel operate that control, not the page's play/pause key.
    this.root.addEventListener('keydown', (e) => {
      if ((e.key === ' ' || e.key === 'Enter') && (e.target as HTMLElement).matches('button, input, select')) e.stopPropagation();
    });
    this.scrubber = new Scrubber(this.root, client, readOnly);
    // In-view overlays: readouts (period, stopwatch, ruler) and the box of a box selection.
    const wrap = document.getElementById('view-wrap') ?? document.body;
    this.overlay = el('div', { id: 'view-readouts', 'aria-live': 'polite' });
    this.box = el('div', { id: 'select-box' });
    this.box.hidden = true;
    wrap.append(this.overlay, this.box);
    const { scene, canvas } = view.parts;
    this.selMarks = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ color: 0xffee33, size: 10, sizeAttenuation: false }));
    this.selMarks.frustumCulled = false;
    this.comMark = new THREE.Mesh(new THREE.OctahedronGeometry(1), new THREE.MeshBasicMaterial({ color: 0xff55cc, wireframe: true }));
    const tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(this.comPos, 3));
    this.comTrail = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: 0xff55cc, transparent: true, opacity: 0.6 }));
    this.comTrail.frustumCulled = false;
    this.ruler = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x55ff99 }));
    this.ruler.frustumCulled = false;
    this.comMark.visible = this.comTrail.visible = this.ruler.visible = false;
    scene.add(this.selMarks, this.comMark, this.comTrail, this.ruler);
    canvas.addEventListener('pointerdown', (e) => this.down(e), { capture: true });
    window.addEventListener('pointermove', (e) => this.moveBox(e));
    canvas.addEventListener('pointerup', (e) => this.up(e));
    const loop = () => { this.tick(); requestAnimationFrame(loop); };
    requestAnimationFrame(loop);
  }

  private send(msg: { type: string; [k: string]: unknown }): void {
    if (!this.readOnly()) this.client().send(msg);
  }
  /// To the session and the comparison session (steps and rates: both run at one rate).
  private sendBoth(msg: { type: string; [k: string]: unknown }): void {
    if (this.readOnly()) return;
    this.client().send(msg);
    this.compare()?.send(msg);
  }
  private edit(edits: Record<string, unknown>[]): void {
    if (edits.length) this.send({ type: 'edit', edit: edits.length === 1 ? edits[0] : edits });
  }

  private build(): void {
    const r = this.root;
    r.append(el('h3', {}, t('ho.title')));
    // drag
    const dragOn = el('input', { id: 'drag-on', type: 'checkbox', checked: '' });
    dragOn.onchange = () => { this.drag.enabled = dragOn.checked; };
    r.append(labelled('', dragOn, t('ho.drag')));
    // step and rate
    const steps = el('div', { class: 'row' });
    const stepFrame = button('step-frame', t('ho.stepFrame'), t('ho.stepFrame.title'));
    const step10 = button('step-10ms', t('ho.step10'), t('ho.step10.title'));
    const stepPeriod = button('step-period', t('ho.stepPeriod'), t('ho.stepPeriod.title'));
    stepFrame.onclick = () => this.stepBy(1 / 30);
    step10.onclick = () => this.stepBy(0.01);
    stepPeriod.onclick = () => { const p = this.client().frame?.named.period; if (p && Number.isFinite(p)) this.stepBy(p); };
    steps.append(stepFrame, step10, stepPeriod);
    r.append(steps);
    const rates = el('div', { class: 'row', role: 'group', 'aria-label': t('ho.rates') });
    rates.append(el('span', { class: 'muted' }, t('ho.rate')));
    for (const [label, v, id] of [['1/100', 0.01, 'rate-1-100'], ['1/10', 0.1, 'rate-1-10'], ['1/2', 0.5, 'rate-1-2'], ['1', 1, 'rate-1']] as const) {
      const b = button(id, label, t('ho.rate.title', { v }));
      b.onclick = () => this.setRate(v);
      rates.append(b);
    }
    r.append(rates);
    const slider = el('input', { id: 'rate-slider', type: 'range', min: '-3', max: '1', step: '0.1', value: '0' });
    slider.oninput = () => this.setRate(Number((10 ** Number(slider.value)).toPrecision(3)));
    r.append(labelled(t('ho.slowMotion'), slider), el('span', { id: 'rate-text', class: 'muted' }, t('ho.rateText', { rate: 1 })));
    // readouts
    const src = el('select', { id: 'measure-source' });
    src.append(el('option', { value: '' }, t('ho.src.com')), el('option', { value: 'selected' }, t('ho.src.selected')));
    const axis = el('select', { id: 'measure-axis' });
    for (const a of ['auto', 'x', 'y', 'z']) axis.append(el('option', { value: a }, a === 'auto' ? t('ho.axis.auto') : a));
    const measure = () => {
      const m = this.client().model;
      const first = [...this.selParticles][0];
      const particle = src.value === 'selected' && m && first !== undefined ? m.ids[first] : null;
      this.send({ type: 'measure', particle, axis: axis.value });
    };
    this.measure = measure;
    src.onchange = measure;
    axis.onchange = measure;
    const ro = el('div', { id: 'readouts', class: 'readout' });
    ro.append(el('div', { id: 'readout-period' }, t('ho.period.none')), el('div', { id: 'readout-nutation' }, ''),
      el('div', { id: 'readout-precession' }, ''), el('div', { id: 'readout-work' }, t('ho.work.none')));
    r.append(labelled(t('ho.periodOf'), src), labelled(t('ho.along'), axis), ro);
    // view tools
    const com = el('input', { id: 'com-on', type: 'checkbox' });
    com.onchange = () => { this.comCount = 0; };
    const rulerOn = el('input', { id: 'ruler-on', type: 'checkbox' });
    r.append(labelled('', com, t('ho.com')), labelled('', rulerOn, t('ho.ruler')));
    const watch = el('div', { class: 'row' });
    const wt = button('stopwatch-toggle', t('ho.watch.start'), t('ho.watch.title'));
    const wr = button('stopwatch-reset', t('ho.watch.reset'));
    wt.onclick = () => {
      const now = this.client().frame?.t ?? 0, w = this.watch;
      if (w.running) { w.running = false; w.stop = now; } else { w.start = now - (w.stop - w.start); w.running = true; }
      wt.textContent = w.running ? t('ho.watch.stop') : t('ho.watch.start');
    };
    wr.onclick = () => { const t = this.client().frame?.t ?? 0; this.watch.start = this.watch.stop = t; };
    watch.append(wt, wr);
    r.append(watch);
    // selection and bulk edits
    r.append(el('h3', {}, t('ho.select')));
    r.append(el('div', { id: 'sel-text', class: 'muted' }, t('ho.selHint')));
    const selRow = el('div', { class: 'row' });
    const allS = button('sel-all-springs', t('ho.allSprings')), allP = button('sel-all-particles', t('ho.allParticles')), clear = button('sel-clear', t('ho.clear'));
    allS.onclick = () => { const m = this.client().model; if (m) m.springs.forEach((_, i) => this.selSprings.add(i)); this.selChanged(); };
    allP.onclick = () => { const m = this.client().model; if (m) m.ids.forEach((_, i) => this.selParticles.add(i)); this.selChanged(); };
    clear.onclick = () => { this.selParticles.clear(); this.selSprings.clear(); this.selChanged(); };
    selRow.append(allS, allP, clear);
    r.append(selRow);
    const kf = num('bulk-kfactor', '2'), kv = num('bulk-k', '1e5'), cv = num('bulk-c', '0'), mv = num('bulk-m', '0.1');
    const springIds = () => { const m = this.client().model; return m ? [...this.selSprings].sort((a, b) => a - b).map((i) => m.spring_ids[i]) : []; };
    const particleIds = () => { const m = this.client().model; return m ? [...this.selParticles].sort((a, b) => a - b).map((i) => m.ids[i]) : []; };
    const needS = (f: (ids: string[]) => void) => () => { const ids = springIds(); if (ids.length) f(ids); else this.toast(t('ho.needSprings')); };
    const needP = (f: (ids: string[]) => void) => () => { const ids = particleIds(); if (ids.length) f(ids); else this.toast(t('ho.needParticles')); };
    const row = (...els: El[]) => { const d = el('div', { class: 'row' }); d.append(...els); return d; };
    const sk = button('bulk-scale-k', t('ho.scaleK')), setk = button('bulk-set-k', t('ho.setK')), setc = button('bulk-set-c', t('ho.setC'));
    sk.onclick = needS((ids) => this.edit([{ op: 'set_springs', ids, scale_k: Number(kf.value) }]));
    setk.onclick = needS((ids) => this.edit([{ op: 'set_springs', ids, k: Number(kv.value) }]));
    setc.onclick = needS((ids) => this.edit([{ op: 'set_springs', ids, c: Number(cv.value) }]));
    const setm = button('bulk-set-m', t('ho.setM')), pin = button('bulk-pin', t('ho.pin')), unpin = button('bulk-unpin', t('ho.unpin'));
    setm.onclick = needP((ids) => this.edit([{ op: 'set_particles', ids, m: Number(mv.value) }]));
    pin.onclick = needP((ids) => this.edit([{ op: 'set_particles', ids, pinned: true }]));
    unpin.onclick = needP((ids) => this.edit([{ op: 'set_particles', ids, pinned: false }]));
    r.append(row(labelled('k ×', kf), sk), row(labelled('k', kv, 'N/m'), setk), row(labelled('c', cv, 'kg/s'), setc),
      row(labelled('m', mv, 'kg'), setm), row(pin, unpin));
    // build
    r.append(el('h3', {}, t('ho.build')));
    const add = el('input', { id: 'build-add', type: 'checkbox' });
    add.onchange = () => { this.drag.enabled = !add.checked && (this.q('drag-on') as HTMLInputElement).checked; };
    const bm = num('build-m', '0.1'), bk = num('build-k', '1e4');
    const connect = button('build-connect', t('ho.connect')), del = button('build-delete', t('ho.delete'));
    connect.onclick = needP((ids) => {
      if (ids.length !== 2) { this.toast(t('ho.needTwo')); return; }
      this.edit([{ op: 'add_spring', a: ids[0], b: ids[1], k: Number(bk.value) }]);
    });
    del.onclick = () => {
      const s = springIds().map((id) => ({ op: 'remove_spring', id })), p = particleIds().map((id) => ({ op: 'remove_particle', id }));
      const m = this.client().model;
      // springs that go with a removed particle are not removed twice
      const gone = new Set([...this.selParticles]);
      const springs = m ? s.filter((_, k) => { const [a, b] = m.springs[[...this.selSprings].sort((x, y) => x - y)[k]]; return !gone.has(a) && !gone.has(b); }) : s;
      this.edit([...springs, ...p]);
      this.selParticles.clear(); this.selSprings.clear(); this.selChanged();
    };
    r.append(labelled('', add, t('ho.add')), row(labelled('m', bm, 'kg')),
      row(labelled('k', bk, 'N/m'), connect), row(del));
    // planes
    r.append(el('h3', {}, t('ho.planes')));
    const pi = el('select', { id: 'plane-index' });
    const pf = num('plane-friction', '0'), ps = num('plane-strength', '0.001'), pd = num('plane-damping', '0'), pr = num('plane-reach', '0.05');
    const pn = el('input', { id: 'plane-normal', type: 'text', value: '0, 0, 1', size: '10' });
    const apply = button('plane-apply', t('ho.apply'));
    pi.onchange = () => this.showPlane();
    apply.onclick = () => {
      const normal = pn.value.split(',').map((x) => Number(x.trim()));
      this.edit([{ op: 'set_plane', index: Number(pi.value), friction: Number(pf.value), strength: Number(ps.value),
        damping: Number(pd.value), reach: Number(pr.value), normal }]);
    };
    r.append(labelled(t('ho.plane'), pi), labelled(t('ho.friction'), pf), labelled(t('ho.strength'), ps, 'N m²'), labelled(t('ho.damping'), pd, 'kg/s'),
      labelled(t('ho.reach'), pr, 'm'), labelled(t('ho.normal'), pn), row(apply));
  }

  private showPlane(): void {
    const m = this.client().model, i = Number(this.q<HTMLSelectElement>('plane-index').value);
    const p = m?.planes[i];
    const dis = !p;
    for (const id of ['plane-friction', 'plane-strength', 'plane-damping', 'plane-reach', 'plane-normal', 'plane-apply']) this.q(id).toggleAttribute('disabled', dis);
    if (!p) return;
    this.q('plane-friction').value = String(p.friction);
    this.q('plane-strength').value = String(p.strength);
    this.q('plane-damping').value = String(p.damping);
    this.q('plane-reach').value = String(p.reach);
    this.q('plane-normal').value = p.normal.map((x) => Number(x.toPrecision(6))).join(', ');
  }

  private stepBy(seconds: number): void {
    const m = this.client().model;
    if (!m) return;
    this.sendBoth({ type: 'step', n: Math.max(1, Math.round(seconds / m.dt)) });
  }

  private setRate(rate: number): void {
    this.sendBoth({ type: 'set_rate', rate });
    (this.q('rate-slider') as HTMLInputElement).value = String(Math.log10(rate));
  }

  private selChanged(): void {
    const m = this.client().model;
    if (m) {
      for (const i of this.selParticles) if (i >= m.ids.length) this.selParticles.delete(i);
      for (const i of this.selSprings) if (i >= m.springs.length) this.selSprings.delete(i);
    }
    this.q('sel-text').textContent = t('ho.selected', { p: this.selParticles.size, s: this.selSprings.size });
  }

  // ---- pointer: shift-click toggles, shift-drag selects a box, a click in build mode adds ----
  private down(e: PointerEvent): void {
    if (e.button !== 0) return;
    if (e.shiftKey) {
      this.view.parts.controls.enabled = false;  // shift-drag selects, it does not pan
      this.boxStart = { x: e.clientX, y: e.clientY };
    } else if ((this.q('build-add') as HTMLInputElement).checked) {
      this.boxStart = null;
    }
  }

  private moveBox(e: PointerEvent): void {
    const s = this.boxStart;
    if (!s) return;
    const wrap = this.box.parentElement!.getBoundingClientRect();
    const l = Math.min(s.x, e.clientX), t = Math.min(s.y, e.clientY);
    Object.assign(this.box.style, { left: `${l - wrap.left}px`, top: `${t - wrap.top}px`, width: `${Math.abs(e.clientX - s.x)}px`, height: `${Math.abs(e.clientY - s.y)}px` });
    this.box.hidden = Math.hypot(e.clientX - s.x, e.clientY - s.y) < 4;
  }

  private up(e: PointerEvent): void {
    const s = this.boxStart;
    this.boxStart = null;
    this.box.hidden = true;
    if (s) {
      this.view.parts.controls.enabled = true;
      const m = this.client().model;
      if (!m) return;
      if (Math.hypot(e.clientX - s.x, e.clientY - s.y) < 4) {  // shift-click: toggle what is under the pointer
        const p = this.view.pick(e.clientX, e.clientY);
        if (p?.kind === 'particle') { if (!this.selParticles.delete(p.index)) this.selParticles.add(p.index); }
        else if (p?.kind === 'spring') { if (!this.selSprings.delete(p.index)) this.selSprings.add(p.index); }
      } else {  // a box: every particle drawn inside it
        const l = Math.min(s.x, e.clientX), r = Math.max(s.x, e.clientX), t = Math.min(s.y, e.clientY), b = Math.max(s.y, e.clientY);
        for (let i = 0; i < m.ids.length; i++) {
          const q = this.view.screenOf(i);
          if (q && q.x >= l && q.x <= r && q.y >= t && q.y <= b) this.selParticles.add(i);
        }
      }
      this.selChanged();
      return;
    }
    if ((this.q('build-add') as HTMLInputElement).checked && !this.readOnly()) this.addAt(e.clientX, e.clientY);
  }

  /// Add a particle where the pointer is, on the drag plane through the centre of mass facing the camera.
  addAt(clientX: number, clientY: number): void {
    const f = this.client().frame;
    if (!f) return;
    const { camera, canvas } = this.view.parts;
    const com = new THREE.Vector3(f.named.comx, f.named.comy, f.named.comz);
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(camera.getWorldDirection(new THREE.Vector3()), com);
    const rect = canvas.getBoundingClientRect();
    const ray = new THREE.Raycaster();
    ray.setFromCamera(new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1), camera);
    const x = ray.ray.intersectPlane(plane, new THREE.Vector3());
    if (!x) return;
    this.edit([{ op: 'add_particle', x: [x.x, x.y, x.z], m: Number((this.q('build-m') as HTMLInputElement).value) }]);
  }

  private tick(): void {
    this.drag.tick();
    this.keyDrag.tick();
    const c = this.client(), f = c?.frame, m = c?.model;
    if (!f || !m || f.n !== m.ids.length) return;
    if (this.readoutsFor !== c.session && !this.readOnly()) {  // once per session: the core keeps them on across loads
      this.readoutsFor = c.session;
      this.measure();
    }
    if (m.revision !== this.modelRev) {  // a new model: plane list, selection bounds
      this.modelRev = m.revision;
      const pi = this.q<HTMLSelectElement>('plane-index'), keep = pi.value;
      pi.replaceChildren(...m.planes.map((_, i) => el('option', { value: String(i) }, t('ho.planeN', { i }))));
      if (keep && Number(keep) < m.planes.length) pi.value = keep;
      this.showPlane();
      this.selChanged();
    }
    if (f.seq === this.lastSeq) return;
    this.lastSeq = f.seq;
    const d = f.named, pos = f.positions;
    this.scrubber.update(f);
    this.q('readout-period').textContent = t('ho.period', { v: fmt(d.period) });
    this.q('readout-nutation').textContent = Number.isFinite(d.nutation_period) ? t('ho.nutation', { v: fmt(d.nutation_period) }) : '';
    this.q('readout-precession').textContent = Number.isFinite(d.precession_rate) ? t('ho.precession', { v: fmt(d.precession_rate) }) : '';
    this.q('readout-work').textContent = t('ho.work', { w: fmt(d.work, 4), d: fmt(d.drag, 4) });
    this.q('rate-text').textContent = t('ho.rateText', { rate: fmt(c.rate, 3) });
    // selection markers
    const sel = [...this.selParticles].filter((i) => i < m.ids.length);
    const sp = new Float32Array(3 * (sel.length + 2 * this.selSprings.size));
    let k = 0;
    for (const i of sel) { sp.set(pos.subarray(3 * i, 3 * i + 3), k); k += 3; }
    for (const s of this.selSprings) {
      if (s >= m.springs.length) continue;
      const [a, b] = m.springs[s];
      for (let j = 0; j < 3; j++) sp[k + j] = 0.5 * (pos[3 * a + j] + pos[3 * b + j]);
      k += 3;
    }
    this.selMarks.geometry.setAttribute('position', new THREE.BufferAttribute(sp.subarray(0, k), 3));
    // centre of mass marker and trail
    const comOn = (this.q('com-on') as HTMLInputElement).checked;
    this.comMark.visible = this.comTrail.visible = comOn;
    if (comOn) {
      const r = 0.03 * this.view.parts.sceneSize;
      this.comMark.position.set(d.comx, d.comy, d.comz);
      this.comMark.scale.set(r, r, r);
      this.comPos.copyWithin(3, 0, (COM_TRAIL - 1) * 3);
      this.comPos[0] = d.comx; this.comPos[1] = d.comy; this.comPos[2] = d.comz;
      this.comCount = Math.min(COM_TRAIL, this.comCount + 1);
      this.comTrail.geometry.setDrawRange(0, this.comCount);
      this.comTrail.geometry.attributes.position.needsUpdate = true;
    }
    // overlay: period, stopwatch, ruler
    const lines: string[] = [];
    if (Number.isFinite(d.period)) lines.push(t('ho.overlay.period', { v: fmt(d.period) }));
    const w = this.watch, shown = (w.running ? f.t : w.stop) - w.start;
    if (w.running || shown > 0) lines.push(t('ho.overlay.watch', { v: localDecimal(shown.toFixed(3)) }));
    const rulerOn = (this.q('ruler-on') as HTMLInputElement).checked && sel.length >= 2;
    this.ruler.visible = rulerOn;
    if (rulerOn) {
      const [a, b] = sel;
      const pa = new THREE.Vector3().fromArray(pos, 3 * a), pb = new THREE.Vector3().fromArray(pos, 3 * b);
      this.ruler.geometry.setFromPoints([pa, pb]);
      lines.push(t('ho.overlay.ruler', { a: m.ids[a], b: m.ids[b], d: localDecimal(pa.distanceTo(pb).toFixed(4)) }));
    }
    if (Number.isFinite(d.work) && d.work !== 0) lines.push(t('ho.overlay.work', { w: fmt(d.work, 4) }));
    this.overlay.textContent = lines.join('  ·  ');
    this.overlay.hidden = lines.length === 0;
  }
}
