// Time-series plots (uPlot): energies, energy drift E + W - E0 (and the compared integrator's),
// L_z, and for tops the tilt and precession angle with rigid-theory reference lines.
// The series are kept here so they can be exported as CSV / JSON.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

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

interface PlotSpec { title: string; table: SeriesTable; units: string; colors: string[]; dash?: (number[] | undefined)[] }

const PALETTE = ['#e6e6e6', '#4fa3ff', '#ff7a45', '#a8e05f', '#c78bff', '#ffd23f', '#45d6c6', '#ff4f7a'];

class Plot {
  private u: uPlot;
  constructor(host: HTMLElement, readonly spec: PlotSpec) {
    const box = document.createElement('div');
    box.className = 'plot';
    box.dataset.plot = spec.title;
    host.appendChild(box);
    const series: uPlot.Series[] = [{ label: 't [s]' }];
    spec.table.names.slice(1).forEach((n, i) => series.push({
      label: n, stroke: spec.colors[i % spec.colors.length], width: 1.4, dash: spec.dash?.[i], points: { show: false },
    }));
    const axis = { stroke: '#aab', grid: { stroke: '#2a3140', width: 1 }, ticks: { stroke: '#2a3140' } };
    this.u = new uPlot({
      title: spec.title, width: Math.max(200, host.clientWidth - 8), height: 170, series,
      scales: { x: { time: false } }, legend: { live: false },
      axes: [{ ...axis }, { ...axis, label: spec.units, size: 60 }],
    }, [[]] as unknown as uPlot.AlignedData, box);
    new ResizeObserver(() => this.u.setSize({ width: Math.max(200, host.clientWidth - 8), height: 170 })).observe(host);
  }
  redraw(): void { this.u.setData(this.spec.table.cols as unknown as uPlot.AlignedData); }
  destroy(): void { this.u.root.parentElement?.remove(); this.u.destroy(); }
}

/// The rigid-theory values for a top (from the lesson's expected.json): tilt range and mean precession.
export interface TopTheory { tiltMinDeg: number; tiltMaxDeg: number; precessionRate: number }

export class Plots {
  readonly energy = new SeriesTable(['t', 'kinetic', 'spring', 'gravity', 'contact', 'dissipated W', 'E + W']);
  readonly drift = new SeriesTable(['t', 'E + W - E0', 'E + W - E0 (compare)']);
  readonly lz = new SeriesTable(['t', 'L_z', 'L_z (compare)']);
  readonly top = new SeriesTable(['t', 'tilt [deg]', 'rigid tilt min', 'rigid tilt max']);
  readonly precession = new SeriesTable(['t', 'precession [rad]', 'rigid mean precession']);
  private plots: Plot[] = [];
  private topPlots: Plot[] = [];
  private theory: TopTheory | null = null;
  private phi0 = NaN;
  private t0 = NaN;

  constructor(private host: HTMLElement) {
    this.plots.push(new Plot(host, { title: 'Energy', table: this.energy, units: 'J', colors: PALETTE.slice(1).concat(PALETTE[0]) }));
    this.plots.push(new Plot(host, { title: 'Energy drift E + W - E0', table: this.drift, units: 'J', colors: ['#4fa3ff', '#ff7a45'], dash: [undefined, [6, 4]] }));
    this.plots.push(new Plot(host, { title: 'Angular momentum L_z', table: this.lz, units: 'kg m²/s', colors: ['#a8e05f', '#ff7a45'], dash: [undefined, [6, 4]] }));
  }

  /// Show (theory != undefined) or hide the top plots.
  setTop(isTop: boolean, theory: TopTheory | null): void {
    this.theory = theory;
    for (const p of this.topPlots) p.destroy();
    this.topPlots = [];
    if (!isTop) return;
    this.topPlots.push(new Plot(this.host, { title: 'Tilt of the axis', table: this.top, units: 'deg', colors: ['#ffd23f', '#888', '#888'], dash: [undefined, [4, 4], [4, 4]] }));
    this.topPlots.push(new Plot(this.host, { title: 'Precession angle', table: this.precession, units: 'rad', colors: ['#45d6c6', '#888'], dash: [undefined, [4, 4]] }));
  }

  clear(): void {
    for (const t of this.tables()) t.clear();
    this.phi0 = this.t0 = NaN;
  }

  tables(): SeriesTable[] { return [this.energy, this.drift, this.lz, this.top, this.precession]; }

  /// Append one sample. `cmp` holds the compared integrator's drift and L_z (or NaN).
  add(t: number, e: number[], drift: number, lz: number, cmp: [number, number], top: { tilt: number; precession: number } | null): void {
    this.energy.push([t, ...e]);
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

  redraw(): void { for (const p of [...this.plots, ...this.topPlots]) p.redraw(); }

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
