// Spin blur: a fast top's spin drawn as it is. At 100 rad/s a top turns 3.3 rad between two
// frames shown at 30 per second; its 12-fold ring then seems to turn slowly or backwards (frame
// aliasing). With "spin blur" on, every particle off the axis draws the arc it swept since the
// previous frame shown, about the figure axis, at the core's `spin` diagnostic (L . e3 / I3):
// a full circle once that angle passes one turn. A readout gives the spin and the angle per frame.
import * as THREE from 'three';
import type { Frame, Loaded } from './protocol';
import { localDecimal, t } from './i18n';

const SEGMENTS = 24;      // per arc
const COLOR = 0x7fd4ff;

export class SpinBlur {
  enabled = false;
  private lines: THREE.LineSegments;
  private pos = new Float32Array(0);
  private lastT = NaN;
  private sweep = 0;            // angle swept between the last two frames shown [rad]
  readonly readout: HTMLSpanElement;
  readonly toggle: HTMLInputElement;

  constructor(scene: THREE.Scene, tools: HTMLElement) {
    this.lines = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: COLOR }));
    this.lines.frustumCulled = false;
    this.lines.visible = false;
    scene.add(this.lines);
    const label = document.createElement('label');
    label.title = t('spin.title');
    label.innerHTML = `<input id="spin-blur" type="checkbox"> ${t('spin.blur')}`;
    this.toggle = label.querySelector('input')!;
    this.toggle.onchange = () => { this.enabled = this.toggle.checked; this.lines.visible = false; };
    this.readout = document.createElement('span');
    this.readout.id = 'spin-readout';
    tools.append(label, this.readout);
  }

  /// A new frame shown: `spin` from the core, arcs for every free particle off the axis.
  update(f: Frame, m: Loaded): void {
    const spin = f.named.spin;
    const iv = m.roles.pivot, ia = m.roles.axis;
    if (iv === undefined || ia === undefined || !Number.isFinite(spin)) {
      this.lines.visible = false; this.readout.textContent = ''; this.lastT = NaN;
      return;
    }
    if (Number.isFinite(this.lastT) && f.t > this.lastT) this.sweep = Math.abs(spin) * (f.t - this.lastT);
    else if (!(f.t >= this.lastT)) this.sweep = 0;
    this.lastT = f.t;
    const turns = Math.abs(spin) / (2 * Math.PI);
    this.readout.textContent = t('spin.readout', { spin: localDecimal(spin.toFixed(1)), turns: localDecimal(turns.toFixed(2)), deg: (this.sweep * 180 / Math.PI).toFixed(0) });
    if (!this.enabled) { this.lines.visible = false; return; }
    const p = f.positions;
    const v = new THREE.Vector3().fromArray(p, 3 * iv);
    const k = new THREE.Vector3().fromArray(p, 3 * ia).sub(v).normalize();
    const angle = Math.min(2 * Math.PI, this.sweep) * Math.sign(spin || 1);
    const free = m.pinned.map((pin, i) => !pin && i !== iv && i !== ia);
    const count = free.filter(Boolean).length;
    if (this.pos.length !== count * SEGMENTS * 6) {
      this.pos = new Float32Array(count * SEGMENTS * 6);
      this.lines.geometry.setAttribute('position', new THREE.BufferAttribute(this.pos, 3));
    }
    const r = new THREE.Vector3(), c = new THREE.Vector3(), kr = new THREE.Vector3(), a = new THREE.Vector3(), b = new THREE.Vector3();
    let o = 0;
    free.forEach((isFree, i) => {
      if (!isFree) return;
      const x = new THREE.Vector3().fromArray(p, 3 * i);
      c.copy(k).multiplyScalar(x.clone().sub(v).dot(k)).add(v);  // foot on the axis
      r.copy(x).sub(c);
      kr.crossVectors(k, r);
      // the arc behind the particle: rotated back by up to `angle` about the axis
      for (let s = 0; s < SEGMENTS; s++) {
        const f0 = -angle * (s / SEGMENTS), f1 = -angle * ((s + 1) / SEGMENTS);
        a.copy(c).addScaledVector(r, Math.cos(f0)).addScaledVector(kr, Math.sin(f0));
        b.copy(c).addScaledVector(r, Math.cos(f1)).addScaledVector(kr, Math.sin(f1));
        this.pos.set([a.x, a.y, a.z, b.x, b.y, b.z], o);
        o += 6;
      }
    });
    (this.lines.geometry.getAttribute('position') as THREE.BufferAttribute).needsUpdate = true;
    this.lines.visible = true;
  }
}
