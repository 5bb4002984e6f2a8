// The stroboscope toggle in the view's corner: the core's `strobe` (docs/protocol.md) makes every
// frame carry the body as it was at the last flash, one spin turn apart (the core's `spin`
// diagnostic) or at the flashes per second typed here, so a top at 100 rad/s shown at 30-60 frames
// per second neither blurs nor aliases into a slow or backward spin: its ring stands still and the
// precession of its axis shows. The readout gives the flash interval and the time shown (the
// frame's diagnostics strobe_period and strobe_t). The run itself is not changed.
import type { SimClient } from './app';
import { onLocaleChange, t } from './i18n';

export class Strobe {
  readonly toggle: HTMLInputElement;
  readonly hz: HTMLInputElement;
  readonly readout: HTMLSpanElement;
  private label: HTMLLabelElement;
  private hzLabel: HTMLLabelElement;
  private lastSeq = -1;
  private client0: SimClient | null = null;

  constructor(tools: HTMLElement, private client: () => SimClient | undefined, private readOnly: () => boolean) {
    this.label = document.createElement('label');
    this.toggle = document.createElement('input');
    this.toggle.type = 'checkbox';
    this.toggle.id = 'strobe-on';
    this.label.append(this.toggle, document.createElement('span'));
    this.hzLabel = document.createElement('label');
    this.hz = document.createElement('input');
    this.hz.type = 'number';
    this.hz.id = 'strobe-hz';
    this.hz.min = '0';
    this.hz.max = '1000';
    this.hz.step = 'any';
    this.hz.size = 5;
    this.hzLabel.append(this.hz, document.createElement('span'));
    this.readout = document.createElement('span');
    this.readout.id = 'strobe-readout';
    tools.append(this.label, this.hzLabel, this.readout);
    this.toggle.onchange = () => this.send();
    this.hz.onchange = () => { if (this.toggle.checked) this.send(); };
    this.relabel();
    onLocaleChange(() => this.relabel());
    const loop = () => { this.tick(); requestAnimationFrame(loop); };
    requestAnimationFrame(loop);
  }

  private send(): void {
    const c = this.client();
    if (!c || this.readOnly()) return;
    const hz = Number(this.hz.value);
    // spin blur draws the arcs between frames shown: with flashes those are not the frames' times
    const blur = document.getElementById('spin-blur') as HTMLInputElement | null;
    if (this.toggle.checked && blur?.checked) blur.click();
    c.send(this.toggle.checked ? { type: 'strobe', on: true, hz: this.hz.value !== '' && hz > 0 ? hz : null } : { type: 'strobe', on: false });
  }

  private relabel(): void {
    this.label.title = t('strobe.toggle.title');
    (this.label.lastChild as HTMLElement).textContent = ` ${t('strobe.toggle')}`;
    this.hzLabel.title = t('strobe.hz.title');
    (this.hzLabel.lastChild as HTMLElement).textContent = ` ${t('strobe.hz')}`;
    this.hz.placeholder = t('strobe.spinPlaceholder');
    this.lastSeq = -1;
  }

  private tick(): void {
    const c = this.client(), f = c?.frame;
    this.toggle.disabled = this.hz.disabled = !c?.model || this.readOnly();
    if (c !== this.client0) {  // a new session (run here / on the server) starts without flashes
      this.client0 = c ?? null;
      this.toggle.checked = false;
    }
    if (!f || f.seq === this.lastSeq) return;
    this.lastSeq = f.seq;
    const ts = f.named.strobe_t, period = f.named.strobe_period;
    // the session's own setting (a class's viewers follow the host's)
    if (this.readOnly()) this.toggle.checked = Number.isFinite(ts);
    if (!this.toggle.checked) { this.readout.textContent = ''; return; }
    if (!Number.isFinite(period)) { this.readout.textContent = t('strobe.noSpin'); return; }
    const hz = Number(this.hz.value);
    this.readout.textContent = this.hz.value !== '' && hz > 0
      ? t('strobe.fixed', { ms: period * 1000, hz, t: ts })
      : t('strobe.spin', { ms: period * 1000, t: ts });
  }
}
