// The speed-vs-accuracy panel: runs the sweep worker and draws error against cost (log-log), one
// line per integrator, and the accuracy dial's choice (a scene loaded with integrator "auto") as
// its own marker: its predicted error against its cost over the sweep's duration.
import type { SweepMessage, SweepPoint, SweepRequest } from './sweep_worker';
import type { AdvisorEvent } from './protocol';
import { t } from './i18n';

/// The dial's marker colour (not one of the palette's).
export const AUTO_COLOUR = '#ff5ce1';
type AutoReport = NonNullable<AdvisorEvent['auto']>;

/// Line colours, by the integrator's position in the sweep's request (the order of hello).
const PALETTE = ['#a8e05f', '#4fa3ff', '#ffd23f', '#ff4f7a', '#c08cff', '#4fe0d0', '#ff9f43', '#dddddd'];

export class SweepPanel {
  points: SweepPoint[] = [];
  private integrators: string[] = [];
  private worker: Worker | null = null;
  running = false;
  /// The dial's choice shown on the plot (null: the scene's integrator is not "auto").
  auto: AutoReport | null = null;
  /// Simulated seconds of every sweep run (the worker's T): the dial's cost is its evaluations per second times this.
  duration = 0.2;
  /// The plot's scales as last drawn: log10 ranges and the canvas margins.
  private scale: { x0: number; x1: number; y0: number; y1: number; L: number; B: number; R: number; T: number } | null = null;

  constructor(private canvas: HTMLCanvasElement, private progress: HTMLProgressElement, private onError: (m: string) => void) {
    this.draw();
  }

  run(scene: string, integrators: string[], duration = 0.2, levels = 4): Promise<void> {
    this.worker?.terminate();
    this.worker = new Worker(new URL('./sweep_worker.ts', import.meta.url), { type: 'module' });
    this.points = [];
    this.integrators = integrators;
    this.duration = duration;
    this.running = true;
    this.progress.value = 0;
    this.draw();
    return new Promise((resolve) => {
      this.worker!.onmessage = (e: MessageEvent<SweepMessage>) => {
        const m = e.data;
        if (m.type === 'start') { this.duration = m.duration; this.draw(); }
        else if (m.type === 'progress') { this.progress.max = m.total; this.progress.value = m.done; }
        else if (m.type === 'point') { this.points.push(m.point); this.draw(); }
        else { this.running = false; if (m.type === 'error') this.onError(t('sweep.error', { message: m.message })); this.worker?.terminate(); resolve(); }
      };
      this.worker!.postMessage({ scene, integrators, levels, duration } satisfies SweepRequest);
    });
  }

  /// Draw again in the page's language.
  relabel(): void { this.draw(); }

  /// The dial's choice (the advisor's `auto` report), or null when the scene runs a named integrator.
  setAuto(a: AutoReport | null): void { this.auto = a; this.draw(); }

  /// The dial's point in the plot's units: force evaluations over the sweep's duration and the
  /// predicted position error [m]; error null when its measure is an observable's relative error
  /// (another quantity than this plot's y: only its cost is marked, as a vertical line).
  autoPoint(): { evals: number; error: number | null } | null {
    const a = this.auto;
    if (!a || !(a.evals_per_second > 0)) return null;
    const position = (a.measure ?? 'position') === 'position';
    return { evals: a.evals_per_second * this.duration, error: position && a.predicted_error > 0 && Number.isFinite(a.predicted_error) ? a.predicted_error : null };
  }

  /// Canvas pixel of (evals, error) through the scales last drawn; null before a plot is drawn.
  toPixel(evals: number, error: number): [number, number] | null {
    const s = this.scale;
    if (!s) return null;
    const W = this.canvas.width, H = this.canvas.height;
    return [s.L + ((Math.log10(evals) - s.x0) / Math.max(1, s.x1 - s.x0)) * (W - s.L - s.R),
      H - s.B - ((Math.log10(error) - s.y0) / Math.max(1, s.y1 - s.y0)) * (H - s.B - s.T)];
  }

  private draw(): void {
    const c = this.canvas, g = c.getContext('2d')!;
    const W = c.width, H = c.height, L = 46, B = 30, R = 8, T = 8;
    g.fillStyle = '#0e131b'; g.fillRect(0, 0, W, H);
    g.fillStyle = '#8b95a7'; g.font = '11px system-ui';
    g.fillText(t('sweep.xLabel'), L + 40, H - 4);
    g.save(); g.translate(11, H / 2 + 40); g.rotate(-Math.PI / 2); g.fillText(t('sweep.yLabel'), 0, 0); g.restore();
    const pts = this.points.filter((p) => p.error > 0 && Number.isFinite(p.error));
    this.scale = null;
    if (!pts.length) { g.fillText(t(this.running ? 'sweep.running' : 'sweep.press'), L + 30, H / 2); return; }
    const ap = this.autoPoint();
    const lx = pts.map((p) => Math.log10(p.evals)), ly = pts.map((p) => Math.log10(p.error));
    // the marker with a margin of 0.15 decades, so the diamond stays clear of the axes
    if (ap) { const x = Math.log10(ap.evals); lx.push(x - 0.15, x + 0.15); if (ap.error !== null) { const y = Math.log10(ap.error); ly.push(y - 0.15, y + 0.15); } }
    const x0 = Math.floor(Math.min(...lx)), x1 = Math.ceil(Math.max(...lx)), y0 = Math.floor(Math.min(...ly)), y1 = Math.ceil(Math.max(...ly));
    const X = (v: number) => L + ((v - x0) / Math.max(1, x1 - x0)) * (W - L - R);
    const Y = (v: number) => H - B - ((v - y0) / Math.max(1, y1 - y0)) * (H - B - T);
    this.scale = { x0, x1, y0, y1, L, B, R, T };
    g.strokeStyle = '#2a3140';
    for (let e = x0; e <= x1; e++) { g.beginPath(); g.moveTo(X(e), T); g.lineTo(X(e), H - B); g.stroke(); g.fillText(`1e${e}`, X(e) - 10, H - B + 12); }
    for (let e = y0; e <= y1; e++) { g.beginPath(); g.moveTo(L, Y(e)); g.lineTo(W - R, Y(e)); g.stroke(); g.fillText(`1e${e}`, 4, Y(e) + 4); }
    const names = [...new Set(pts.map((p) => p.integrator))];
    names.forEach((name, row) => {
      const ps = pts.filter((p) => p.integrator === name).sort((a, b) => a.evals - b.evals);
      g.strokeStyle = g.fillStyle = PALETTE[this.integrators.indexOf(name) % PALETTE.length] ?? '#ddd';
      g.beginPath();
      ps.forEach((p, i) => { const x = X(Math.log10(p.evals)), y = Y(Math.log10(p.error)); if (i) g.lineTo(x, y); else g.moveTo(x, y); });
      g.stroke();
      for (const p of ps) { g.beginPath(); g.arc(X(Math.log10(p.evals)), Y(Math.log10(p.error)), 2.5, 0, 7); g.fill(); }
      g.fillText(name, W - R - 100, T + 12 + 13 * row);
    });
    if (ap) {
      // The dial's choice: a diamond at its predicted error and cost, or (observable measure) a
      // dashed vertical line at its cost; its legend entry below the integrators'.
      const x = Math.round(X(Math.log10(ap.evals)));  // whole pixels: the 2 px line covers two columns fully
      g.strokeStyle = g.fillStyle = AUTO_COLOUR;
      if (ap.error !== null) {
        const y = Y(Math.log10(ap.error));
        g.beginPath(); g.moveTo(x, y - 6); g.lineTo(x + 6, y); g.lineTo(x, y + 6); g.lineTo(x - 6, y); g.closePath(); g.fill();
      } else {
        g.save(); g.setLineDash([4, 3]); g.lineWidth = 2; g.beginPath(); g.moveTo(x, T); g.lineTo(x, H - B); g.stroke(); g.restore();
      }
      const a = this.auto!;
      const step = a.tol !== undefined ? t('auto.tol', { tol: a.tol }) : t('auto.dt', { dt: a.dt ?? Number(a.params?.dt) });
      const label = t(ap.error !== null ? 'sweep.auto' : 'sweep.autoObservable', { integrator: String(a.params?.integrator ?? ''), step });
      g.fillText(label, Math.max(L + 4, W - R - Math.max(100, g.measureText(label).width)), T + 12 + 13 * names.length);
    }
  }
}
