// Time: the history scrubber over the core's ring buffer (the last minute of the run, kept in the
// Controller of the worker or the server's session: "history", "seek"; docs/protocol.md) and the
// named snapshots ("snapshot", "restore"). Dragging the slider goes back to the stored state at or
// before that time; Resume plays on from there, bit-identically to a run that never went back.
import type { SimClient } from './app';
import type { Frame, SnapshotEvent } from './protocol';
import { localDecimal, t } from './i18n';

const SEEK_MS = 80;  // at most ~12 seeks per second while the slider moves

export class Scrubber {
  private slider: HTMLInputElement;
  private text: HTMLElement;
  private list: HTMLElement;
  private lastSeek = 0;
  private timer = 0;
  private scrubbing = false;

  constructor(parent: HTMLElement, private client: () => SimClient, private readOnly: () => boolean) {
    const h = document.createElement('h3');
    h.textContent = t('scrub.title');
    const label = document.createElement('label');
    label.append(`${t('scrub.history')} `);
    this.slider = Object.assign(document.createElement('input'), { id: 'scrub', type: 'range', min: '0', max: '0', step: '0.01', value: '0' });
    this.slider.setAttribute('aria-label', t('scrub.label'));
    label.append(this.slider);
    this.text = Object.assign(document.createElement('div'), { id: 'scrub-text', className: 'muted' });
    const row = Object.assign(document.createElement('div'), { className: 'row' });
    const resume = Object.assign(document.createElement('button'), { id: 'scrub-resume', type: 'button', textContent: t('scrub.resume') });
    resume.onclick = () => { this.scrubbing = false; if (!this.readOnly()) this.client().send({ type: 'play' }); };
    row.append(resume);
    this.slider.oninput = () => { this.scrubbing = true; this.seekSoon(); };
    this.slider.onchange = () => { this.scrubbing = true; this.seekSoon(); };
    const snapRow = Object.assign(document.createElement('div'), { className: 'row' });
    const name = Object.assign(document.createElement('input'), { id: 'snap-name', type: 'text', value: 'A', size: 8 });
    const nameLabel = document.createElement('label');
    nameLabel.append(`${t('scrub.snapName')} `, name);
    const save = Object.assign(document.createElement('button'), { id: 'snap-save', type: 'button', textContent: t('scrub.save') });
    save.onclick = () => void this.save(name.value.trim() || 'default');
    snapRow.append(nameLabel, save);
    this.list = Object.assign(document.createElement('div'), { id: 'snap-list', className: 'row' });
    parent.append(h, label, this.text, row, snapRow, this.list);
  }

  private seekSoon(): void {
    if (this.timer || this.readOnly()) return;
    const wait = Math.max(0, this.lastSeek + SEEK_MS - performance.now());
    this.timer = window.setTimeout(() => {
      this.timer = 0;
      this.lastSeek = performance.now();
      this.client().send({ type: 'seek', t: Number(this.slider.value) });
    }, wait);
  }

  private async save(name: string): Promise<void> {
    if (this.readOnly()) return;
    try {
      const e = (await this.client().ask({ type: 'snapshot', name }, 'snapshot')) as SnapshotEvent;
      this.showNames(e.names);
    } catch (err) { console.warn(String(err)); }
  }

  private showNames(names: string[]): void {
    this.list.replaceChildren(...names.filter((n) => n !== 'good').map((n) => {
      const b = Object.assign(document.createElement('button'), { type: 'button', className: 'snap-restore', textContent: t('scrub.restore', { name: n }) });
      b.onclick = () => { if (!this.readOnly()) this.client().send({ type: 'restore', name: n }); };
      return b;
    }));
  }

  /// Follow the run: the slider spans the history, and sits at the current time.
  update(f: Frame): void {
    const t0 = f.named.history_t0, t1 = f.named.history_t1;
    if (!Number.isFinite(t0) || !Number.isFinite(t1)) { this.text.textContent = t('scrub.none'); return; }
    this.slider.min = String(t0);
    this.slider.max = String(t1);
    if (f.status === 'playing') this.scrubbing = false;
    if (!this.scrubbing && document.activeElement !== this.slider) this.slider.value = String(f.t);
    this.text.textContent = t('scrub.text', { t0: localDecimal(t0.toFixed(2)), t1: localDecimal(t1.toFixed(2)), t: localDecimal(f.t.toFixed(3)) });
  }
}
