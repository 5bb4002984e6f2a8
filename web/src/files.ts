// Files: open a scene file (the "Open scene" file input, or a file dropped on the page) into the
// session, download the current scene as JSON (the core's `get_scene`: the edited scene in the
// scene format, so it reopens to the same state hash), and the plots as one wide CSV table: one
// row per time, one column per series, units in the header.
import type { Plots } from './plots';
import type { PlotBuilder } from './plot_builder';
import { download } from './share';
import { t } from './i18n';

/// Units of the built-in plots' series, by their column name in plots.ts.
const UNITS: Record<string, string> = {
  kinetic: 'J', spring: 'J', gravity: 'J', contact: 'J', 'dissipated W': 'J', 'E + W': 'J',
  'E + W - E0': 'J', 'E + W - E0 (compare)': 'J', L_z: 'kg m^2/s', 'L_z (compare)': 'kg m^2/s',
  'spring vibrations': 'J', 'spring vibrations (compare)': 'J',
  'tilt [deg]': 'deg', 'rigid tilt min': 'deg', 'rigid tilt max': 'deg',
  'precession [rad]': 'rad', 'rigid mean precession': 'rad',
};

const csvCell = (s: string) => `"${s.replace(/"/g, '""')}"`;

/// Every series of the page's plots (built-in and the builder's time plots) as one table: the
/// union of their sample times, one column per series ("" where a series has no sample at a time).
export function wideCsv(plots: Plots, builder: PlotBuilder | null): string {
  const columns: { name: string; unit: string; at: Map<number, number> }[] = [];
  for (const t of plots.tables()) {
    if (!t.length) continue;
    t.names.slice(1).forEach((n, k) => {
      const at = new Map<number, number>();
      t.cols[0].forEach((time, r) => at.set(time, t.cols[k + 1][r]));
      const name = n.replace(/ \[[^\]]*\]$/, '');
      columns.push({ name, unit: UNITS[n] ?? '-', at });
    });
  }
  for (const p of builder?.plots ?? []) {
    if (p.phase) continue;  // its x is not the time
    p.allSeries().forEach((s, k) => {
      const at = new Map<number, number>();
      p.xs.forEach((time, r) => at.set(time, p.cols[k][r]));
      columns.push({ name: s.name, unit: s.unit, at });
    });
  }
  const times = [...new Set(columns.flatMap((c) => [...c.at.keys()]))].sort((a, b) => a - b);
  const seen = new Map<string, number>();
  const header = ['t [s]', ...columns.map((c) => {
    const n = (seen.get(c.name) ?? 0) + 1;
    seen.set(c.name, n);
    return `${c.name}${n > 1 ? ` (${n})` : ''} [${c.unit}]`;
  })];
  const lines = [header.map(csvCell).join(',')];
  for (const t of times) {
    lines.push([String(t), ...columns.map((c) => {
      const v = c.at.get(t);
      return v === undefined || !Number.isFinite(v) ? '' : String(v);
    })].join(','));
  }
  return `${lines.join('\n')}\n`;
}

export interface FileHooks {
  /// Load this scene (JSON text) into the session; the core's errors name the file's fields.
  open(text: string, fileName: string): void;
  /// The current scene, from the core.
  scene(): Promise<Record<string, unknown>>;
  name(): string;
  toast(text: string): void;
}

/// The "Open scene" input and "Download scene" button (added to `host`), and dropping a file on the page.
export function wireFiles(host: HTMLElement, hooks: FileHooks): void {
  const span = document.createElement('span');
  span.className = 'group';
  span.innerHTML = `<label class="file-open" title="${t('files.open.title')}">${t('files.open')} <input id="open-scene" type="file" accept=".json,application/json"></label>
    <button id="download-scene" title="${t('files.download.title')}">${t('files.download')}</button>`;
  host.appendChild(span);
  const input = span.querySelector<HTMLInputElement>('#open-scene')!;
  const read = async (file: File) => {
    if (file.size > 64 * 1024 * 1024) { hooks.toast(t('files.tooLarge', { name: file.name, size: file.size })); return; }
    hooks.open(await file.text(), file.name);
  };
  input.onchange = () => { const f = input.files?.[0]; if (f) void read(f); input.value = ''; };
  span.querySelector<HTMLButtonElement>('#download-scene')!.onclick = async () => {
    try { download(`${hooks.name()}.json`, `${JSON.stringify(await hooks.scene(), null, 2)}\n`, 'application/json'); }
    catch (e) { hooks.toast(String(e)); }
  };
  document.addEventListener('dragover', (e) => { if (e.dataTransfer?.types.includes('Files')) e.preventDefault(); });
  document.addEventListener('drop', (e) => {
    const f = e.dataTransfer?.files?.[0];
    if (!f) return;
    e.preventDefault();
    void read(f);
  });
}
