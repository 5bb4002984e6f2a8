// Accessibility of the hooke page in Debian's Chromium (playwright-core): axe-core's WCAG 2.2 A/AA
// rules on every lesson in both themes, teacher and student mode, with the inspector, the blow-up
// panel and the keys help open; a keyboard-only session (lesson, spring 3, k, play, the advisor's
// warning in the live region, the stable dt, host a class on a test hooke-server); a Tab walk that
// reaches every control with a visible focus and no trap; the live description against the lessons'
// theory; the strain palette under simulated colour-vision deficiency; the layouts at tablet,
// Chromebook, phone sizes and 200 % zoom (bounding boxes); reduced motion, system theme, embed mode.
// Run: node --test --test-concurrency=1 tests/web/a11y.test.mjs (env as web_a11y in CMakeLists.txt)
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createRequire } from 'node:module';
import { openReady, startSite, until as untilIn, withoutConfig404 } from './browser.mjs';
import { haveServer, startServer as startTestServer } from './server.mjs';

const require = createRequire(join(process.env.HOOKE_WEB_DIR, 'package.json'));
const AxeBuilder = require('@axe-core/playwright').default;

const src = process.env.HOOKE_SOURCE_DIR;
const site = process.env.HOOKE_SITE;
const shots = process.env.HOOKE_SHOTS ?? join(site, '..', 'screenshots');
const lessonsDir = join(src, 'lessons');
const lessons = readdirSync(lessonsDir).filter((d) => existsSync(join(lessonsDir, d, 'scene.json'))).sort();
const expected = (id) => JSON.parse(readFileSync(join(lessonsDir, id, 'expected.json'), 'utf8')).observables;
mkdirSync(shots, { recursive: true });
const WCAG = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'wcag22aa'];

let web, browser;
before(async () => {
  ({ web, browser } = await startSite());
  browser.context.setDefaultNavigationTimeout(90000);  // a page load on a busy machine
});
after(async () => { await browser?.close(); await web?.close(); });

const until = (page, fn, arg, what, timeout = 60000) => untilIn(page, fn, arg, what, timeout, 50);
const open = (url) => openReady(browser.context, url, { ready: () => window.hooke?.client?.model && window.hooke.a11y, timeout: 60000 });
const realErrors = (page) => withoutConfig404(page.errors);

async function setTheme(page, theme) {
  if (await page.evaluate(() => document.documentElement.dataset.theme) !== theme) await page.click('#theme-toggle');
  await until(page, (t) => document.documentElement.dataset.theme === t, theme, `theme ${theme}`);
}

/// axe-core's WCAG 2.2 A/AA violations on the page (or only inside `include`), as readable lines.
async function axe(page, what, include = null, rules = null) {
  let b = new AxeBuilder({ page }).withTags(WCAG);
  if (include) b = b.include(include);
  if (rules) b = b.withRules(rules);
  const r = await b.analyze();
  return r.violations.map((v) => `${what}: ${v.id} (${v.impact}) ${v.help}: ${v.nodes.slice(0, 4).map((n) => `${n.target.join(' ')} [${n.failureSummary?.split('\n').slice(1, 2).join('')}]`).join('; ')}`);
}

// The whole page in both themes in student mode (the first lesson), and in teacher mode with the
// inspector and the blow-up panel open (the stability lesson); every lesson's text (with its
// teacher's notes) once, the themes taking turns from lesson to lesson; the keys help. Only the
// lesson text changes from lesson to lesson, so it alone is checked per lesson, in one theme: the
// whole page in both themes is checked on the two lessons above (one full axe run of the page takes
// several seconds, of the lesson text about one: this keeps the sweep near a minute).
test('axe: no WCAG 2.2 A/AA violation on every lesson, both themes, teacher and student mode, inspector, blow-up and help open', async () => {
  const page = await open(`${web.url}?lesson=${lessons[0]}`);
  const found = [];
  for (const theme of ['dark', 'light']) {
    await setTheme(page, theme);
    found.push(...await axe(page, `${lessons[0]} student ${theme}`));
  }
  await page.locator('#teacher-mode').check();
  let themes = ['light', 'dark'];
  for (const id of lessons) {
    await page.selectOption('#lesson', id);
    await until(page, (l) => window.hooke.client.model?.source?.lesson === l, id, `lesson ${id}`);
    await page.locator('#teacher-notes').waitFor();
    await setTheme(page, themes[0]);
    found.push(...await axe(page, `${id} teacher's text ${themes[0]}`, '#lesson-text'));
    themes = themes.reverse();
  }
  // the stability lesson blows up: the whole page with its panel and the inspector open
  const stab = lessons.find((l) => /stability/.test(l));
  await page.selectOption('#lesson', stab);
  await until(page, (l) => window.hooke.client.model?.source?.lesson === l, stab, `lesson ${stab}`);
  await until(page, () => document.querySelector('#model-pick option[value=s0]'), null, 'the model list');
  await page.selectOption('#model-pick', 's0');
  await page.locator('#inspector input[data-f=k]').waitFor();
  await page.click('#play');
  await page.locator('#blowup').waitFor({ state: 'visible' });
  await until(page, () => /rewound|stopped/.test(document.getElementById('rewind-msg').textContent), null, 'the rewind');
  for (const theme of ['dark', 'light']) {
    await setTheme(page, theme);
    found.push(...await axe(page, `08-stability teacher inspector blow-up ${theme}`));
  }
  await page.screenshot({ path: join(shots, 'a11y-light-blowup.png') });
  await page.click('#help-open');
  await page.locator('#help').waitFor({ state: 'visible' });
  found.push(...await axe(page, 'keys help', '#help'));
  await page.keyboard.press('Escape');
  assert.equal(await page.locator('#help').isVisible(), false, 'Escape closes the help');
  await setTheme(page, 'dark');
  assert.deepEqual(found, []);
  assert.deepEqual(realErrors(page), []);
  await page.close();
});

// ---- keyboard ----
/// Press Tab until the focus is on `selector` (at most `max` presses; the walk fails on a trap).
async function tabTo(page, selector, max = 250) {
  for (let i = 0; i < max; i++) {
    if (await page.evaluate((s) => document.activeElement?.matches(s), selector)) return;
    await page.keyboard.press('Tab');
  }
  throw new Error(`Tab never reached ${selector}`);
}

/// Every control a keyboard should reach: visible, enabled, in the tab order.
const TABBABLE = 'a[href], button, input, select, textarea, summary, [tabindex]';
async function tabbables(page) {
  return page.evaluate((sel) => [...document.querySelectorAll(sel)].filter((e) => {
    if (e.disabled || e.tabIndex < 0 || e.closest('[hidden], [inert], dialog:not([open])')) return false;
    const r = e.getBoundingClientRect(), cs = getComputedStyle(e);
    return r.width > 0 && r.height > 0 && cs.visibility !== 'hidden' && cs.display !== 'none';
  }).map((e) => e.id || `${e.tagName.toLowerCase()}[${[...document.querySelectorAll(e.tagName)].indexOf(e)}]`), TABBABLE);
}

/// What has the focus, and whether its focus indicator shows (an outline of 2 px or more).
const focusState = (page) => page.evaluate(() => {
  const e = document.activeElement;
  if (!e || e === document.body) return null;
  const cs = getComputedStyle(e);
  return { id: e.id || `${e.tagName.toLowerCase()}[${[...document.querySelectorAll(e.tagName)].indexOf(e)}]`,
    outline: cs.outlineStyle !== 'none' && parseFloat(cs.outlineWidth) >= 2 };
});

test('keyboard: a Tab walk reaches every control once per round, each with a visible focus, no trap; shortcuts never fire in fields', async () => {
  const page = await open(`${web.url}?lesson=02-top`);
  await page.locator('#teacher-mode').check();
  await page.selectOption('#model-pick', 's0');  // the inspector's fields in the walk too
  await page.locator('#inspector input[data-f=k]').waitFor();
  const want = await tabbables(page);
  assert.ok(want.length >= 30, `only ${want.length} controls`);
  await page.evaluate(() => document.activeElement?.blur());
  const seen = new Map(), noOutline = new Set();
  for (let i = 0; i < want.length * 2 + 10; i++) {
    await page.keyboard.press('Tab');
    const f = await focusState(page);
    if (!f) continue;
    seen.set(f.id, (seen.get(f.id) ?? 0) + 1);
    if (!f.outline) noOutline.add(f.id);
  }
  const missed = want.filter((id) => !seen.has(id));
  assert.deepEqual(missed, [], 'controls Tab never reached (a trap, or unreachable)');
  assert.deepEqual([...noOutline], [], 'focused controls without a visible focus indicator');
  // no hover-only information: a control's title shows on keyboard focus too
  await tabTo(page, '#share');
  const tip = await page.evaluate(() => ({ shown: !document.getElementById('focus-tip').hidden, text: document.getElementById('focus-tip').textContent, title: document.getElementById('share').title }));
  assert.deepEqual({ shown: tip.shown, text: tip.text }, { shown: true, text: tip.title });
  // typing in a field never fires a shortcut
  const before = await page.evaluate(() => ({ steps: window.hooke.client.frame.named.steps, status: window.hooke.client.status }));
  await page.focus('#join-code');
  await page.keyboard.type('s r ?d');
  await page.waitForTimeout(300);
  const afterTyping = await page.evaluate(() => ({ steps: window.hooke.client.frame.named.steps, status: window.hooke.client.status, help: document.getElementById('help').open, value: document.getElementById('join-code').value }));
  assert.deepEqual({ steps: afterTyping.steps, status: afterTyping.status, help: afterTyping.help }, { ...before, help: false });
  assert.equal(afterTyping.value, 's r ?d');
  // outside a field they do: ? opens the help (focus inside it), Escape closes it and gives the focus back
  await page.focus('#fit');
  await page.keyboard.press('Shift+?');
  await until(page, () => document.getElementById('help').open && document.getElementById('help').contains(document.activeElement), null, 'the help with the focus');
  await page.keyboard.press('Escape');
  await until(page, () => !document.getElementById('help').open && document.activeElement?.id === 'fit', null, 'the focus back on Fit');
  // s steps once from a focused button (Space would activate the button itself)
  await page.keyboard.press('s');
  await until(page, (n) => window.hooke.client.frame.named.steps > n, before.steps, 'one step from the s key');
  // the plots are focusable and read out their values
  const plot = await page.evaluate(() => {
    const p = document.querySelector('#plots .plot');
    const d = document.getElementById(p.getAttribute('aria-describedby'));
    return { name: p.getAttribute('aria-label'), role: p.getAttribute('role'), values: d?.textContent ?? '' };
  });
  assert.match(plot.name, /Energy/);
  assert.equal(plot.role, 'group');
  assert.match(plot.values, /kinetic: -?\d/);
  assert.deepEqual(realErrors(page), []);
  await page.close();
});

const TEACHER_KEY = 'a11y-test-teacher-key';
const startServer = () => startTestServer({ teacherKey: TEACHER_KEY, lessonsDir, tag: 'a11y' });

/// Choose `value` in the focused <select> with the arrow keys only.
async function arrowTo(page, value, max = 80) {
  for (let i = 0; i < max; i++) {
    const v = await page.evaluate(() => document.activeElement.value);
    if (v === value) return;
    await page.keyboard.press('ArrowDown');
  }
  throw new Error(`ArrowDown never reached ${value}`);
}

const liveText = (page) => page.evaluate(() => document.getElementById('live').textContent);
/// Wait until the live region has said something matching `re` (the page's log of what it put there).
const heard = (page, re, what, timeout = 60000) => until(page, ([src, flags]) => window.hooke.a11y.spoken.some((m) => new RegExp(src, flags).test(m)), [re.source, re.flags], what, timeout);

test('keyboard only: open the top, select spring 3, set k, play, hear the advisor warning, use the stable dt, host a class', { skip: !haveServer && 'no hooke-server built' }, async () => {
  const srv = await startServer();
  try {
    const page = await open(srv.url);
    page.on('dialog', (d) => d.accept(TEACHER_KEY));  // the browser's own prompt for the teacher key
    await tabTo(page, '#lesson');
    await arrowTo(page, '02-top');
    await until(page, () => window.hooke.client.model?.source?.lesson === '02-top', null, 'the top');
    await tabTo(page, '#model-pick');
    await arrowTo(page, 's3');
    const sel = await page.evaluate(() => ({ id: window.hooke.client.model.spring_ids[3], heading: document.querySelector('#inspector h3')?.textContent,
      viewSel: window.hooke.inspector.selection, highlighted: window.hooke.view.selectedSpring.visible }));
    assert.match(sel.heading, new RegExp(`Spring ${sel.id}\\b`));
    assert.deepEqual(sel.viewSel, { kind: 'spring', index: 3 });
    assert.equal(sel.highlighted, true, 'the spring is highlighted in the view');
    await until(page, (id) => document.getElementById('live').textContent.includes(`Selected spring ${id}`), sel.id, 'the selection announced');
    assert.deepEqual(await page.evaluate(() => { const l = document.getElementById('live'); return [l.getAttribute('role'), l.getAttribute('aria-live')]; }), ['status', 'polite']);
    // k x 1000 makes the step unstable: the advisor's warning is announced
    const k0 = await page.evaluate(() => window.hooke.client.model.k[3]);
    await tabTo(page, '#inspector input[data-f=k]');
    await page.keyboard.press('Control+A');
    await page.keyboard.type(String(k0 * 1000));
    await page.keyboard.press('Tab');
    await until(page, (k) => window.hooke.client.model.k[3] === k, k0 * 1000, 'the edited k');
    await heard(page, /Stability warning: .*above the limit/, 'the stability warning in the live region');
    const warned = await page.evaluate(() => window.hooke.a11y.spoken.find((m) => /Stability warning/.test(m)));
    const a = await page.evaluate(() => window.hooke.client.advisor);
    assert.equal(a.level, 'unstable');
    assert.ok(warned.includes(`A stable step is dt <=`), warned);
    await tabTo(page, '#play');
    await page.keyboard.press('Enter');
    await heard(page, /Blow-up\./, 'the blow-up in the live region');
    await tabTo(page, '#use-stable');
    const btn = await page.evaluate(() => Number(document.getElementById('use-stable').dataset.dt));
    await page.keyboard.press('Enter');
    await until(page, (dt) => window.hooke.client.model.dt === dt, btn, 'the stable dt');
    const b = await page.evaluate(() => window.hooke.client.lastBlowup);
    assert.ok(btn > 0 && btn <= b.stable_dt, `dt ${btn} within the advisor's stable step ${b.stable_dt}`);
    await heard(page, /Stable again/, 'stable again, announced');
    // host a class from the keyboard (the teacher key in the browser's prompt)
    await tabTo(page, '#host-class');
    await page.keyboard.press('Enter');
    const code = await until(page, () => window.hooke.classCode, null, 'the class code', 20000);
    await heard(page, new RegExp(`class ${code}`), 'the class announced');
    await page.screenshot({ path: join(shots, 'a11y-keyboard-class.png') });
    // what the log says is what the region holds: its newest text is the newest announcement
    await until(page, () => document.getElementById('live').textContent === window.hooke.a11y.spoken.at(-1), null, 'the region holding the newest announcement');
    // a student watching hears the teacher's edits
    const student = await open(`${srv.url}?join=${code}`);
    await until(student, () => window.hooke.client.role === 'viewer' && window.hooke.client.model?.ids.length > 0, null, 'the student in the class');
    const id3 = await page.evaluate(() => { window.hooke.client.edit([{ op: 'set_spring', index: 3, k: 54321 }]); return window.hooke.client.model.spring_ids[3]; });
    await heard(student, new RegExp(`The teacher changed the model: spring (${id3}|3): k = 54321`), "the teacher's edit announced at the student");
    await student.close();
    assert.deepEqual(realErrors(page), []);
    await page.close();
  } finally { await srv.stop(); }
});

test('the live description says what the top and the cube do, as the theory has it', async () => {
  const page = await open(`${web.url}?lesson=02-top`);
  const top = expected('02-top');
  await page.click('#play');
  await until(page, () => window.hooke.client.frame.t >= 6.2, null, '6 s of the top', 30000);
  await page.focus('#fit');
  await page.keyboard.press('d');
  await heard(page, /leans/, 'the description read out');
  const text = await page.evaluate(() => window.hooke.a11y.spoken.findLast((m) => /leans/.test(m)));
  const lean = Number(/leans (\d+) degrees/.exec(text)?.[1]);
  const period = Number(/once every ([\d.]+) s/.exec(text)?.[1]);
  const bob = Number(/bobs ([\d.]+) times a second/.exec(text)?.[1]);
  assert.ok(lean >= 30 && lean <= Math.ceil(top.max_tilt.theory), `lean ${lean} deg between the start 30 and the rigid max ${top.max_tilt.theory}: ${text}`);
  const tPrec = (2 * Math.PI) / top.mean_precession.theory, fNut = 1 / top.nutation_period.theory;
  assert.ok(Math.abs(period - tPrec) / tPrec < 0.05, `circles once every ${period} s vs 2 pi / ${top.mean_precession.theory} = ${tPrec}: ${text}`);
  assert.ok(Math.abs(bob - fNut) / fNut < 0.05, `bobs ${bob} /s vs 1 / nutation period = ${fNut}: ${text}`);
  assert.match(text, /counter-clockwise|clockwise/);
  // the cube swings with the rigid pendulum's period
  await page.selectOption('#lesson', '01-cube-pendulum');
  const cube = expected('01-cube-pendulum');
  const T = Object.values(cube).find((o) => /period/.test(o.label)).theory;
  await until(page, () => window.hooke.client.model.ids.length === 8 && window.hooke.client.frame.t < 0.1, null, 'the cube');
  await page.evaluate(() => { window.hooke.client.send({ type: 'set_rate', rate: 2 }); window.hooke.client.send({ type: 'play' }); });
  await until(page, () => window.hooke.client.frame.t >= 5.5, null, '5.5 s of the cube', 30000);
  await page.evaluate(() => window.hooke.client.send({ type: 'pause' }));
  await until(page, () => window.hooke.client.status === 'paused', null, 'paused');
  await page.waitForTimeout(300);
  const ct = await page.evaluate(() => window.hooke.a11y.describeNow());
  const swing = Number(/once every ([\d.]+) s/.exec(ct)?.[1]);
  assert.ok(Math.abs(swing - T) / T < 0.03, `the cube swings once every ${swing} s vs ${T}: ${ct}`);
  // its strain (~1e-4) is visible: the automatic scale (a 1-2-5 step, shrinking after 1 s below
  // half of it) is at most 5 times the largest strain, where the former fixed 2e-3 was 20 times
  const s = await page.evaluate(() => ({ scale: window.hooke.a11y.strainScale.value, max: window.hooke.a11y.strainScale.maxAbs, legend: document.getElementById('strain-legend').innerText }));
  assert.ok(s.max > 1e-6 && s.max < 1e-3, `cube strain ${s.max}`);
  assert.ok(s.scale >= s.max && s.scale <= 5 * s.max, `scale ${s.scale} for the largest strain ${s.max}`);
  assert.match(s.legend, /compression/); assert.match(s.legend, /tension/);
  const shown = Number(/largest \|strain\| ([\d.E+-]+)/.exec(s.legend)?.[1]);
  assert.ok(Math.abs(shown - s.max) <= 0.05 * s.max, `the legend says the largest strain is ${shown}, the frame's is ${s.max}`);
  assert.deepEqual(realErrors(page), []);
  await page.close();
});

// ---- colour ----
const lin = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
const gam = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055);
/// Machado, Oliveira & Fernandes (2009), severity 1.0, applied to linear RGB.
const CVD = {
  deuteranopia: [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.01182, 0.04294, 0.968881]],
  protanopia: [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216], [-0.003882, -0.048116, 1.051998]],
};
const simulate = (rgb, m) => { const l = rgb.map(lin); return m.map((row) => gam(Math.min(1, Math.max(0, row[0] * l[0] + row[1] * l[1] + row[2] * l[2])))); };
/// CIELAB (D65) of an sRGB colour 0..1.
function lab(rgb) {
  const [r, g, b] = rgb.map(lin);
  const xyz = [0.4124 * r + 0.3576 * g + 0.1805 * b, 0.2126 * r + 0.7152 * g + 0.0722 * b, 0.0193 * r + 0.1192 * g + 0.9505 * b];
  const f = (t) => (t > 216 / 24389 ? Math.cbrt(t) : (24389 / 27 * t + 16) / 116);
  const [fx, fy, fz] = [xyz[0] / 0.95047, xyz[1], xyz[2] / 1.08883].map(f);
  return [116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)];
}
const dE = (a, b) => Math.hypot(...lab(a).map((v, i) => v - lab(b)[i]));
const lum = (rgb) => { const [r, g, b] = rgb.map(lin); return 0.2126 * r + 0.7152 * g + 0.0722 * b; };
const contrast = (a, b) => { const [x, y] = [lum(a), lum(b)].sort((p, q) => q - p); return (x + 0.05) / (y + 0.05); };

test('strain colours: compression, rest and tension stay apart under deuteranopia and protanopia, and stand out from the background', async () => {
  const page = await open(`${web.url}?lesson=${lessons[0]}`);
  const pal = await page.evaluate(() => Object.fromEntries(['dark', 'light'].map((t) => [t, [-1, -0.5, 0, 0.5, 1].map((e) => window.hooke.a11y.strainRgb(e, t))])));
  // the page's former map (tension red, compression blue, grey at rest), for the record
  const old = (e) => [0.55 + 0.45 * Math.max(0, e), 0.58 - 0.4 * Math.abs(e), 0.6 + 0.4 * Math.max(0, -e)];
  const oldDE = dE(simulate(old(1), CVD.deuteranopia), simulate(old(0), CVD.deuteranopia));
  const BG = { dark: [0x10 / 255, 0x14 / 255, 0x1c / 255], light: [0xf4 / 255, 0xf6 / 255, 0xf9 / 255] };
  const report = [`former map, deuteranopia, tension vs rest: dE ${oldDE.toFixed(1)}`];
  for (const [theme, [neg, , mid, , pos]] of Object.entries(pal)) {
    for (const [name, m] of Object.entries(CVD)) {
      const [n, z, p] = [neg, mid, pos].map((c) => simulate(c, m));
      const d = { 'tension-rest': dE(p, z), 'compression-rest': dE(n, z), 'tension-compression': dE(p, n) };
      report.push(`${theme} ${name}: ${Object.entries(d).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ')}`);
      for (const [k, v] of Object.entries(d)) assert.ok(v >= 20, `${theme} ${name} ${k}: dE ${v.toFixed(1)} < 20`);
    }
    for (const c of [neg, mid, pos]) assert.ok(contrast(c, BG[theme]) >= 3, `${theme}: ${c} against the view's background ${contrast(c, BG[theme]).toFixed(2)}:1 < 3:1`);
    // perceptually ordered: the distance from rest grows with |strain| on both sides
    assert.ok(dE(pal[theme][1], mid) < dE(neg, mid) && dE(pal[theme][3], mid) < dE(pos, mid), `${theme}: half strain lies between rest and full`);
  }
  assert.ok(oldDE < 10, `the former map's dE ${oldDE}`);
  console.log(report.join('\n'));
  await page.close();
});

// ---- layout ----
/// Every visible control: inside the page horizontally, not clipped by an ancestor, not covered
/// by another element, and not overlapping another control (boxes in the same scroll container).
async function layoutProblems(page) {
  return page.evaluate((sel) => {
    const out = [];
    const name = (e) => e.id || `${e.tagName.toLowerCase()}.${e.className || ''}[${e.textContent.trim().slice(0, 20)}]`;
    const controls = [...document.querySelectorAll(sel)].filter((e) => {
      if (e.closest('[hidden], dialog:not([open]), .sr-only') || e.tagName === 'CANVAS' || e.matches('#lesson-text, .plot, #lesson-text table')) return false;
      const r = e.getBoundingClientRect(), cs = getComputedStyle(e);
      return r.width > 0 && r.height > 0 && cs.visibility !== 'hidden';
    });
    const docW = document.documentElement.clientWidth;
    if (document.documentElement.scrollWidth > docW + 1) out.push(`page scrolls sideways: ${document.documentElement.scrollWidth} > ${docW}`);
    const scroller = (e) => { for (let p = e.parentElement; p; p = p.parentElement) { const o = getComputedStyle(p).overflowY; if (o === 'auto' || o === 'scroll') return p; } return document.documentElement; };
    for (const e of controls) {
      e.scrollIntoView({ block: 'center', inline: 'center' });
      const r = e.getBoundingClientRect();
      if (r.left < -0.5 || r.right > docW + 0.5) out.push(`${name(e)} cut off at the side (${r.left.toFixed(0)}..${r.right.toFixed(0)} of ${docW})`);
      for (let p = e.parentElement; p && p !== document.body; p = p.parentElement) {
        const cs = getComputedStyle(p);
        if (cs.overflowX === 'visible' && cs.overflowY === 'visible') continue;
        const q = p.getBoundingClientRect();
        if (r.left < q.left - 0.5 || r.right > q.right + 0.5 || (cs.overflowY !== 'auto' && cs.overflowY !== 'scroll' && (r.top < q.top - 0.5 || r.bottom > q.bottom + 0.5))) out.push(`${name(e)} clipped by ${name(p)}`);
        break;
      }
      // not covered: the points a little inside each corner and the centre hit the control (or its content, or its label)
      const pts = [[r.left + r.width / 2, r.top + r.height / 2], [r.left + 3, r.top + 3], [r.right - 3, r.top + 3], [r.left + 3, r.bottom - 3], [r.right - 3, r.bottom - 3]];
      for (const [x, y] of pts) {
        if (x < 0 || y < 0 || x >= innerWidth || y >= innerHeight) continue;
        const hit = document.elementFromPoint(x, y);
        if (hit && !(hit === e || e.contains(hit) || hit.contains(e) && hit.tagName === 'LABEL' || (e.labels && [...e.labels].includes(hit)))) { out.push(`${name(e)} covered by ${name(hit)} at ${x.toFixed(0)},${y.toFixed(0)}`); break; }
      }
    }
    for (let i = 0; i < controls.length; i++) for (let j = i + 1; j < controls.length; j++) {
      const a = controls[i], b = controls[j];
      if (a.contains(b) || b.contains(a) || scroller(a) !== scroller(b)) continue;
      const p = a.getBoundingClientRect(), q = b.getBoundingClientRect();
      const w = Math.min(p.right, q.right) - Math.max(p.left, q.left), h = Math.min(p.bottom, q.bottom) - Math.max(p.top, q.top);
      if (w > 1 && h > 1) out.push(`${name(a)} overlaps ${name(b)} (${w.toFixed(0)} x ${h.toFixed(0)} px)`);
    }
    return [...new Set(out)];
  }, TABBABLE);
}

test('layout: tablet landscape and portrait, Chromebook, phone and 200 % zoom: view first, no control cut off or overlapping', async () => {
  const page = await open(`${web.url}?lesson=02-top`);
  await page.locator('#teacher-mode').check();
  await page.selectOption('#model-pick', 's0');
  const sizes = [[1024, 768, 'tablet-landscape'], [768, 1024, 'tablet-portrait'], [1366, 768, 'chromebook'], [390, 844, 'phone'], [700, 425, 'zoom200-1400x850']];
  const problems = [];
  for (const [w, h, what] of sizes) {
    await page.setViewportSize({ width: w, height: h });
    await page.waitForTimeout(400);
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: join(shots, `a11y-${what}-${w}x${h}.png`) });
    await page.screenshot({ path: join(shots, `a11y-${what}-${w}x${h}-full.png`), fullPage: true });
    problems.push(...(await layoutProblems(page)).map((p) => `${what}: ${p}`));
    const g = await page.evaluate(() => {
      const box = (id) => document.getElementById(id).getBoundingClientRect();
      return { view: box('view-wrap').toJSON(), side: box('side').toJSON(), text: box('lesson-text').toJSON(), body: window.hooke.view.projectedBox() };
    });
    assert.ok(g.view.width >= Math.min(w, 1400) * 0.45 && g.view.height >= 200, `${what}: the view takes room (${g.view.width} x ${g.view.height})`);
    if (w <= 820 || h <= 520) {
      assert.ok(g.view.top <= g.side.top && g.side.top <= g.text.top, `${what}: the view first, then the controls, then the lesson text`);
    }
    const c = g.body.canvas;
    assert.ok(g.body.left >= c.left && g.body.right <= c.right && g.body.top >= c.top && g.body.bottom <= c.bottom, `${what}: the body in view`);
  }
  await page.setViewportSize({ width: 1400, height: 850 });
  assert.deepEqual(problems, []);
  await page.close();
});

test('reduced motion: no auto-play, short trail; the system colour scheme picks the theme; embed mode shows the view, play controls and the main plot only', async () => {
  const ctx = browser.context;
  let page = await ctx.newPage();
  await page.emulateMedia({ reducedMotion: 'reduce', colorScheme: 'light' });
  await page.goto(`${web.url}?lesson=02-top&play=1`);
  await page.evaluate(() => localStorage.removeItem('hooke-theme'));
  await page.reload();
  await until(page, () => window.hooke?.client?.model && window.hooke.a11y, null, 'the page', 60000);
  await page.waitForTimeout(800);
  const rm = await page.evaluate(() => ({ status: window.hooke.client.status, trail: window.hooke.view.trailMax, glide: window.hooke.view.glideMs, theme: document.documentElement.dataset.theme }));
  assert.notEqual(rm.status, 'playing', 'no auto-play with prefers-reduced-motion');
  assert.ok(rm.trail < 900 && rm.glide === 0, `trail ${rm.trail}, glide ${rm.glide}`);
  assert.equal(rm.theme, 'light', 'prefers-color-scheme: light gives the light theme');
  await page.emulateMedia({ colorScheme: 'dark' });
  await until(page, () => document.documentElement.dataset.theme === 'dark', null, 'the dark theme when the system changes');
  await page.close();
  page = await open(`${web.url}?lesson=02-top&embed=1`);
  await page.waitForTimeout(500);
  const shown = await page.evaluate((sel) => {
    const vis = (e) => { const r = e.getBoundingClientRect(); return r.width > 0 && r.height > 0 && !e.closest('[hidden]'); };
    return {
      controls: [...document.querySelectorAll(sel)].filter((e) => vis(e) && e.tabIndex >= 0 && !e.disabled && !e.matches('canvas, .plot')).map((e) => e.id),
      plots: [...document.querySelectorAll('#plots .plot')].filter(vis).map((p) => p.dataset.plot),
      view: vis(document.getElementById('view')), bar: vis(document.getElementById('bar')), text: vis(document.getElementById('lesson-text')),
    };
  }, TABBABLE);
  assert.deepEqual(shown.controls.sort(), ['play', 'reset', 'step']);
  assert.deepEqual(shown.plots, ['Tilt of the axis']);
  assert.deepEqual([shown.view, shown.bar, shown.text], [true, false, false]);
  await page.screenshot({ path: join(shots, 'a11y-embed.png') });
  assert.deepEqual(realErrors(page), []);
  await page.close();
});
