// The page: lesson picker and text, 3D view, controls, inspector, plots, stability gauge,
// compare, speed-vs-accuracy sweep, share/export, run here / on the server, class mode.
import './style.css';
import { attachA11y, reducedMotion, shortcutBlocked } from './a11y';
import { SimClient, type AppListener, type Role } from './app';
import { Dashboard } from './dashboard';
import { History, type Edit } from './history';
import { Inspector } from './inspector';
import { lessonFiles } from './lessons';
import { fillPicker, renderLesson } from './lesson_panel';
import { Plots } from './plots';
import { LEVELS, type AdvisorEvent, type Frame, type HelloEvent, type Loaded, type Status } from './protocol';
import { decodeShare, download, downloadCanvasPng, encodeShare, loadSavedScene, saveScene } from './share';
import { SweepPanel } from './sweep';
import { HandsOn } from './tools';
import { theoryOf } from './theory';
import { fetchServerConfig, savedConnection, socketUrl, type ServerConfig } from './transport';
import { View3D } from './view3d';
import { Sliders, type LessonTheory, type LoadedWithLesson } from './sliders';
import { PlotBuilder } from './plot_builder';
import { SpinBlur } from './spin_view';
import { Strobe } from './strobe';
import { wideCsv, wireFiles } from './files';
import { addServerLessons, isServerOnly } from './server_lessons';
import { TOPICS } from './lessons';
import * as i18n from './i18n';
import { fmtNumber, t } from './i18n';
import { advisorText, autoText, blowupText, errorText, wireLanguage } from './i18n_page';
import { actOnSettledChoice } from './select_commit';

const $ = <T extends HTMLElement = HTMLElement>(id: string) => document.getElementById(id) as T;
const lessons = lessonFiles();
const params = new URLSearchParams(location.search);

const view = new View3D($('view'));
const plots = new Plots($('plots'));
const dashboard = new Dashboard($('dashboard'), () => client, (m) => toast(m));
const sliders = new Sliders($('plots'), (m) => client.send(m), () => ro());
const builder = new PlotBuilder($('plots'), (m) => client.send(m), () => ro());
const spinBlur = new SpinBlur(view.scene, $('view-tools'));
const history = new History(() => { $<HTMLButtonElement>('undo').disabled = !history.canUndo || ro(); $<HTMLButtonElement>('redo').disabled = !history.canRedo || ro(); });
let client: SimClient;
let compare: SimClient | null = null;
let serverConfig: ServerConfig | null = null;
let lessonId = '';
let lastDrawnSeq = -1, lastCompareSeq = -1, lastPlotDraw = 0;
// When the 3D view is drawn (frameLoop): a new frame, a glide of the camera, or the user's input in
// the last second (orbit, zoom, keys, drag, the tools) draw it at display rate; otherwise it is drawn
// IDLE_DRAW_MS apart, which shows any other change soon. In software WebGL (no GPU, as in headless
// Chromium and on many school machines) drawing a paused view at 60 Hz took a whole CPU core.
const INPUT_DRAW_MS = 1000, IDLE_DRAW_MS = 200;
let lastViewDraw = -Infinity, lastInput = -Infinity, viewChanged = true;
for (const type of ['pointerdown', 'pointermove', 'pointerup', 'wheel', 'keydown', 'keyup', 'input', 'change', 'click']) {
  window.addEventListener(type, () => { lastInput = performance.now(); }, { capture: true, passive: true });
}
let staleSeq = -1; // the frame from before the plots were last cleared (not plotted again)
let classCode = '';
const ro = () => client?.readOnly ?? false;

function toast(text: string, ms = 4000): void {
  const t = $('toast');
  t.textContent = text;
  t.hidden = false;
  clearTimeout((toast as unknown as { h: number }).h);
  (toast as unknown as { h: number }).h = window.setTimeout(() => { t.hidden = true; }, ms);
}

const inspector = new Inspector($('inspector'), {
  model: () => client.model,
  positions: () => client.frame?.positions ?? null,
  strains: () => client.frame?.strains ?? null,
  edit: (redo, undo) => sendEdit(redo, undo),
  select: (p) => view.select(p),
  readOnly: ro,
});

// Drag, step sizes, slow motion, readouts, selection and bulk edits, build, planes, history (tools.ts).
const handsOn = new HandsOn(view, () => client, ro, (t) => toast(t), () => compare);
const strobe = new Strobe($('view-tools'), () => client, ro);

function sendEdit(redo: Edit[], undo: Edit[] | null): void {
  if (ro()) return;
  client.edit(redo);
  compare?.edit(redo.filter((e) => e.op !== 'set_integrator'));
  if (undo) history.record(redo, undo);
}

// ---- session events ----
function listener(main: boolean): AppListener {
  return {
    loaded: (m) => { if (main) onLoaded(m); else view.setGhost(m); },
    status: (s) => { if (main) onStatus(s); },
    advisor: (a) => { if (main) onAdvisor(a); },
    blowup: (b, rewound) => {
      if (!main) { toast(t('stab.compareStopped', { message: blowupText(b) }), 8000); return; }
      $('blowup').hidden = false;
      $('blowup-msg').textContent = blowupText(b);
      rewindText = null;
      $('rewind-msg').textContent = t('stab.rewinding');
      const stable = b.stable_dt && b.stable_dt > 0 ? b.stable_dt : null;
      const btn = $<HTMLButtonElement>('use-stable');
      btn.disabled = !stable || ro();
      btn.dataset.dt = stable ? String(Number((0.75 * stable).toPrecision(2))) : '';
      btn.textContent = stable ? t('stab.useStableDt', { dt: Number(btn.dataset.dt) }) : t('stab.useStable');
      void rewound.then((tr) => { rewindText = () => (tr === null ? t('stab.stoppedAt', { t: b.t_good }) : t('stab.rewoundTo', { t: tr })); $('rewind-msg').textContent = rewindText(); });
      compare?.send({ type: 'pause' });
    },
    error: (msg, e) => { console.warn(`[${main ? 'session' : 'compare'}] ${msg}`); toast(e ? errorText(e) : msg); },
    classInfo: (code, role, viewers) => onClassInfo(code, role, viewers),
    edited: () => { if (main) { inspector.render(); syncInputs(); } },
    closed: (why) => { if (main) toast(why, 8000); },
    event: (e) => { if (main) dashboard.onEvent(e as unknown as Record<string, unknown>); },
  };
}

// Teacher mode shows each lesson's teacher's notes: the toggle, and always for a class's host.
let hosting = false;
const teacherMode = () => hosting || $<HTMLInputElement>('teacher-mode').checked;

function showLessonText(id: string): void {
  const l = lessons.find((x) => x.id === id);
  renderLesson($('lesson-text'), l, teacherMode());
  if (l) $<HTMLSelectElement>('lesson').value = id;
}

function onLoaded(m: Loaded): void {
  // a class viewer (or a server-side load) learns the lesson from the event
  if (m.source?.lesson && m.source.lesson !== lessonId) { lessonId = m.source.lesson; showLessonText(lessonId); }
  view.setModel(m, client.frame && client.frame.n === m.ids.length ? client.frame.positions : null, m.reason === 'load');
  lastDrawnSeq = -1;
  sliders.show(m as LoadedWithLesson);
  builder.loaded(m as LoadedWithLesson);
  if (m.reason === 'load' || m.reason === 'reset' || m.reason === 'restore' || m.reason === 'param') {
    plots.clear();
    staleSeq = client.frame?.seq ?? -1;
    $('blowup').hidden = m.reason === 'restore' ? $('blowup').hidden : true;
  }
  if (m.reason === 'load') {
    history.clear();
    const isTop = m.roles.pivot !== undefined && m.roles.axis !== undefined;
    plots.setTop(isTop, isTop ? theoryOf(lessons.find((l) => l.id === lessonId)?.expected ?? '') : null);
  } else if (m.reason === 'param') {
    // built again with new parameters: the theory lines follow the core's theory for this scene
    const th: LessonTheory = (m as LoadedWithLesson).theory ?? {};
    const isTop = m.roles.pivot !== undefined && m.roles.axis !== undefined;
    plots.setTop(isTop, isTop ? { tiltMinDeg: NaN, tiltMaxDeg: th.max_tilt?.value ?? NaN, precessionRate: th.mean_precession?.value ?? NaN } : null);
  }
  inspector.refresh();
  syncInputs();
}

function onStatus(s: Status): void {
  $('hud-status').textContent = t(`status.${s}`);
  $('hud-status').className = `status ${s}`;
  $('play').textContent = t(s === 'playing' ? 'ctl.pause' : 'ctl.play');
  syncInputs();
}

function onAdvisor(a: AdvisorEvent): void {
  updateGauge(a.h_omega, a.limit ?? Infinity, a.ratio ?? Infinity, a.level);
  // Warnings: the model is outside the regime where the advice is reliable; each says what to do.
  const box = $('advisor-warnings');
  box.replaceChildren(...(a.warnings ?? []).map((w) => {
    const li = document.createElement('li');
    li.className = 'advisor-warning';
    li.dataset.code = w.code;
    li.textContent = t('warn.prefix', { message: advisorText(w) });
    return li;
  }));
  box.hidden = !(a.warnings?.length);
  $('accuracy-choice').textContent = a.auto ? autoText(a.auto) : '';
  (window as unknown as { hookeSweep?: SweepPanel }).hookeSweep?.setAuto(a.auto ?? null);
}

/// The accuracy dial: reload the current scene with integrator "auto" and this target ([m], or
/// relative with the measure "observable").
async function setAccuracy(target: number): Promise<void> {
  if (!(target > 0)) return;
  const scene = await client.scene();
  const integ = (scene.integrator ?? {}) as { dt?: number };
  const measure = $<HTMLSelectElement>('accuracy-measure').value;
  scene.integrator = { name: 'auto', dt: integ.dt ?? 2.5e-4, options: measure === 'observable' ? { target, measure } : { target } };
  $('accuracy-choice').textContent = t('ctl.accuracy.pilots');
  client.send({ type: 'load', scene });
}

/// The stability gauge: h·ω_max against the integrator's limit, ratio and level from the core.
function updateGauge(hOmega: number, limit: number, ratio: number, level: (typeof LEVELS)[number]): void {
  lastGauge = [hOmega, limit, ratio, level];
  const g = $('gauge');
  g.className = level === 'ok' ? '' : level;
  $('gauge-fill').style.width = `${Math.min(100, ratio * 100)}%`;
  const lim = Number.isFinite(limit) ? fmtNumber(limit, 'f2') : t('stab.unbounded');
  $('gauge-text').textContent = t('stab.gauge', { h: hOmega, limit: lim, ratio: Number.isFinite(ratio) ? t('stab.ratio', { pct: ratio * 100 }) : t('stab.noStable'),
    level: level === 'unstable' ? t('stab.unstable') : level === 'warning' ? t('stab.warning') : '' });
}

function syncInputs(): void {
  const m = client.model;
  const readOnly = ro();
  for (const id of ['play', 'step', 'reset', 'rate', 'dt', 'integrator', 'use-stable', 'sweep-run', 'compare-on', 'lesson', 'open-scene']) $<HTMLInputElement>(id).disabled = readOnly;
  sliders.setReadOnly();
  if (!m) return;
  const dtIn = $<HTMLInputElement>('dt');
  if (document.activeElement !== dtIn) dtIn.value = String(m.dt);
  $<HTMLSelectElement>('integrator').value = m.integrator;
  const rateIn = $<HTMLInputElement>('rate');
  if (document.activeElement !== rateIn) rateIn.value = String(client.rate);
}

function onClassInfo(code: string, role: Role, viewers: number): void {
  // role "solo" with a code: a student exploring a private copy inside the class
  const exploring = role === 'solo' && !!code;
  classCode = role === 'solo' && !code ? '' : code;
  // the host always sees the teacher's notes; a student in a class cannot open them
  lastClass = { code, role, viewers };
  const toggle = $<HTMLInputElement>('teacher-mode'), before = teacherMode();
  hosting = role === 'teacher';
  if (role === 'viewer' || exploring) toggle.checked = false;
  toggle.disabled = role !== 'solo' || exploring;
  if (teacherMode() !== before && lessonId) showLessonText(lessonId);
  $('class-info').textContent = role === 'teacher' ? t('class.teacher', { code, count: viewers }) : role === 'viewer' ? t('class.viewer', { code }) : exploring ? t('class.exploring', { code }) : '';
  syncInputs();
  history.clear();
  inspector.render();
}

// ---- frames -> view, plots, HUD (at display rate, newest frame only) ----
/// The top's tilt and continuous precession angle, as the core computed them (NaN: not a top).
function topAngles(f: Frame): { tilt: number; precession: number } | null {
  const tilt = f.named.tilt, precession = f.named.precession;
  return Number.isFinite(tilt) && Number.isFinite(precession) ? { tilt, precession } : null;
}

function frameLoop(now: number): void {
  const f = client?.frame, m = client?.model;
  if (f && m && f.seq !== lastDrawnSeq && f.n === m.ids.length) {
    lastDrawnSeq = f.seq;
    viewChanged = true;
    const d = f.named;  // diagnostics by the names of the session's hello
    view.update(f.positions, f.strains, [d.Lx, d.Ly, d.Lz]);
    const cf = compare?.frame;
    if (cf && cf.seq !== lastCompareSeq) { lastCompareSeq = cf.seq; view.updateGhost(cf.positions); }
    const top = topAngles(f);
    const lastT = plots.energy.cols[0][plots.energy.length - 1];
    if (lastT === undefined ? f.seq !== staleSeq : f.t > lastT) {
      plots.add(f.t, [d.kinetic, d.spring, d.gravity, d.contact, d.dissipated, d.total],
        d.drift, d.Lz, cf ? [cf.named.drift, cf.named.Lz] : [NaN, NaN], top,
        [d.vibration ?? NaN, cf ? cf.named.vibration ?? NaN : NaN]);
    }
    builder.frame(f);
    spinBlur.update(f, m);
    updateGauge(d.h_omega, d.limit, d.ratio, LEVELS[d.level] ?? 'ok');
    $('hud-t').textContent = t('hud.t', { t: f.t });
    $('hud-rate').textContent = f.behind ? t('hud.behind') : '';
    inspector.tick();
  }
  if (now - lastPlotDraw > 100) { lastPlotDraw = now; plots.redraw(); builder.redraw(); }
  if (viewChanged || view.gliding || now - lastInput < INPUT_DRAW_MS || now - lastViewDraw >= IDLE_DRAW_MS) {
    view.render();
    lastViewDraw = now;
    viewChanged = false;
  }
  requestAnimationFrame(frameLoop);
}

// ---- sessions ----
function startSession(where: 'worker' | 'server', resume = false): SimClient {
  client?.close();
  const c = new SimClient(where === 'worker' ? 'worker' : { url: socketUrl(serverConfig!), resume }, listener(true));
  client = c;
  c.send({ type: 'subscribe', rate_hz: 30, strains: true });
  void c.session.hello.then((h) => { if (client === c) { offerIntegrators(h); builder.hello(h); } });
  c.eventHooks.push((e) => {
    if (client !== c) return;
    builder.event(e);
    if (e.type === 'param') { const p = e as unknown as { values: Record<string, number>; theory: LessonTheory }; sliders.update(p.values, p.theory); }
  });
  $('where').textContent = t(where === 'worker' ? 'where.worker' : 'where.server');
  $('where').className = `badge ${where}`;
  $('run-here').classList.toggle('on', where === 'worker');
  $('run-server').classList.toggle('on', where === 'server');
  return c;
}

function loadLesson(id: string, play = false): void {
  // a lesson only the server has (its lessons folder) runs there
  if (isServerOnly(lessons.find((l) => l.id === id)) && serverConfig && client.where !== 'server') startSession('server');
  lessonId = id;
  showLessonText(id);
  client.send({ type: 'load', lesson: id, play });
  if (compare) void restartCompare();
}

async function switchTo(where: 'worker' | 'server'): Promise<void> {
  if (client.where === where) return;
  let scene: Record<string, unknown> | null = null;
  try { scene = client.model ? await client.scene() : null; } catch { scene = null; }
  startSession(where);
  if (scene) client.send({ type: 'load', scene });
  else if (lessonId) client.send({ type: 'load', lesson: lessonId });
}

async function restartCompare(): Promise<void> {
  compare?.close();
  compare = null;
  view.setGhost(null);
  if (!$<HTMLInputElement>('compare-on').checked) return;
  const scene = await client.scene();
  const c = new SimClient('worker', listener(false), 'compare');
  compare = c;
  c.send({ type: 'subscribe', rate_hz: 30 });
  c.send({ type: 'load', scene });
  c.send({ type: 'set_integrator', name: $<HTMLSelectElement>('compare-integrator').value });
  c.send({ type: 'set_rate', rate: client.rate });
  if (client.status === 'playing') c.send({ type: 'play' });
}

function both(msg: { type: string; [k: string]: unknown }): void {
  if (ro()) return;
  client.send(msg);
  compare?.send(msg);
}

// ---- controls ----
let integrators: HelloEvent['integrators'] = [];

/// The integrator menus offer every integrator of the session's core (its hello), labelled with its
/// kind and stability limit; the choice made so far is kept when it is still offered.
function offerIntegrators(h: HelloEvent): void {
  lastHello = h;
  integrators = h.integrators ?? [];
  const kind = (i: HelloEvent['integrators'][number]) =>
    [i.adaptive ? t('integ.adaptive') : '', i.implicit ? t('integ.implicit') : '', i.limit === null ? t('integ.anyDt') : i.limit > 0 ? t('integ.limit', { limit: i.limit }) : t('integ.needsDamping')].filter(Boolean).join(', ');
  for (const sel of [$<HTMLSelectElement>('integrator'), $<HTMLSelectElement>('compare-integrator')]) {
    const keep = sel.value;
    sel.replaceChildren(...integrators.map((i) => new Option(`${i.name} (${kind(i)})`, i.name)));
    if (integrators.some((i) => i.name === keep)) sel.value = keep;
  }
  if (!$<HTMLSelectElement>('compare-integrator').dataset.chosen && integrators.some((i) => i.name === 'verlet')) $<HTMLSelectElement>('compare-integrator').value = 'verlet';
  syncInputs();
}

/// The sweep's integrators: the fixed-step ones with a finite, non-zero stability limit (an
/// explicit ladder h0 / 2^k below that limit means something for them).
function sweepIntegrators(): string[] {
  return integrators.filter((i) => !i.adaptive && !i.constraints && i.limit !== null && i.limit > 0).map((i) => i.name);
}

function wireControls(): void {
  const lessonSel = $<HTMLSelectElement>('lesson');
  fillPicker(lessonSel, lessons);
  actOnSettledChoice(lessonSel, (v) => loadLesson(v));
  $('teacher-mode').onchange = () => { if (lessonId) showLessonText(lessonId); };
  const playPause = () => both({ type: client.status === 'playing' ? 'pause' : 'play' });
  $('play').onclick = playPause;
  $('step').onclick = () => both({ type: 'step', n: 1 });
  $('reset').onclick = () => both({ type: 'reset' });
  $('rate').onchange = () => both({ type: 'set_rate', rate: Number($<HTMLInputElement>('rate').value) });
  $('dt').onchange = () => { const m = client.model; const dt = Number($<HTMLInputElement>('dt').value); sendEdit([{ op: 'set_dt', dt }], m ? [{ op: 'set_dt', dt: m.dt }] : null); };
  $('integrator').onchange = () => { const m = client.model; const name = $<HTMLSelectElement>('integrator').value; client.send({ type: 'set_integrator', name }); if (m) history.record([{ op: 'set_integrator', name }], [{ op: 'set_integrator', name: m.integrator }]); };
  $('accuracy').onchange = () => { const v = $<HTMLSelectElement>('accuracy').value; if (v) { $<HTMLInputElement>('accuracy-target').value = v; void setAccuracy(Number(v)); } };
  $('accuracy-target').onchange = () => void setAccuracy(Number($<HTMLInputElement>('accuracy-target').value));
  $('accuracy-measure').onchange = () => {
    $('accuracy-unit').dataset.i18n = $<HTMLSelectElement>('accuracy-measure').value === 'observable' ? 'ctl.accuracy.unit.relative' : 'ctl.accuracy.unit';
    $('accuracy-unit').textContent = t($('accuracy-unit').dataset.i18n as never);
    if ($<HTMLSelectElement>('accuracy').value || client.model?.integrator === 'auto' || client.advisor?.auto) void setAccuracy(Number($<HTMLInputElement>('accuracy-target').value));
  };
  $('undo').onclick = () => { const e = history.undo(); if (e) { client.edit(e); compare?.edit(e.filter((x) => x.op !== 'set_integrator')); } };
  $('redo').onclick = () => { const e = history.redo(); if (e) { client.edit(e); compare?.edit(e.filter((x) => x.op !== 'set_integrator')); } };
  $('use-stable').onclick = () => {
    const dt = Number($('use-stable').dataset.dt);
    if (dt > 0) { sendEdit([{ op: 'set_dt', dt }], client.model ? [{ op: 'set_dt', dt: client.model.dt }] : null); $('blowup').hidden = true; }
  };
  $('compare-on').onchange = () => void restartCompare();
  $('fit').onclick = () => view.fitNow();
  $<HTMLInputElement>('follow').onchange = () => { view.followOn = $<HTMLInputElement>('follow').checked; };
  $('compare-integrator').onchange = () => { $<HTMLSelectElement>('compare-integrator').dataset.chosen = '1'; void restartCompare(); };
  // Every spring's rest length := its current length: the body loses the stretch its motion needs
  // (a spinning top's centripetal load) and its springs ring, as a scene built unstretched does.
  $('unstretch').onclick = () => {
    const m = client.model, x = client.frame?.positions;
    if (!m || !x) return;
    const redo: Edit[] = [], undo: Edit[] = [];
    m.springs.forEach(([a, b], i) => {
      const id = m.spring_ids[i];
      redo.push({ op: 'set_spring', id, rest: Math.hypot(x[3 * b] - x[3 * a], x[3 * b + 1] - x[3 * a + 1], x[3 * b + 2] - x[3 * a + 2]) });
      undo.push({ op: 'set_spring', id, rest: m.rest[i] });
    });
    sendEdit(redo, undo);
  };
  window.addEventListener('keydown', (e) => {
    if (shortcutBlocked(e)) return;
    if (e.key === ' ') { e.preventDefault(); playPause(); }
    else if (e.key === 's') both({ type: 'step', n: 1 });
    else if (e.key === 'r') both({ type: 'reset' });
    else if (e.key === 'f') view.fitNow();
    else if ((e.ctrlKey || e.metaKey) && e.key === 'z') $('undo').click();
    else if ((e.ctrlKey || e.metaKey) && e.key === 'y') $('redo').click();
  });
  // click (not drag) on the view: inspect
  let down: { x: number; y: number } | null = null;
  const canvas = view.renderer.domElement;
  canvas.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY }; });
  canvas.addEventListener('pointerup', (e) => {
    if (down && Math.hypot(e.clientX - down.x, e.clientY - down.y) < 4) inspector.picked(view.pick(e.clientX, e.clientY));
    down = null;
  });
  const sweep = new SweepPanel($<HTMLCanvasElement>('sweep-plot'), $<HTMLProgressElement>('sweep-progress'), toast);
  $('sweep-run').onclick = async () => {
    $<HTMLButtonElement>('sweep-run').disabled = true;
    try { await sweep.run(JSON.stringify(await client.scene()), sweepIntegrators()); }
    catch (e) { toast(String(e)); }
    $<HTMLButtonElement>('sweep-run').disabled = false;
  };
  (window as unknown as { hookeSweep: SweepPanel }).hookeSweep = sweep;
  wireShare();
  wireServer();
}

function wireShare(): void {
  $('share').onclick = async () => {
    const scene = await client.scene();
    const url = `${location.origin}${location.pathname}#${await encodeShare({ scene, lesson: lessonId, rate: client.rate, compare: compare ? $<HTMLSelectElement>('compare-integrator').value : null })}`;
    window.history.replaceState(null, '', url);
    await navigator.clipboard?.writeText(url).catch(() => undefined);
    toast(t('share.copied'));
  };
  $('save').onclick = async () => {
    try {
      const id = await saveScene(await client.scene());
      const url = `${location.origin}${location.pathname}?scene=${encodeURIComponent(id)}`;
      window.history.replaceState(null, '', url);
      await navigator.clipboard?.writeText(url).catch(() => undefined);
      toast(t('share.saved', { url }), 8000);
    } catch (e) { toast(String(e)); }
  };
  const stamp = () => `${lessonId || 'scene'}-t${(client.frame?.t ?? 0).toFixed(2)}`;
  $('csv').onclick = () => download(`${stamp()}.csv`, wideCsv(plots, builder), 'text/csv');
  wireFiles($('share').parentElement!, {
    open: (text) => { lessonId = ''; showLessonText(''); client.send({ type: 'load', scene: text }); },
    scene: () => client.scene(),
    name: () => lessonId || String(client.model?.name || 'scene').replace(/[^A-Za-z0-9_.-]+/g, '-'),
    toast,
  });
  $('json').onclick = () => download(`${stamp()}.json`, plots.toJson(), 'application/json');
  $('png').onclick = () => { view.render(); downloadCanvasPng(view.renderer.domElement, `${stamp()}.png`); };
}

function wireServer(): void {
  $('run-here').onclick = () => void switchTo('worker');
  $('run-server').onclick = () => void switchTo('server');
  $('host-class').onclick = async () => {
    try {
      // The server's teacher key (printed at its first start): asked once per browser tab.
      const teacherKey = sessionStorage.getItem('hooke-teacher-key') ?? prompt(t('class.keyPrompt'));
      if (!teacherKey) return;
      const r = await fetch('api/classes', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ teacher_key: teacherKey }) });
      const body = (await r.json()) as { code?: string; token?: string; error?: { message?: string } };
      if (r.status === 401) sessionStorage.removeItem('hooke-teacher-key');
      if (!r.ok || !body.code || !body.token) throw new Error(t('class.cannotCreate', { why: body.error?.message ?? `HTTP ${r.status}` }));
      sessionStorage.setItem('hooke-teacher-key', teacherKey);
      // the class session starts empty: take the current scene along
      const scene = client.model ? await client.scene() : null;
      if (client.where !== 'server') startSession('server');
      await client.ask({ type: 'host', class: body.code, token: body.token }, 'class');
      if (scene) client.send({ type: 'load', scene });
      else if (lessonId) client.send({ type: 'load', lesson: lessonId });
      dashboard.hosted(body.code, body.token);
      $<HTMLInputElement>('join-code').value = body.code;
      toast(t('class.created', { code: body.code }), 10000);
    } catch (e) { toast(String(e)); }
  };
  $('join-class').onclick = () => void joinClass($<HTMLInputElement>('join-code').value.trim());
}

async function joinClass(code: string): Promise<void> {
  if (!code || !serverConfig) return;
  if (client.where !== 'server') startSession('server');
  const name = $<HTMLInputElement>('join-name').value.trim();
  try {
    await client.ask(name ? { type: 'join', class: code, name } : { type: 'join', class: code }, 'class');
    dashboard.joined(code, name);
  } catch (e) { toast(String(e)); }
}

let a11y: ReturnType<typeof attachA11y>;
// ---- language: what this file wrote, again in the page's new language ----
let rewindText: (() => string) | null = null;
let lastGauge: Parameters<typeof updateGauge> | null = null;
let lastClass: { code: string; role: Role; viewers: number } | null = null;
let lastHello: HelloEvent | null = null;

function relabel(): void {
  const lessonSel = $<HTMLSelectElement>('lesson'), chosen = lessonSel.value;
  fillPicker(lessonSel, lessons);
  lessonSel.value = chosen;
  if (lessonId) showLessonText(lessonId);
  plots.relabel();
  (window as unknown as { hookeSweep?: SweepPanel }).hookeSweep?.relabel();
  if (!client) return;
  onStatus(client.status);
  $('where').textContent = t(client.where === 'worker' ? 'where.worker' : 'where.server');
  if (lastHello) offerIntegrators(lastHello);
  if (client.advisor) onAdvisor(client.advisor);
  if (lastGauge) updateGauge(...lastGauge);
  if (client.frame) { $('hud-t').textContent = t('hud.t', { t: client.frame.t }); $('hud-rate').textContent = client.frame.behind ? t('hud.behind') : ''; }
  if (client.lastBlowup && !$('blowup').hidden) {
    $('blowup-msg').textContent = blowupText(client.lastBlowup);
    const btn = $<HTMLButtonElement>('use-stable');
    btn.textContent = btn.dataset.dt ? t('stab.useStableDt', { dt: Number(btn.dataset.dt) }) : t('stab.useStable');
    $('rewind-msg').textContent = rewindText ? rewindText() : t('stab.rewinding');
  }
  if (lastClass) {
    const { code, role, viewers } = lastClass;
    $('class-info').textContent = role === 'teacher' ? t('class.teacher', { code, count: viewers }) : role === 'viewer' ? t('class.viewer', { code }) : '';
  }
  inspector.render();
}

async function start(): Promise<void> {
  wireLanguage($<HTMLSelectElement>('lang'), relabel);
  wireControls();
  a11y = attachA11y({ client: () => client, view, inspector, plots });
  serverConfig = await fetchServerConfig();
  for (const id of ['run-server', 'save', 'host-class', 'join-class']) $<HTMLButtonElement>(id).disabled = !serverConfig;
  if (serverConfig) {
    // the server's lessons folder: lessons a teacher added there join the picker
    const picked = $<HTMLSelectElement>('lesson').value;
    await addServerLessons(lessons, TOPICS.map(([t]) => t)).then((n) => {
      if (n > 0) { fillPicker($<HTMLSelectElement>('lesson'), lessons); $<HTMLSelectElement>('lesson').value = lessonId || picked; }
    }).catch((e) => console.warn(`cannot list the server's lessons: ${e}`));
  }
  const wantServer = !!serverConfig && (params.get('run') === 'server' || params.has('join'));
  // A reloaded tab that had a server connection goes back to it (its class, or its private session).
  const resume = !!serverConfig && savedConnection() !== null;
  startSession(wantServer || resume ? 'server' : 'worker', resume);
  requestAnimationFrame(frameLoop);
  if (resume) return;  // the server sends the scene and state it had
  try {
    const shared = await decodeShare(location.hash);
    if (shared) {
      lessonId = shared.lesson ?? '';
      showLessonText(lessonId);
      client.send({ type: 'load', scene: shared.scene });
      if (shared.rate) client.send({ type: 'set_rate', rate: shared.rate });
      return;
    }
    if (params.has('scene') && serverConfig) { client.send({ type: 'load', scene: await loadSavedScene(params.get('scene')!) }); return; }
  } catch (e) { toast(t('share.cannotOpen', { why: String(e) })); }
  if (params.has('name')) $<HTMLInputElement>('join-name').value = params.get('name')!;
  if (params.has('join') && serverConfig) { await joinClass(params.get('join')!); return; }
  const first = params.get('lesson') ?? lessons[0]?.id;
  if (first) loadLesson(first, params.get('play') === '1' && !reducedMotion());
}

// Test and debugging handle (read by tests/web): nothing here changes the simulation by itself.
Object.assign(window, {
  hooke: {
    get client() { return client; },
    get compare() { return compare; },
    get classCode() { return classCode; },
    dashboard,
    plots, view, inspector, handsOn, strobe,
    get a11y() { return a11y; },
    plotRows: () => plots.count(),
    loadLesson,
    i18n,
  },
});

void start();
