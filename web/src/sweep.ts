// The speed-vs-accuracy panel: runs the sweep worker and draws error against cost (log-log), one
// line per integrator.
import type { SweepMessage, SweepPoint, SweepRequest } from './sweep_worker';
import { t } from './i18n';

/// Line colours, by the integrator's position in the sweep's request (the order of hello).
const PALETTE = ['#a8e05f', '#4fa3ff', '#ffd23f', '#ff4f7a', '#c08cff', '#4fe0d0', '#ff9f43', '#dddddd'];

export class SweepPanel {
  points: SweepPoint[] = [];
  private integrators: string[] = [];
  private worker: Worker | null = null;
  running = false;

  constructor(private canvas: HTMLCanvasElement, private progress: HTMLProgressElement, private onError: (m: string) => void) {
    this.draw();
  }

  run(scene: string, integrators: string[], duration = 0.2, levels = 4): Promise<void> {
    this.worker?.terminate();
    this.worker = new Worker(new URL('./sweep_worker.ts', import.meta.url), { type: 'module' });
    this.points = [];
    this.integrators = integrators;
    this.running = true;
    this.progress.value = 0;
    this.draw();
    return new Promise((resolve) => {
      this.worker!.onmessage = (e: MessageEvent<SweepMessage>) => {
        const m = e.data;
        if (m.type === 'progress') { this.progress.max = m.total; this.progress.value = m.done; }
        else if (m.type === 'point') { this.points.push(m.point); this.draw(); }
        else { this.running = false; if (m.type === 'error') this.onError(t('sweep.error', { message: m.message })); this.worker?.terminate(); resolve(); }
      };
      this.worker!.postMessage({ scene, integrators, levels, duration } satisfies SweepRequest);
    });
  }

  /// Draw again in the page's language.
  relabel(): void { this.draw(); }

  private draw(): void {
    const c = this.canvas, g = c.getContext('2d')!;
    const W = c.width, H = c.height, L = 46, B = 30, R = 8, T = 8;
    g.fillStyle = '#0e131b'; g.fillRect(0, 0, W, H);
    g.fillStyle = '#8b95a7'; g.font = '11px system-ui';
    g.fillText(t('sweep.xLabel'), L + 40, H - 4);
    g.save(); g.translate(11, H / 2 + 40); g.rotate(-Math.PI / 2); g.fillText(t('sweep.yLabel'), 0, 0); g.restore();
    const pts = this.points.filter((p) => p.error > 0 && Number.isFinite(p.error));
    if (!pts.length) { g.fillText(t(this.running ? 'sweep.running' : 'sweep.press'), L + 30, H / 2); return; }
    const lx = pts.map((p) => Math.log10(p.evals)), ly = pts.map((p) => Math.log10(p.error));
    const x0 = Math.floor(Math.min(...lx)), x1 = Math.ceil(Math.max(...lx)), y0 = Math.floor(Math.min(...ly)), y1 = Math.ceil(Math.max(...ly));
    const X = (v: number) => L + ((v - x0) / Math.max(1, x1 - x0)) * (W - L - R);
    const Y = (v: number) => H - B - ((v - y0) / Math.max(1, y1 - y0)) * (H - B - T);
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
  }
}
