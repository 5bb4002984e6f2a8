// The plot builder: any quantity against time or against any other. A quantity is a frame
// diagnostic named in the session's `hello` (with its unit), or a particle's coordinate or speed,
// or a spring's length or strain: those the core adds to the frames on request (`watch`,
// docs/protocol.md), so remote sessions and classes plot them too. Several series per plot; a plot
// against another quantity than t is a phase plot (uPlot mode 2). Under each plot a readout gives
// every series' newest value and range; hovering shows the values under the pointer. The top's
// precession and tilt get the core's theory line (`loaded.theory`).
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import './hands_on.css';
import { fmtNum, yRange } from './plots';
import type { Control, Frame, HelloEvent, Loaded, SimEvent } from './protocol';
import type { LessonTheory, LoadedWithLesson } from './sliders';
import { locale, t } from './i18n';
import { diagnosticLabels } from './i18n/hands_on';

/// A quantity's English name (CSV and JSON columns).
const nameOf = (q: Quantity): string => (q.kind === 'diag' ? q.name : `${q.name} of ${q.kind === 'spring' ? 'spring ' : ''}${q.id}`);

/// A frame diagnostic's name as the builder shows it (in English, and where a language has no label, its own name).
const diagLabel = (n: string): string => diagnosticLabels[locale()]?.[n] ?? n;

export const PARTICLE_QUANTITIES: [string, string][] = [['x', 'm'], ['y', 'm'], ['z', 'm'], ['vx', 'm/s'], ['vy', 'm/s'], ['vz', 'm/s'], ['speed', 'm/s']];
export const SPRING_QUANTITIES: [string, string][] = [['length', 'm'], ['strain', '-']];

/// One plotted quantity: a diagnostic, or a watched particle / spring series.
export interface Quantity { kind: 'diag' | 'particle' | 'spring'; name: string; id?: string }
export const keyOf = (q: Quantity) => (q.kind === 'diag' ? `diag:${q.name}` : `${q.name}:${q.id}`);

const COLORS = ['#ff9f1c', '#2ec4b6', '#e71d36', '#b388ff', '#9ef01a', '#f15bb5'];
const THEORY_COLOR = '#fefae0';
const MAX_ROWS = 3000;  // time plots
const MAX_PHASE = 900;  // phase plots: below 4 points per pixel column, where uPlot would decimate

/// The watched values at the end of a frame (flag bit 2): u32 count, u32 0, f64 values.
export function watchValues(f: Frame): Float64Array | null {
  const buf = f.diag.buffer as ArrayBuffer;
  const flags = new DataView(buf).getUint16(6, true);
  if ((flags & 4) === 0) return null;
  const off = f.positions.byteOffset + 12 * f.n + (f.strains ? 4 * f.s : 0);
  const dv = new DataView(buf);
  const w = dv.getUint32(off, true);
  const out = new Float64Array(w);
  for (let i = 0; i < w; i++) out[i] = dv.getFloat64(off + 8 + 8 * i, true);
  return out;
}

/// `label` is shown (in the page's language); `name` is the series' English name, the column of the
/// CSV and JSON downloads (the same whatever the language).
interface Series { q: Quantity; label: string; name: string; unit: string; color: string; theory?: 'precession' | 'tilt' }

class CustomPlot {
  readonly box: HTMLDivElement;
  u: uPlot | null = null;
  xs: number[] = [];
  cols: number[][] = [];    // one per series (then the theory line, when there is one)
  readout: HTMLDivElement;
  hover: HTMLDivElement;
  private phi0 = NaN; private t0 = NaN;
  constructor(host: HTMLElement, readonly x: Quantity, readonly xUnit: string, readonly xLabel: string, public series: Series[], private theory: () => LessonTheory) {
    this.box = document.createElement('div');
    this.box.className = 'plot custom-plot';
    host.appendChild(this.box);
    this.readout = document.createElement('div');
    this.readout.className = 'readout';
    this.hover = document.createElement('div');
    this.hover.className = 'readout hover';
    this.hover.textContent = t('pb.hover');
    const remove = document.createElement('button');
    remove.textContent = t('pb.remove');
    remove.className = 'remove-plot';
    remove.onclick = () => this.onRemove?.();
    this.box.append(this.readout, this.hover, remove);
    this.build();
  }
  onRemove?: () => void;
  get phase(): boolean { return !(this.x.kind === 'diag' && this.x.name === 't'); }
  get title(): string { return t('pb.vs', { y: this.series.map((s) => s.label).join(', '), x: this.xLabel }); }
  /// Theory lines drawn (the top's mean precession, its max tilt) for time plots.
  theoryLines(): Series[] {
    if (this.phase) return [];
    const th = this.theory();
    return this.series.filter((s) => s.theory && th[s.theory === 'precession' ? 'mean_precession' : 'max_tilt']).map((s) => ({
      q: s.q, label: t(s.theory === 'precession' ? 'pb.theory.precession' : 'pb.theory.tilt'),
      name: `theory: ${s.theory === 'precession' ? 'rigid mean precession' : 'rigid max tilt'}`, unit: s.unit, color: THEORY_COLOR, theory: s.theory }));
  }
  allSeries(): Series[] { return [...this.series, ...this.theoryLines()]; }

  build(): void {
    this.u?.destroy();
    const all = this.allSeries();
    this.cols = all.map(() => []);
    this.xs = [];
    this.phi0 = this.t0 = NaN;
    const units = [...new Set(this.series.map((s) => s.unit))].join(', ');
    const yLabel = `${this.series.map((s) => s.label).join(', ')} [${units}]`;
    const xLabel = `${this.xLabel} [${this.xUnit}]`;
    const axis = { stroke: '#aab', grid: { stroke: '#2a3140', width: 1 }, ticks: { stroke: '#2a3140' } };
    const width = Math.max(220, (this.box.parentElement?.clientWidth ?? 300) - 8);
    const opts: uPlot.Options = {
      title: this.title, width, height: 190, mode: this.phase ? 2 : 1,
      legend: { show: false },
      scales: { x: { time: false, auto: true, range: (_u, a, b) => yRange(a, b) }, y: { auto: true, range: (_u, a, b) => yRange(a, b) } },
      axes: [{ ...axis, label: xLabel, values: (_u, s) => s.map((v) => fmtNum(v, 4)) },
        { ...axis, label: yLabel, size: 64, values: (_u, s) => s.map((v) => fmtNum(v, 4)) }],
      series: this.phase
        ? [{}, ...all.map((s) => ({ label: s.label, stroke: s.color, width: 1.6, facets: [{ scale: 'x', auto: true }, { scale: 'y', auto: true }], paths: uPlot.paths.linear!(), points: { show: false } }))] as uPlot.Series[]
        : [{ label: 't' }, ...all.map((s) => ({ label: s.label, stroke: s.color, width: s.theory && s.color === THEORY_COLOR ? 1.2 : 1.8, dash: s.color === THEORY_COLOR ? [5, 4] : undefined, points: { show: false } }))],
      hooks: { setCursor: [(u) => this.showHover(u)] },
    };
    this.u = new uPlot(opts, (this.phase ? [null, ...all.map(() => [[], []])] : [[], ...all.map(() => [])]) as unknown as uPlot.AlignedData, this.box);
    this.box.insertBefore(this.u.root, this.readout);
  }

  clear(): void { this.xs = []; for (const c of this.cols) c.length = 0; this.phi0 = this.t0 = NaN; }

  push(x: number, ys: number[], t: number): void {
    const th = this.theory();
    const lines = this.theoryLines();
    const row = [...ys];
    for (const l of lines) {
      if (l.theory === 'precession') {
        const y = ys[this.series.indexOf(this.series.find((s) => s.theory === 'precession')!)];
        if (Number.isNaN(this.phi0) && Number.isFinite(y)) { this.phi0 = y; this.t0 = t; }
        row.push(this.phi0 + th.mean_precession.value * (t - this.t0));
      } else row.push((th.max_tilt.value * Math.PI) / 180);
    }
    this.xs.push(x);
    row.forEach((v, i) => this.cols[i]?.push(v));
    const max = this.phase ? MAX_PHASE : MAX_ROWS;
    if (this.xs.length > max) { const k = this.xs.length - max; this.xs.splice(0, k); for (const c of this.cols) c.splice(0, k); }
  }

  redraw(): void {
    if (!this.u) return;
    const g = (c: number[]) => c.map((v) => (Number.isFinite(v) ? v : null));
    const data = this.phase ? [null, ...this.cols.map((c) => [g(this.xs), g(c)])] : [this.xs, ...this.cols.map(g)];
    this.u.setData(data as unknown as uPlot.AlignedData);
    const parts = this.allSeries().map((s, k) => {
      const c = this.cols[k] ?? [];
      let lo = Infinity, hi = -Infinity, last = NaN;
      for (const v of c) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); last = v; }
      const unit = s.unit === '-' ? '' : ` ${s.unit}`;
      const text = Number.isFinite(last) ? t('pb.readout', { last: fmtNum(last), unit, lo: fmtNum(lo), hi: fmtNum(hi) }) : t('pb.none');
      return `<span class="ro"><i style="background:${s.color}"></i>${s.label}: ${text}</span>`;
    });
    const html = parts.join(' ');
    if (this.readout.innerHTML !== html) this.readout.innerHTML = html;
  }

  private showHover(u: uPlot): void {
    const left = u.cursor.left ?? -1, top = u.cursor.top ?? -1;
    if (left < 0 || top < 0) return;
    const xv = u.posToVal(left, 'x'), yv = u.posToVal(top, 'y');
    if (this.phase) {
      this.hover.textContent = t('pb.atPointer', { x: this.xLabel, xv: fmtNum(xv), unit: this.xUnit, yv: fmtNum(yv) });
      return;
    }
    const i = u.cursor.idx;
    if (i == null) return;
    const vals = this.allSeries().map((s, k) => `${s.label} = ${fmtNum(this.cols[k]?.[i] ?? NaN)}${s.unit === '-' ? '' : ` ${s.unit}`}`);
    this.hover.textContent = `t = ${fmtNum(this.xs[i])} s: ${vals.join(', ')}`;
  }

  destroy(): void { this.u?.destroy(); this.box.remove(); }
}

/// The builder's panel and its plots.
export class PlotBuilder {
  readonly box: HTMLElement;
  plots: CustomPlot[] = [];
  private names: string[] = [];
  private units: string[] = [];
  private model: Loaded | null = null;
  private theory: LessonTheory = {};
  private watchIndex = new Map<string, number>();
  private lastT = -Infinity;

  constructor(before: HTMLElement, private send: (m: Control) => void, private readOnly: () => boolean) {
    this.box = document.createElement('section');
    this.box.id = 'plot-builder';
    this.box.innerHTML = `<h3>${t('pb.title')}</h3>
      <div class="pb-row"><label for="pb-y">${t('pb.plot')}</label> <select id="pb-y"></select> <select id="pb-y-id" aria-label="${t('pb.yId')}"></select> <select id="pb-y-q" aria-label="${t('pb.q')}"></select></div>
      <div class="pb-row"><label for="pb-x">${t('pb.against')}</label> <select id="pb-x"></select> <select id="pb-x-id" aria-label="${t('pb.xId')}"></select> <select id="pb-x-q" aria-label="${t('pb.q')}"></select></div>
      <div class="pb-row"><label for="pb-into">${t('pb.into')}</label> <select id="pb-into"><option value="new">${t('pb.newPlot')}</option></select> <button id="pb-add">${t('pb.add')}</button></div>
      <div id="pb-plots"></div>`;
    before.parentElement!.insertBefore(this.box, before);
    for (const axis of ['y', 'x'] as const) {
      this.sel(`pb-${axis}`).onchange = () => this.syncPicker(axis);
      this.sel(`pb-${axis}-id`).onchange = () => this.syncPicker(axis, true);
    }
    (this.box.querySelector('#pb-add') as HTMLButtonElement).onclick = () => this.addFromPicker();
    (window as unknown as { hookeBuilder: PlotBuilder }).hookeBuilder = this;
  }

  private sel(id: string): HTMLSelectElement { return this.box.querySelector(`#${id}`) as HTMLSelectElement; }

  hello(h: HelloEvent): void {
    this.names = h.frame?.diagnostics ?? [];
    this.units = h.frame?.diagnostic_units ?? [];
    this.fillKinds();
  }

  private fillKinds(): void {
    for (const axis of ['y', 'x'] as const) {
      const s = this.sel(`pb-${axis}`);
      const keep = s.value;
      const opts = this.names.map((n, i) => new Option(`${diagLabel(n)} [${this.units[i] ?? '-'}]`, `diag:${n}`));
      s.replaceChildren(new Option(t('pb.aParticle'), 'particle'), new Option(t('pb.aSpring'), 'spring'), ...opts);
      s.value = keep || (axis === 'x' ? 'diag:t' : 'diag:kinetic');
      if (!s.value) s.selectedIndex = 2;
      this.syncPicker(axis);
    }
  }

  private syncPicker(axis: 'x' | 'y', keepId = false): void {
    const kind = this.sel(`pb-${axis}`).value;
    const idSel = this.sel(`pb-${axis}-id`), qSel = this.sel(`pb-${axis}-q`);
    const m = this.model;
    const isP = kind === 'particle', isS = kind === 'spring';
    idSel.hidden = qSel.hidden = !(isP || isS);
    if (!(isP || isS) || !m) return;
    if (!keepId) {
      const ids = isP ? m.ids : m.spring_ids;
      idSel.replaceChildren(...ids.map((id) => new Option(t(isP ? 'pb.particle' : 'pb.spring', { id }), id)));
      qSel.replaceChildren(...(isP ? PARTICLE_QUANTITIES : SPRING_QUANTITIES).map(([q, u]) => new Option(`${q} [${u}]`, q)));
    }
  }

  private picked(axis: 'x' | 'y'): Quantity {
    const kind = this.sel(`pb-${axis}`).value;
    if (kind === 'particle' || kind === 'spring') return { kind, id: this.sel(`pb-${axis}-id`).value, name: this.sel(`pb-${axis}-q`).value };
    return { kind: 'diag', name: kind.slice(5) };
  }

  private unitOf(q: Quantity): string {
    if (q.kind === 'diag') return this.units[this.names.indexOf(q.name)] ?? '-';
    return (q.kind === 'particle' ? PARTICLE_QUANTITIES : SPRING_QUANTITIES).find(([n]) => n === q.name)?.[1] ?? '-';
  }
  private labelOf(q: Quantity): string { return q.kind === 'diag' ? diagLabel(q.name) : t(q.kind === 'spring' ? 'pb.ofSpring' : 'pb.of', { q: q.name, id: q.id }); }

  private addFromPicker(): void {
    const into = this.sel('pb-into').value;
    this.add(this.picked('y'), into === 'new' ? this.picked('x') : null, into === 'new' ? -1 : Number(into));
  }

  /// Add quantity y to plot `index` (-1: a new plot against x). Returns the plot's index.
  add(y: Quantity, x: Quantity | null, index = -1): number {
    let plot = this.plots[index];
    const s: Series = { q: y, label: this.labelOf(y), name: nameOf(y), unit: this.unitOf(y), color: COLORS[0],
      theory: y.kind === 'diag' && (y.name === 'precession' || y.name === 'tilt') ? y.name : undefined };
    if (!plot) {
      const xq = x ?? { kind: 'diag', name: 't' };
      plot = new CustomPlot(this.box.querySelector('#pb-plots')!, xq, this.unitOf(xq), this.labelOf(xq), [s], () => this.theory);
      plot.onRemove = () => { const i = this.plots.indexOf(plot!); if (i >= 0) this.plots.splice(i, 1); plot!.destroy(); this.fillInto(); this.syncWatch(); };
      this.plots.push(plot);
    } else {
      if (plot.series.some((t) => keyOf(t.q) === keyOf(y))) return this.plots.indexOf(plot);
      s.color = COLORS[plot.series.length % COLORS.length];
      plot.series.push(s);
      plot.build();
    }
    this.fillInto();
    this.syncWatch();
    return this.plots.indexOf(plot);
  }

  private fillInto(): void {
    const s = this.sel('pb-into');
    s.replaceChildren(new Option(t('pb.newPlot'), 'new'), ...this.plots.map((p, i) => new Option(t('pb.plotN', { n: i + 1, title: p.title }), String(i))));
  }

  /// Ask the core for every particle / spring series the plots use.
  private syncWatch(): void {
    if (this.readOnly()) return;
    const seen = new Set<string>();
    const series: Record<string, unknown>[] = [];
    for (const p of this.plots) for (const q of [p.x, ...p.series.map((s) => s.q)]) {
      if (q.kind === 'diag' || seen.has(keyOf(q))) continue;
      seen.add(keyOf(q));
      series.push(q.kind === 'particle' ? { particle: q.id, q: q.name } : { spring: q.id, q: q.name });
    }
    if (this.model) this.send({ type: 'watch', series });
  }

  /// Session events: the model, the watched series' layout, parameter changes (theory).
  event(e: SimEvent): void {
    if (e.type === 'watching') {
      this.watchIndex.clear();
      ((e as unknown as { series: { key: string }[] }).series ?? []).forEach((s, i) => this.watchIndex.set(s.key, i));
    } else if (e.type === 'param') {
      this.theory = ((e as unknown as { theory?: LessonTheory }).theory) ?? {};
    }
  }

  loaded(m: LoadedWithLesson): void {
    const fresh = m.reason === 'load';
    this.model = m;
    this.theory = m.theory ?? {};
    if (m.reason !== 'edit') { for (const p of this.plots) { p.build(); } this.lastT = -Infinity; }
    if (fresh) {
      // a new scene: series of particles or springs it lacks are dropped, the rest watched again
      for (const p of [...this.plots]) {
        const has = (q: Quantity) => q.kind === 'diag' || (q.kind === 'particle' ? m.ids : m.spring_ids).includes(q.id!);
        if (!has(p.x)) { p.onRemove?.(); continue; }
        p.series = p.series.filter((s) => has(s.q));
        if (!p.series.length) p.onRemove?.(); else p.build();
      }
      this.watchIndex.clear();
      this.syncWatch();
    }
    this.syncPicker('x');
    this.syncPicker('y');
    this.fillInto();
  }

  private value(q: Quantity, f: Frame, w: Float64Array | null): number {
    if (q.kind === 'diag') return q.name === 't' ? f.t : f.named[q.name] ?? NaN;
    const i = this.watchIndex.get(keyOf(q));
    return i === undefined || !w || i >= w.length ? NaN : w[i];
  }

  frame(f: Frame): void {
    if (!this.plots.length) return;
    if (f.t < this.lastT) for (const p of this.plots) p.clear();
    if (f.t === this.lastT) return;
    this.lastT = f.t;
    const w = watchValues(f);
    for (const p of this.plots) p.push(this.value(p.x, f, w), p.series.map((s) => this.value(s.q, f, w)), f.t);
  }

  redraw(): void { for (const p of this.plots) p.redraw(); }
}
