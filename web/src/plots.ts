// Time-series plots (uPlot): energies, energy drift E + W - E0 (and the compared integrator's),
// L_z, the energy in the spring vibrations (both integrators), and for tops the tilt and precession angle with rigid-theory reference lines.
// The series are kept here so they can be exported as CSV / JSON.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { axisColors, themedColor } from './theme';
import { localDecimal, t, type Key } from './i18n';

/// The string-table keys of the plots' titles, axis units and series, by their English names (the
/// names stay the series' identifiers: CSV and JSON columns, data-plot, the tests).
const LABEL_KEYS: Record<string, Key> = {
  'Energy': 'plot.energy', 'Energy drift E + W - E0': 'plot.drift', 'Angular momentum L_z': 'plot.lz',
  'Energy in the spring vibrations': 'plot.vibration', 'Tilt of the axis': 'plot.tilt', 'Precession angle': 'plot.precession',
  'J (log): spring, contact, W': 'plot.units.logEnergy', 'deg': 'unit.deg', 't [s]': 'plot.t',
  'kinetic': 'series.kinetic', 'spring': 'series.spring', 'gravity': 'series.gravity', 'contact': 'series.contact',
  'dissipated W': 'series.dissipated', 'E + W': 'series.total', 'E + W - E0': 'series.drift',
  'E + W - E0 (compare)': 'series.driftCompare', 'L_z': 'series.lz', 'L_z (compare)': 'series.lzCompare',
  'spring vibrations': 'series.vibration', 'spring vibrations (compare)': 'series.vibrationCompare',
  'tilt [deg]': 'series.tilt', 'rigid tilt min': 'series.tiltMin', 'rigid tilt max': 'series.tiltMax',
  'precession [rad]': 'series.precession', 'rigid mean precession': 'series.precessionTheory',
};
/// A plot's title, unit or series name in the page's language.
const label = (name: string): string => (LABEL_KEYS[name] ? t(LABEL_KEYS[name]) : name);

const MAX_POINTS = 4000;

/// A table of columns sharing the time column; oldest rows dropped past MAX_POINTS.
export class SeriesTable {
  cols: number[][];
  constructor(readonly names: string[]) { this.cols = names.map(() => []); }
  push(row: number[]): void {
    for (let i = 0; i < this.cols.length; i++) this.cols[i].push(row[i] ?? NaN);
    if (this.cols[0].length > MAX_POINTS) for (const c of this.cols) c.splice(0, c.length - MAX_POINTS);
  }
  clear(): void { for (const c of this.cols) c.length = 0; }
  get length(): number { return this.cols[0].length; }
}

interface PlotSpec {
  title: string; table: SeriesTable; units: string; colors: string[]; dash?: (number[] | undefined)[];
  /// Series that are exactly zero so far are not drawn (a contact energy without contact would
  /// hide under the dissipated energy); the readout says "= 0".
  hideZero?: boolean;
  /// Series drawn against a second, logarithmic y axis on the right (its label `units2`): the
  /// small energies (never negative), which would otherwise be flat lines under the large ones
  /// and under each other. Non-positive samples are gaps there.
  right?: boolean[];
  units2?: string;
}

/// Every series' colour differs from the others in its plot: the browser tests find each line by it.
const PALETTE = ['#e6e6e6', '#4fa3ff', '#ff7a45', '#a8e05f', '#c78bff', '#ffd23f', '#45d6c6', '#ff4f7a'];

/// Smallest y span shown, relative to the values' magnitude and absolute: a quantity constant to
/// rounding (L_z of a planar swing, 1e-15) draws as a flat line mid-plot instead of magnified noise.
const MIN_SPAN_REL = 1e-6;
const MIN_SPAN_ABS = 1e-12;

/// The y range for data between dmin and dmax: a 6 % margin each side, never narrower than the
/// minimum span, [-1, 1] while there is no data. In a plot with two y axes the left axis' data
/// take the upper band and the right axis' the lower band (each 45 % of the height), so lines of
/// the two axes never cover each other.
export function yRange(dmin: number | null, dmax: number | null, band: 'full' | 'upper' | 'lower' = 'full'): [number, number] {
  if (dmin == null || dmax == null || !Number.isFinite(dmin) || !Number.isFinite(dmax)) return [-1, 1];
  const mid = (dmin + dmax) / 2;
  const span = Math.max(dmax - dmin, MIN_SPAN_REL * Math.max(Math.abs(dmin), Math.abs(dmax)), MIN_SPAN_ABS);
  const lo = mid - span / 2, hi = mid + span / 2;
  if (band === 'upper') return [lo - 1.28 * span, hi + 0.06 * span];
  if (band === 'lower') return [lo - 0.06 * span, hi + 1.28 * span];
  return [lo - 0.06 * span, hi + 0.06 * span];
}

/// A number for readouts: `digits` significant digits, exponent form for tiny or huge values.
export function fmtNum(v: number, digits = 5): string {
  if (!Number.isFinite(v)) return '–';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a < 1e-3 || a >= 1e6) return v.toExponential(digits - 1);
  return String(Number(v.toPrecision(digits)));
}

/// The range of a log axis in its band (the lower one): in decades, at least one decade tall.
export function logRange(dmin: number | null, dmax: number | null): [number, number] {
  if (dmin == null || dmax == null || !(dmin > 0) || !(dmax > 0)) return [1e-6, 1];
  const lo = Math.log10(dmin), hi = Math.log10(dmax), span = Math.max(hi - lo, 1);
  const mid = (lo + hi) / 2;
  return [10 ** (mid - span / 2 - 0.06 * span), 10 ** (mid + span / 2 + 1.28 * span)];
}

/// Ticks of a log axis: the powers of ten in range (at most 4 labelled).
function logSplits(min: number, max: number): number[] {
  const a = Math.ceil(Math.log10(min)), b = Math.floor(Math.log10(max));
  const step = Math.max(1, Math.ceil((b - a + 1) / 4));
  const out: number[] = [];
  for (let k = a; k <= b; k += step) out.push(10 ** k);
  return out;
}

/// Tick labels: the splits share one step, so print them with just the digits that step needs.
function tickLabels(splits: number[]): string[] {
  const fin = splits.filter((v) => v != null && Number.isFinite(v));
  if (fin.length < 2) return splits.map((v) => fmtNum(v));
  const step = Math.abs(fin[1] - fin[0]) || 1;
  const mag = Math.max(...fin.map(Math.abs));
  if (mag < 1e-3 || mag >= 1e6) {
    // exponent form with enough mantissa digits to tell neighbouring ticks apart
    const digits = Math.min(12, Math.max(1, Math.ceil(Math.log10(mag / step)) + 1));
    return splits.map((v) => (v === 0 ? '0' : v.toExponential(digits)));
  }
  const dec = Math.min(15, Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
  return splits.map((v) => v.toFixed(dec));
}

/// uPlot treats only null as a gap: NaN (no comparison, no theory value) must not reach it.
const gapped = (c: number[]): (number | null)[] => c.map((v) => (Number.isFinite(v) ? v : null));

interface SeriesView { label: string; color: string; dashed: boolean; drawn: boolean; finite: number; zero: boolean; log: boolean }

class Plot {
  private u: uPlot;
  private readout: HTMLDivElement;
  private shown: boolean[];  // by uPlot series index
  private order: number[];   // table column of each uPlot series (after the time column)
  constructor(host: HTMLElement, readonly spec: PlotSpec) {
    const box = document.createElement('div');
    box.className = 'plot';
    box.dataset.plot = spec.title;
    host.appendChild(box);
    const series: uPlot.Series[] = [{ label: label('t [s]') }];
    // Drawing order: the left axis' series first, then the right axis' (small values that would
    // otherwise sit under a large one near its axis' zero). Earlier series are drawn wider, so a line
    // that coincides with a later one still shows as a border around it. uPlot marks the points
    // itself while they are sparse.
    const n = spec.table.names.length - 1;
    this.order = [...Array(n).keys()].map((i) => i + 1).sort((a, b) => Number(!!spec.right?.[a - 1]) - Number(!!spec.right?.[b - 1]));
    this.order.forEach((col, k) => series.push({
      label: label(spec.table.names[col]), stroke: () => this.color(col), width: 1.4 + 0.4 * (n - 1 - k), dash: spec.dash?.[col - 1], show: false,
      scale: spec.right?.[col - 1] ? 'y2' : 'y',
    }));
    this.shown = series.map((_, i) => i === 0);
    const axis = { stroke: () => axisColors().text, grid: { stroke: () => axisColors().grid, width: 1 }, ticks: { stroke: () => axisColors().grid } };
    const charW = 6.6; // px per tick-label character at the axis font
    const yAxis = (scale: string, unit: string, side: number): uPlot.Axis => ({
      ...axis, scale, label: label(unit), side, values: (_u, splits) => tickLabels(splits),
      ...(side === 1 ? {
        grid: { show: false },
        splits: (u: uPlot) => logSplits(u.scales[scale].min ?? 1e-6, u.scales[scale].max ?? 1),
        values: (_u: uPlot, splits: number[]) => splits.map((v) => (v == null ? "" : v.toExponential(0))),
      } : {}),
      // wide enough for the longest tick label (long when values differ in the 6th digit)
      size: (_u, values) => 28 + charW * Math.max(4, ...(values ?? []).map((v) => String(v).length)),
    });
    const two = !!spec.right?.some(Boolean);
    const range = (band: 'full' | 'upper' | 'lower') => (_u: uPlot, dmin: number, dmax: number) => yRange(dmin, dmax, band);
    this.u = new uPlot({
      title: label(spec.title), width: Math.max(200, host.clientWidth - 8), height: two ? 200 : 170, series,
      scales: {
        x: { time: false }, y: { range: range(two ? 'upper' : 'full') },
        ...(two ? { y2: { distr: 3, log: 10, range: (_u: uPlot, dmin: number, dmax: number) => logRange(dmin, dmax) } } : {}),
      }, legend: { show: false }, // the readout below names and colours every series
      axes: [{ ...axis }, yAxis('y', spec.units, 3), ...(two ? [yAxis('y2', spec.units2 ?? spec.units, 1)] : [])],
    }, [[]] as unknown as uPlot.AlignedData, box);
    this.readout = document.createElement('div');
    this.readout.className = 'readout';
    box.appendChild(this.readout);
    new ResizeObserver(() => this.u.setSize({ width: Math.max(200, host.clientWidth - 8), height: two ? 200 : 170 })).observe(host);
  }

  private color(i: number): string { return themedColor(this.spec.colors[(i - 1) % this.spec.colors.length]); }

  /// What each series looks like now (tests read the colours and plot area to find the lines).
  views(): SeriesView[] {
    return this.spec.table.names.slice(1).map((label, k) => {
      const c = this.spec.table.cols[k + 1];
      let finite = 0, zero = true;
      for (const v of c) if (Number.isFinite(v)) { finite++; if (v !== 0) zero = false; }
      return { label, color: this.color(k + 1), dashed: !!this.spec.dash?.[k], drawn: this.shown[1 + this.order.indexOf(k + 1)], finite, zero: finite > 0 && zero, log: !!this.spec.right?.[k] };
    });
  }

  /// The plot area in canvas pixels and the canvas itself.
  get canvas(): HTMLCanvasElement { return this.u.ctx.canvas; }
  get area(): { left: number; top: number; width: number; height: number } { return this.u.bbox; }

  /// Draw again with the current theme's colours.
  repaint(): void { this.u.redraw(false, true); }

  redraw(): void {
    const views = this.views();
    this.order.forEach((col, k) => {
      const v = views[col - 1];
      const show = v.finite > 0 && !(this.spec.hideZero && v.zero);
      if (show !== this.shown[k + 1]) { this.shown[k + 1] = show; this.u.setSeries(k + 1, { show }, false); }
    });
    const cols = this.spec.table.cols;
    this.u.setData([cols[0], ...this.order.map((col) => gapped(cols[col]))] as unknown as uPlot.AlignedData);
    this.renderReadout(views);
  }

  /// Under the plot: each series' newest value and its range so far, in the series' colour.
  private renderReadout(views: SeriesView[]): void {
    const parts: string[] = [];
    views.forEach((v, k) => {
      const c = this.spec.table.cols[k + 1];
      let text: string;
      if (v.finite === 0) text = t('readout.none');
      else if (v.zero) text = t('readout.zero');
      else {
        let lo = Infinity, hi = -Infinity, last = NaN;
        for (const x of c) if (Number.isFinite(x)) { lo = Math.min(lo, x); hi = Math.max(hi, x); last = x; }
        // as many digits as it takes to tell min from max (a quantity conserved to 1e-6)
        let p = 5;
        while (p < 12 && lo !== hi && fmtNum(lo, p) === fmtNum(hi, p)) p++;
        text = localDecimal(lo === hi ? fmtNum(last, p) : t('readout.range', { last: fmtNum(last, p), lo: fmtNum(lo, p), hi: fmtNum(hi, p) }));
      }
      parts.push(`<span class="ro${v.finite ? '' : ' off'}"><i style="background:${v.color}"></i>${label(v.label)}: ${text}</span>`);
    });
    const html = parts.join(' ');
    if (this.readout.innerHTML !== html) this.readout.innerHTML = html;
  }

  get readoutText(): string { return this.readout.textContent ?? ''; }

  /// Title, axis labels and series names again, in the page's language.
  relabel(): void {
    const title = this.u.root.querySelector('.u-title');
    if (title) title.textContent = label(this.spec.title);
    this.u.series.forEach((s, i) => { s.label = i === 0 ? label('t [s]') : label(this.spec.table.names[this.order[i - 1]]); });
    this.u.axes.forEach((a, i) => { if (i === 1) a.label = label(this.spec.units); else if (i === 2) a.label = label(this.spec.units2 ?? this.spec.units); });
    this.u.redraw(false, true);
    this.renderReadout(this.views());
  }

  destroy(): void { this.u.root.parentElement?.remove(); this.u.destroy(); }
}

/// The rigid-theory values for a top (from the lesson's expected.json): tilt range and mean precession.
export interface TopTheory { tiltMinDeg: number; tiltMaxDeg: number; precessionRate: number }

export class Plots {
  readonly energy = new SeriesTable(['t', 'kinetic', 'spring', 'gravity', 'contact', 'dissipated W', 'E + W']);
  readonly drift = new SeriesTable(['t', 'E + W - E0', 'E + W - E0 (compare)']);
  readonly lz = new SeriesTable(['t', 'L_z', 'L_z (compare)']);
  readonly vibration = new SeriesTable(['t', 'spring vibrations', 'spring vibrations (compare)']);
  readonly top = new SeriesTable(['t', 'tilt [deg]', 'rigid tilt min', 'rigid tilt max']);
  readonly precession = new SeriesTable(['t', 'precession [rad]', 'rigid mean precession']);
  private plots: Plot[] = [];
  private topPlots: Plot[] = [];
  private theory: TopTheory | null = null;
  private phi0 = NaN;
  private t0 = NaN;

  constructor(private host: HTMLElement) {
    this.plots.push(new Plot(host, { title: 'Energy', table: this.energy, units: 'J', colors: PALETTE.slice(1).concat(PALETTE[0]), hideZero: true,
      right: [false, true, false, true, true, false], units2: 'J (log): spring, contact, W' }));
    this.plots.push(new Plot(host, { title: 'Energy drift E + W - E0', table: this.drift, units: 'J', colors: ['#4fa3ff', '#ff7a45'], dash: [undefined, [6, 4]] }));
    this.plots.push(new Plot(host, { title: 'Angular momentum L_z', table: this.lz, units: 'kg m²/s', colors: ['#a8e05f', '#ff7a45'], dash: [undefined, [6, 4]] }));
    this.plots.push(new Plot(host, { title: 'Energy in the spring vibrations', table: this.vibration, units: 'J', colors: ['#ff4f7a', '#ff7a45'], dash: [undefined, [6, 4]] }));
  }

  /// Show (theory != undefined) or hide the top plots.
  setTop(isTop: boolean, theory: TopTheory | null): void {
    this.theory = theory;
    for (const p of this.topPlots) p.destroy();
    this.topPlots = [];
    if (!isTop) return;
    this.topPlots.push(new Plot(this.host, { title: 'Tilt of the axis', table: this.top, units: 'deg', colors: ['#ffd23f', '#ff4fd8', '#e6e6e6'], dash: [undefined, [4, 4], [4, 4]] }));
    this.topPlots.push(new Plot(this.host, { title: 'Precession angle', table: this.precession, units: 'rad', colors: ['#45d6c6', '#e6e6e6'], dash: [undefined, [4, 4]] }));
  }

  clear(): void {
    for (const t of this.tables()) t.clear();
    this.phi0 = this.t0 = NaN;
  }

  tables(): SeriesTable[] { return [this.energy, this.drift, this.lz, this.vibration, this.top, this.precession]; }

  /// Append one sample. `cmp` holds the compared integrator's drift and L_z (or NaN); `vib` the
  /// vibration energy of this session and of the compared one.
  add(t: number, e: number[], drift: number, lz: number, cmp: [number, number], top: { tilt: number; precession: number } | null,
    vib: [number, number] = [NaN, NaN]): void {
    this.energy.push([t, ...e]);
    this.vibration.push([t, vib[0], vib[1]]);
    this.drift.push([t, drift, cmp[0]]);
    this.lz.push([t, lz, cmp[1]]);
    if (top) {
      if (Number.isNaN(this.phi0)) { this.phi0 = top.precession; this.t0 = t; }
      const th = this.theory;
      this.top.push([t, (top.tilt * 180) / Math.PI, th ? th.tiltMinDeg : NaN, th ? th.tiltMaxDeg : NaN]);
      // rigid theory: phi(t) = phi(t0) + mean rate * (t - t0)
      this.precession.push([t, top.precession, th ? this.phi0 + th.precessionRate * (t - this.t0) : NaN]);
    }
  }

  redraw(): void { for (const p of this.all()) p.redraw(); }

  /// After a theme change: every plot redrawn in the theme's colours.
  repaint(): void { for (const p of this.all()) { p.redraw(); p.repaint(); } }
  /// After a change of language.
  relabel(): void { for (const p of this.all()) p.relabel(); }

  /// The plots on the page, in page order (tests read their canvases and series colours).
  all(): Plot[] { return [...this.plots, ...this.topPlots]; }

  /// Rows with data in the energy table (tests read it).
  count(): number { return this.energy.length; }

  toCsv(): string {
    const lines: string[] = [];
    for (const t of this.tables()) {
      if (!t.length) continue;
      lines.push(t.names.map((n) => `"${n}"`).join(','));
      for (let r = 0; r < t.length; r++) lines.push(t.cols.map((c) => String(c[r])).join(','));
      lines.push('');
    }
    return lines.join('\n');
  }

  toJson(): string {
    const out: Record<string, Record<string, number[]>> = {};
    for (const t of this.tables()) {
      if (!t.length) continue;
      const o: Record<string, number[]> = {};
      t.names.forEach((n, i) => { o[n] = t.cols[i].map((v) => (Number.isFinite(v) ? v : (null as unknown as number))); });
      out[t.names[1]] = o;
    }
    return JSON.stringify(out);
  }
}
