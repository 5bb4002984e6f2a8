// Accessibility layer of the page: a live region for status changes (playing, paused, stability
// warnings, blow-up, the teacher's edits), a calm text description of the simulation from the
// core's named frame diagnostics, a keyboard model list (every particle and spring), the keyboard
// help overlay (?), names and roles for the plots, the view and the scrolling panels, the theme
// toggle, the strain legend and scale, prefers-reduced-motion, and the embed layout (?embed=1).
// It reads the session through the page's handles and sends nothing to the simulation itself,
// except through the page's own controls (the model list opens the inspector).
import type { SimClient } from './app';
import type { Inspector } from './inspector';
import type { Plots } from './plots';
import type { Frame, Status } from './protocol';
import type { View3D } from './view3d';
import { fmtNumber, onLocaleChange } from './i18n';
import { advisorText } from './i18n_page';
import { lessonFiles, lessonTitle } from './lessons';
import { ta, type A11yKey } from './i18n/a11y';
import { cssOf, strainRgb, strainScale } from './strain_palette';
import { currentTheme, initTheme, onThemeChange, setTheme } from './theme';

export interface A11yHost {
  client(): SimClient | undefined;
  view: View3D;
  inspector: Inspector;
  plots: Plots;
}

const $ = <T extends HTMLElement = HTMLElement>(id: string) => document.getElementById(id) as T;
const el = <K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string): HTMLElementTagNameMap[K] => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
};

export const reducedMotion = (): boolean => !!window.matchMedia?.('(prefers-reduced-motion: reduce)').matches;
export const embedMode = (search = location.search): boolean => new URLSearchParams(search).get('embed') === '1';

/// Whether a page shortcut must not fire for this key event: typing in a field, a menu, a dialog
/// open, Space or Enter on a control that they activate, or a modifier combination of the browser.
export function shortcutBlocked(e: KeyboardEvent): boolean {
  const t = e.target as HTMLElement | null;
  if (t && (t.isContentEditable || ['INPUT', 'SELECT', 'TEXTAREA'].includes(t.tagName))) return true;
  if (document.querySelector('dialog[open]')) return true;
  if ((e.key === ' ' || e.key === 'Enter') && t && t.closest('button, a[href], summary, [role=button], [role=link], [role=tab], [role=menuitem]')) return true;
  if (e.altKey) return true;
  if ((e.ctrlKey || e.metaKey) && e.key !== 'z' && e.key !== 'y') return true;
  return false;
}

// ---- live region ----
let live: HTMLElement;
let queued: string[] = [];
let flushTimer = 0;
const spoken: string[] = [];  // every announcement, newest last (tests and the help overlay read it)

/// Say `text` through the polite live region. Messages within 150 ms are read as one; the region
/// is emptied first so a repeated message is read again.
export function announce(text: string): void {
  if (!text || !live) return;
  queued.push(text);
  clearTimeout(flushTimer);
  flushTimer = window.setTimeout(() => {
    const msg = queued.join(' ');
    queued = [];
    spoken.push(msg);
    if (spoken.length > 50) spoken.shift();
    live.textContent = '';
    window.setTimeout(() => { live.textContent = msg; }, 30);
  }, 150);
}

// ---- description of the simulation ----
interface Sample { t: number; tilt: number; prec: number; com: [number, number, number]; total: number; ref: number; }
const WINDOW_S = 6;      // simulated seconds of history the description looks at

/// Times at which `x` crosses the middle of its range (linear interpolation), for a period estimate
/// (the midrange, unlike the mean, is the centre of a swing however many periods the window holds).
function midCrossings(ts: number[], xs: number[]): number[] {
  const mean = (Math.max(...xs) + Math.min(...xs)) / 2, out: number[] = [];
  for (let i = 1; i < xs.length; i++) {
    const a = xs[i - 1] - mean, b = xs[i] - mean;
    if ((a < 0 && b >= 0) || (a > 0 && b <= 0)) out.push(ts[i - 1] + (ts[i] - ts[i - 1]) * (a / (a - b)));
  }
  return out;
}

/// Times of the local maxima of `x` (strict, over one neighbour each side; parabolic refinement).
function maxima(ts: number[], xs: number[]): number[] {
  const out: number[] = [];
  for (let i = 1; i + 1 < xs.length; i++) {
    if (xs[i] > xs[i - 1] && xs[i] >= xs[i + 1]) {
      const d = xs[i - 1] - 2 * xs[i] + xs[i + 1], off = d !== 0 ? 0.5 * (xs[i - 1] - xs[i + 1]) / d : 0;
      out.push(ts[i] + off * (ts[i + 1] - ts[i - 1]) / 2);
    }
  }
  return out;
}

/// What the description reads from the history: the top's lean, precession period and direction,
/// nutation frequency; else a swing period and amplitude; always the energy drift.
export function describe(hist: Sample[], status: Status, f: Frame | null, totalMass: number, springIds: string[]): string {
  if (!f) return ta('desc.none');
  const parts: string[] = [];
  const st = status === 'playing' ? 'desc.state.playing' : status === 'paused' ? 'desc.state.paused' : 'desc.state.other';
  parts.push(ta(st as A11yKey, { t: f.t, status }));
  const ts = hist.map((s) => s.t), span = ts.length > 1 ? ts[ts.length - 1] - ts[0] : 0;
  const isTop = Number.isFinite(f.named.tilt);
  if (isTop) {
    const tilts = hist.map((s) => (s.tilt * 180) / Math.PI).filter(Number.isFinite);
    const lean = tilts.length ? tilts.reduce((a, b) => a + b, 0) / tilts.length : (f.named.tilt * 180) / Math.PI;
    let s = ta('desc.top.lean', { tilt: lean });
    if (span >= 1.5) {
      // least-squares slope of the unwrapped precession angle
      const n = hist.length, mt = ts.reduce((a, b) => a + b, 0) / n, mp = hist.reduce((a, h) => a + h.prec, 0) / n;
      let num = 0, den = 0;
      for (const h of hist) { num += (h.t - mt) * (h.prec - mp); den += (h.t - mt) ** 2; }
      const rate = den > 0 ? num / den : 0;
      if (Math.abs(rate) > 1e-3) s += ta('desc.top.circle', { period: (2 * Math.PI) / Math.abs(rate), dir: ta(rate > 0 ? 'desc.top.ccw' : 'desc.top.cw') });
      const mx = maxima(ts, hist.map((h) => h.tilt));
      if (mx.length >= 3) s += ta('desc.top.bob', { f: (mx.length - 1) / (mx[mx.length - 1] - mx[0]) });
    }
    parts.push(s + ta('desc.end'));
  } else if (span >= 1) {
    // the centre of mass' coordinate that moves most: a swing when it crosses its midrange regularly
    let best = -1, range = 0;
    for (let k = 0; k < 3; k++) {
      const xs = hist.map((h) => h.com[k]), r = Math.max(...xs) - Math.min(...xs);
      if (r > range) { range = r; best = k; }
    }
    const xs = best >= 0 ? hist.map((h) => h.com[best]) : [];
    const cr = best >= 0 ? midCrossings(ts, xs) : [];
    if (cr.length >= 3 && range > 1e-6) parts.push(ta('desc.swing', { period: (2 * (cr[cr.length - 1] - cr[0])) / (cr.length - 1), amp: range / 2 }));
  }
  const v = totalMass > 0 ? Math.hypot(f.named.px, f.named.py, f.named.pz) / totalMass : 0;
  if (!isTop) parts.push(v < 1e-9 ? ta('desc.still') : ta('desc.moving', { v, h: f.named.comz }));
  if (Number.isFinite(f.named.drift)) parts.push(ta('desc.energy', { drift: f.named.drift }));
  if (strainScale.maxIndex >= 0 && strainScale.maxAbs > 0 && springIds[strainScale.maxIndex] !== undefined) {
    parts.push(ta('desc.strain', { kind: ta(strainScale.maxSign > 0 ? 'desc.strain.tension' : 'desc.strain.compression'), id: springIds[strainScale.maxIndex], s: strainScale.maxAbs * strainScale.maxSign }));
  }
  return parts.join(' ');
}

// ---- the layer ----
export function attachA11y(host: A11yHost): { announce: typeof announce; spoken: string[]; describeNow: () => string; strainRgb: typeof strainRgb; strainScale: typeof strainScale } {
  const embed = embedMode();
  if (embed) document.documentElement.classList.add('embed');
  initTheme();
  host.view.setTheme(currentTheme() === 'light');
  if (reducedMotion()) { host.view.trailMax = 120; host.view.glideMs = 0; }

  // live region: status changes read out politely
  live = el('div', { id: 'live', role: 'status', 'aria-live': 'polite', 'aria-atomic': 'true', class: 'sr-only' });
  document.body.appendChild(live);
  $('toast').setAttribute('role', 'status');

  // names of things that had none
  const canvas = host.view.renderer.domElement;
  canvas.tabIndex = 0;
  canvas.setAttribute('role', 'img');
  canvas.setAttribute('aria-label', ta('view.label'));
  canvas.addEventListener('keydown', (e) => {
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    if (host.view.keyOrbit(e.key, e.shiftKey)) e.preventDefault();
  });
  const lessonText = $('lesson-text');
  lessonText.tabIndex = 0;
  lessonText.setAttribute('aria-label', ta('lessonText.label'));
  $('side').setAttribute('aria-label', ta('side.label'));
  $('gauge').setAttribute('aria-hidden', 'true');
  $('sweep-progress').setAttribute('aria-label', ta('sweep.progress'));
  $('sweep-plot').setAttribute('role', 'img');
  $('sweep-plot').setAttribute('aria-label', ta('sweep.plot'));
  $('compare-integrator').setAttribute('aria-label', ta('compare.integrator'));
  $('accuracy-target').setAttribute('aria-label', ta('accuracy.target'));
  // tables in the lesson text scroll sideways: focusable so a keyboard can scroll them
  const tablesFocusable = () => lessonText.querySelectorAll('table').forEach((t) => { t.tabIndex = 0; });
  new MutationObserver(tablesFocusable).observe(lessonText, { childList: true });
  // plots: a focusable group named by its title, described by its readout
  let plotSeq = 0;
  const namePlots = () => {
    for (const p of document.querySelectorAll<HTMLElement>('#plots .plot')) {
      if (p.tabIndex !== 0) {
        p.tabIndex = 0;
        p.setAttribute('role', 'group');
        const ro = p.querySelector<HTMLElement>('.readout');
        if (ro) { ro.id ||= `plot-readout-${plotSeq++}`; p.setAttribute('aria-describedby', ro.id); }
      }
      // named by the title it shows (in the page's language), the English name when it has none yet
      const label = ta('plot.label', { title: p.querySelector('.u-title')?.textContent || (p.dataset.plot ?? '') });
      if (p.getAttribute('aria-label') !== label) p.setAttribute('aria-label', label);
      // embed mode keeps the lesson's main plot: the tilt for a top, else the energy
      const main = document.querySelector('#plots .plot[data-plot="Tilt of the axis"]') ? 'Tilt of the axis' : 'Energy';
      p.toggleAttribute('data-main', p.dataset.plot === main);
    }
  };
  new MutationObserver(namePlots).observe($('plots'), { childList: true, subtree: true });
  namePlots();

  // top bar: keys help and theme toggle
  const bar = $('bar');
  const helpBtn = el('button', { id: 'help-open', type: 'button', title: ta('help.button.title'), 'aria-haspopup': 'dialog', 'aria-keyshortcuts': 'Shift+?' }, ta('help.button'));
  const themeBtn = el('button', { id: 'theme-toggle', type: 'button', title: ta('theme.button.title'), 'aria-pressed': String(currentTheme() === 'light') }, ta('theme.button'));
  bar.append(themeBtn, helpBtn);
  // a phone's top bar (style.css, max-width 480px): the lesson picker and "More", which shows the rest
  const moreBtn = el('button', { id: 'bar-more', type: 'button', title: ta('bar.more.title'), 'aria-expanded': 'false', 'aria-controls': 'bar' }, ta('bar.more'));
  bar.querySelector('label:has(#lesson)')?.after(moreBtn);
  moreBtn.onclick = () => moreBtn.setAttribute('aria-expanded', String(bar.classList.toggle('open')));
  themeBtn.onclick = () => setTheme(currentTheme() === 'light' ? 'dark' : 'light', true);
  onThemeChange((t) => {
    themeBtn.setAttribute('aria-pressed', String(t === 'light'));
    host.view.setTheme(t === 'light');
    host.plots.repaint();
    drawLegend();
    announce(ta(t === 'light' ? 'live.theme.light' : 'live.theme.dark'));
  });

  // help overlay
  const help = el('dialog', { id: 'help', 'aria-labelledby': 'help-title' });
  const rows: [string, A11yKey][] = [['Space', 'help.space'], ['s', 'help.s'], ['r', 'help.r'], ['f', 'help.f'], ['d', 'help.d'],
    ['Ctrl+Z / Ctrl+Y', 'help.undo'], ['?', 'help.help'], ['← → ↑ ↓, + −', 'help.arrows'], ['Tab', 'help.select']];
  const fillHelp = () => { help.innerHTML = `<h2 id="help-title">${ta('help.title')}</h2><p>${ta('help.note')}</p>
    <table><thead><tr><th scope="col">${ta('help.keys')}</th><th scope="col">${ta('help.action')}</th></tr></thead><tbody>${
  rows.map(([k, a]) => `<tr><td><kbd>${k}</kbd></td><td>${ta(a)}</td></tr>`).join('')}</tbody></table>
    <form method="dialog"><button id="help-close">${ta('help.close')}</button></form>`; };
  fillHelp();
  document.body.appendChild(help);
  helpBtn.onclick = () => help.showModal();

  // the model list: every particle and spring, selection shown in the view and the inspector
  const modelBox = el('section', { id: 'model-box' });
  const pickLabel = el('label', { for: 'model-pick' }, ta('model.label'));
  const pick = el('select', { id: 'model-pick' });
  modelBox.append(pickLabel, pick);
  $('inspector').before(modelBox);
  let modelSeen: unknown = null, editSeen: unknown = null;
  /// Rebuilt when the model object changes (load, reset, restore, structural edit) or an edit arrives.
  const fillModel = (edited: unknown) => {
    const m = host.client()?.model;
    if (m === modelSeen && edited === editSeen) return;
    modelSeen = m; editSeen = edited;
    const keep = pick.value;
    pick.replaceChildren(new Option(ta('model.none'), ''));
    if (!m) return;
    const gp = el('optgroup', { label: ta('model.particles') }), gs = el('optgroup', { label: ta('model.springs') });
    m.ids.forEach((id, i) => gp.appendChild(new Option(ta('model.particle', { id, pinned: m.pinned[i] ? ta('model.pinned') : '', m: m.mass[i] }), `p${i}`)));
    m.springs.forEach(([a, b], i) => gs.appendChild(new Option(ta('model.spring', { id: m.spring_ids[i], a: m.ids[a], b: m.ids[b], k: m.k[i] }), `s${i}`)));
    pick.append(gp, gs);
    pick.value = [...pick.options].some((o) => o.value === keep) ? keep : '';
  };
  const selValue = () => { const s = host.inspector.selection; return s ? `${s.kind === 'particle' ? 'p' : 's'}${s.index}` : ''; };
  pick.onchange = () => {
    const v = pick.value, m = host.client()?.model;
    if (!v || !m) { host.inspector.show(null); announce(ta('live.selected.none')); return; }
    const index = Number(v.slice(1));
    host.inspector.show({ kind: v[0] === 'p' ? 'particle' : 'spring', index });
    if (v[0] === 'p') announce(ta('live.selected.particle', { id: m.ids[index] }));
    else announce(ta('live.selected.spring', { id: m.spring_ids[index], a: m.ids[m.springs[index][0]], b: m.ids[m.springs[index][1]] }));
  };

  // strain legend and scale control, over the view
  const legend = el('div', { id: 'strain-legend', role: 'group', 'aria-label': ta('legend.label') });
  legend.innerHTML = `<div class="legend-bar" aria-hidden="true"></div>
    <div class="legend-labels"><span data-l="neg"></span><span data-l="mid"></span><span data-l="pos"></span></div>
    <label><span data-l="scale">${ta('legend.scale')}</span> <select id="strain-scale"></select></label><div id="strain-max"></div>`;
  $('view-wrap').appendChild(legend);
  const scaleSel = legend.querySelector<HTMLSelectElement>('#strain-scale')!;
  const fixedScales = [1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1];
  scaleSel.append(new Option(ta('legend.autoShort'), 'auto'), ...fixedScales.map((s) => new Option(fmtNumber(s, "e0"), String(s))));
  scaleSel.onchange = () => { strainScale.fixed = scaleSel.value === 'auto' ? null : Number(scaleSel.value); drawLegend(); };
  let legendText = '', legendKey = '';
  function drawLegend(): void {
    const s = strainScale.value;
    const key = `${currentTheme()} ${s} ${strainScale.fixed}`;
    if (key !== legendKey) {
      legendKey = key;
      const stops = Array.from({ length: 9 }, (_, i) => cssOf(strainRgb(i / 4 - 1)));
      legend.querySelector<HTMLElement>('.legend-bar')!.style.background = `linear-gradient(to right, ${stops.join(', ')})`;
      legend.querySelector('[data-l=neg]')!.textContent = `${ta('legend.compression')} −${fmtNumber(s, "e0")}`;
      legend.querySelector('[data-l=mid]')!.textContent = `${ta('legend.rest')} 0`;
      legend.querySelector('[data-l=pos]')!.textContent = `${ta('legend.tension')} +${fmtNumber(s, "e0")}`;
      (scaleSel.options[0] as HTMLOptionElement).text = strainScale.fixed === null ? ta('legend.auto', { s }) : ta('legend.autoShort');
    }
    const t = ta('legend.max', { s: strainScale.maxAbs });
    if (t !== legendText) { legendText = t; $('strain-max').textContent = t; }
  }
  drawLegend();
  strainScale.listeners.push(drawLegend);

  // description, side panel top
  const desc = el('section', { id: 'describe', 'aria-labelledby': 'describe-h' });
  desc.innerHTML = `<h3 id="describe-h">${ta('desc.heading')}</h3><p id="description" aria-live="off"></p>
    <div class="row"><button id="describe-now" type="button" title="${ta('desc.now.title')}" aria-keyshortcuts="d">${ta('desc.now')}</button>
    <label><input id="describe-auto" type="checkbox"> ${ta('desc.auto')}</label></div>`;
  $('controls').after(desc);
  const hist: Sample[] = [];
  let lastSeq = -1;
  const describeNow = (): string => {
    const c = host.client(), m = c?.model;
    const text = describe(hist, c?.status ?? 'empty', c?.frame ?? null, m ? m.mass.reduce((a, b) => a + b, 0) : 0, m?.spring_ids ?? []);
    $('description').textContent = text;
    return text;
  };
  $('describe-now').onclick = () => announce(describeNow());
  $<HTMLInputElement>('describe-auto').onchange = (e) => $('description').setAttribute('aria-live', (e.target as HTMLInputElement).checked ? 'polite' : 'off');
  window.setInterval(describeNow, 2000);

  // every frame of the session into the history (the frames' rate, not the display's)
  const sample = (f: Frame) => {
    if (f.seq !== lastSeq) {
      lastSeq = f.seq;
      const d = f.named;
      if (hist.length && f.t < hist[hist.length - 1].t) hist.length = 0;  // reset, restore
      hist.push({ t: f.t, tilt: d.tilt, prec: d.precession, com: [d.comx, d.comy, d.comz], total: d.total, ref: d.energy_reference });
      while (hist.length > 2 && hist[hist.length - 1].t - hist[0].t > WINDOW_S) hist.shift();
    }
  };
  let sampled: SimClient | undefined;

  // What a title says on hover is shown on keyboard focus too (and on touch, where nothing hovers):
  // a tip under the focused control, gone on blur or Escape.
  const tip = el('div', { id: 'focus-tip', role: 'tooltip', hidden: '' });
  document.body.appendChild(tip);
  const titleOf = (t: HTMLElement | null): string => t?.getAttribute('title') || t?.closest('label')?.getAttribute('title') || '';
  document.addEventListener('focusin', (e) => {
    const t = e.target as HTMLElement, text = titleOf(t);
    if (!text || !t.matches(':focus-visible')) { tip.hidden = true; return; }
    tip.textContent = text;
    tip.hidden = false;
    const r = t.getBoundingClientRect(), w = Math.min(320, innerWidth - 16);
    tip.style.maxWidth = `${w}px`;
    tip.style.left = `${Math.max(8, Math.min(r.left, innerWidth - w - 8)) + scrollX}px`;
    const below = r.bottom + 6 + tip.offsetHeight < innerHeight;
    tip.style.top = `${(below ? r.bottom + 6 : Math.max(8, r.top - 6 - tip.offsetHeight)) + scrollY}px`;
  });
  document.addEventListener('focusout', () => { tip.hidden = true; });
  document.addEventListener('keydown', (e) => { if (e.key === 'Escape') tip.hidden = true; });

  // keys of this layer: ? help, d describe
  window.addEventListener('keydown', (e) => {
    if (shortcutBlocked(e)) return;
    if (e.key === '?') { e.preventDefault(); help.showModal(); }
    else if (e.key === 'd') { e.preventDefault(); announce(describeNow()); }
  });

  // status watcher: what changed since the last look goes to the live region
  let lastStatus: Status | '' = '', lastLevel = 'ok', lastWarnings = '', blowupShown = false, lastEdited: unknown = null, lastClass = '';
  let lastModel: unknown = null;
  window.setInterval(() => {
    const c = host.client();
    if (!c) return;
    if (c !== sampled) { sampled = c; hist.length = 0; c.frameListeners.push(sample); }
    const ed = [...c.events].reverse().find((e) => e.type === 'edited');
    fillModel(ed);
    if (pick.value !== selValue() && document.activeElement !== pick) pick.value = [...pick.options].some((o) => o.value === selValue()) ? selValue() : '';
    if (c.model && c.model !== lastModel && c.model.reason === 'load') {
      // a lesson by its title in the page's language, another scene by its own name
      const l = c.model.source?.lesson ? lessonFiles().find((x) => x.id === c.model!.source!.lesson) : undefined;
      announce(ta('live.loaded', { name: l ? lessonTitle(l) : c.model.name }));
    }
    lastModel = c.model;
    if (c.status !== lastStatus) {
      if (lastStatus !== '' || c.status === 'playing') {
        const key = ({ playing: 'live.playing', paused: 'live.paused', empty: 'live.empty', unstable: 'live.unstable' } as Record<string, A11yKey>)[c.status];
        if (key) announce(ta(key, { t: c.frame?.t ?? 0 }));
      }
      lastStatus = c.status;
    }
    const a = c.advisor;
    if (a) {
      if (a.level !== lastLevel) {
        const limit = a.limit ?? Infinity;
        const stable = a.stable_dt && a.stable_dt > 0 ? ta('live.stable', { dt: a.stable_dt }) : '';
        if (a.level === 'warning') announce(ta('live.level.warning', { h: a.h_omega, ratio: a.ratio, limit }));
        else if (a.level === 'unstable') announce(ta('live.level.unstable', { h: a.h_omega, limit, stable }));
        else if (lastLevel !== 'ok') announce(ta('live.level.ok', { h: a.h_omega, limit }));
        lastLevel = a.level;
      }
      const w = (a.warnings ?? []).map((x) => x.code).join(',');
      if (w !== lastWarnings) {
        for (const x of a.warnings ?? []) if (!lastWarnings.split(',').includes(x.code)) announce(ta('live.advisor', { message: advisorText(x) }));
        lastWarnings = w;
      }
    }
    const bl = !$('blowup').hidden;
    if (bl && !blowupShown) {
      announce(ta('live.blowup', { message: $('blowup-msg').textContent ?? '', rewind: $('rewind-msg').textContent ?? '', button: $('use-stable').textContent ?? '' }));
    }
    blowupShown = bl;
    // the teacher's edits, at a student's page
    if (ed && ed !== lastEdited) {
      if (lastEdited !== null && c.readOnly) announce(ta('live.teacherEdit', { what: summarizeEdits((ed as { edits: Record<string, unknown>[] }).edits) }));
      lastEdited = ed;
    } else if (!ed && lastEdited === null) lastEdited = undefined;
    const ci = $('class-info').textContent ?? '';
    if (ci !== lastClass) { if (ci) announce(ta('live.class', { text: ci })); lastClass = ci; }
  }, 250);

  // the language changes in place: every text this layer wrote, again
  onLocaleChange(() => {
    canvas.setAttribute('aria-label', ta('view.label'));
    lessonText.setAttribute('aria-label', ta('lessonText.label'));
    $('side').setAttribute('aria-label', ta('side.label'));
    $('sweep-progress').setAttribute('aria-label', ta('sweep.progress'));
    $('sweep-plot').setAttribute('aria-label', ta('sweep.plot'));
    $('compare-integrator').setAttribute('aria-label', ta('compare.integrator'));
    $('accuracy-target').setAttribute('aria-label', ta('accuracy.target'));
    helpBtn.textContent = ta('help.button'); helpBtn.title = ta('help.button.title');
    themeBtn.textContent = ta('theme.button'); themeBtn.title = ta('theme.button.title');
    moreBtn.textContent = ta('bar.more'); moreBtn.title = ta('bar.more.title');
    fillHelp();
    pickLabel.textContent = ta('model.label');
    modelSeen = {};
    fillModel(editSeen);
    legend.setAttribute('aria-label', ta('legend.label'));
    legend.querySelector('[data-l=scale]')!.textContent = ta('legend.scale');
    legendKey = ''; legendText = '';
    drawLegend();
    $('describe-h').textContent = ta('desc.heading');
    $('describe-now').textContent = ta('desc.now'); $('describe-now').title = ta('desc.now.title');
    $('describe-auto').nextSibling!.textContent = ` ${ta('desc.auto')}`;
    describeNow();
    namePlots();
  });

  return { announce, spoken, describeNow, strainRgb, strainScale };
}

/// A short text of what a list of protocol edits changed.
function summarizeEdits(edits: Record<string, unknown>[]): string {
  const out = edits.slice(0, 3).map((e) => {
    const fields = Object.entries(e).filter(([k]) => !['op', 'id', 'index'].includes(k)).map(([k, v]) => `${k} = ${typeof v === 'number' ? fmtNumber(v) : String(v)}`).join(', ');
    if (e.op === 'set_spring') return ta('edit.spring', { id: String(e.id ?? e.index), fields });
    if (e.op === 'set_particle') return ta('edit.particle', { id: String(e.id ?? e.index), fields });
    if (e.op === 'set_dt') return ta('edit.dt', { dt: Number(e.dt) });
    if (e.op === 'set_integrator') return ta('edit.integrator', { name: String(e.name) });
    return ta('edit.other', { op: String(e.op) });
  });
  if (edits.length > 3) out.push(`+${edits.length - 3}`);
  return out.join('; ');
}
