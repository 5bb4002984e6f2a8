// Browser tests of the hooke page in Debian's Chromium through npm playwright-core.
// The built site is served by a tiny static server on 127.0.0.1 (port 0) started here; remote and
// class mode start a test hooke-server (HOOKE_SERVER) on 127.0.0.1 with ports chosen by the OS.
// Screenshots go to HOOKE_SHOTS (build-wasm/screenshots).
// Run: node --test --test-concurrency=1 tests/web/browser.test.mjs
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { litPixels, openPage, plotLines, readout, startSite, until } from './browser.mjs';
import { haveServer, startServer as startTestServer } from './server.mjs';

const src = process.env.HOOKE_SOURCE_DIR;
const site = process.env.HOOKE_SITE;
const shots = process.env.HOOKE_SHOTS ?? join(site, '..', 'screenshots');
const lessonsDir = process.env.HOOKE_LESSONS_DIR ?? join(src, 'lessons');
const lessons = readdirSync(lessonsDir).filter((d) => existsSync(join(lessonsDir, d, 'scene.json'))).sort();
mkdirSync(shots, { recursive: true });

let web, browser;
before(async () => {
  ({ web, browser } = await startSite());
});
after(async () => { await browser?.close(); await web?.close(); });

/// Console errors, except the api/config probe that a static server answers with 404 (the page
/// then knows it runs without a server).
function realErrors(page, errors) {
  return errors.filter((e) => !(e.includes('Failed to load resource') && e.includes('404') && page.__only404IsConfig));
}

async function open(url, { staticHost = true } = {}) {
  const { page, errors } = await openPage(browser.context, url);
  const bad404 = [];
  page.on('response', (r) => { if (r.status() === 404 && !(staticHost && r.url().endsWith('/api/config'))) bad404.push(r.url()); });
  page.__only404IsConfig = true;
  page.check = () => {
    page.__only404IsConfig = bad404.length === 0;
    return realErrors(page, errors);
  };
  await until(page, () => window.hooke?.client?.model, null, 'the first scene');
  return page;
}

/// The newest frame's diagnostics by name (the names of the session's hello).
const diag = (page) => page.evaluate(() => ({ ...window.hooke.client.frame.named }));

test("editing a spring's k in the inspector changes the diagnostics", async () => {
  const page = await open(`${web.url}?lesson=${encodeURIComponent(lessons[0])}`);
  const N = 400;
  // baseline: N steps with the lesson's springs
  await page.evaluate((n) => window.hooke.client.send({ type: 'step', n }), N);
  await until(page, (n) => window.hooke.client.frame.named.steps >= n, N, 'baseline steps');
  const base = await diag(page);
  await page.keyboard.press('r');
  await until(page, () => window.hooke.client.frame.named.steps === 0, null, 'reset');
  // open spring 0 in the inspector and type a new k
  const k0 = await page.evaluate(() => { window.hooke.inspector.show({ kind: 'spring', index: 0 }); return window.hooke.client.model.k[0]; });
  const input = page.locator('#inspector input[data-f=k]');
  await input.fill(String(k0 * 0.25));
  await input.press('Enter');
  await input.dispatchEvent('change');
  await until(page, (k) => window.hooke.client.model.k[0] === k, k0 * 0.25, 'the edited event');
  await page.evaluate((n) => window.hooke.client.send({ type: 'step', n }), N);
  await until(page, (n) => window.hooke.client.frame.named.steps >= n, N, 'edited steps');
  const edited = await diag(page);
  assert.equal(edited.t, base.t, 'same simulated time');
  assert.notEqual(edited.spring, base.spring, 'spring energy must differ after the k edit');
  // undo restores the old k
  await page.click('#undo');
  await until(page, (k) => window.hooke.client.model.k[0] === k, k0, 'undo');
  await page.screenshot({ path: join(shots, 'edit-spring.png') });
  assert.deepEqual(page.check(), []);
  await page.close();
});

test('deleting a spring in the inspector, then undo and redo: the same spring goes, comes back in its place, goes again', async () => {
  const page = await open(`${web.url}?lesson=${encodeURIComponent(lessons[0])}`);
  const model = () => page.evaluate(() => { const m = window.hooke.client.model; return { ids: m.spring_ids.slice(), ends: m.springs.map((e) => e.join('-')), k: m.k.slice() }; });
  const before = await model();
  const S = 3;
  await page.evaluate((s) => window.hooke.inspector.show({ kind: 'spring', index: s }), S);
  const heading = await page.locator('#inspector h3').textContent();
  assert.ok(heading.startsWith(`Spring ${before.ids[S]}:`), `the inspector names the spring by id: ${heading}`);
  await page.click('#inspector button[data-a=delete]');
  await until(page, (n) => window.hooke.client.model.springs.length === n, before.ids.length - 1, 'the delete');
  const deleted = await model();
  assert.ok(!deleted.ids.includes(before.ids[S]));
  await page.click('#undo');
  await until(page, (n) => window.hooke.client.model.springs.length === n, before.ids.length, 'the undo');
  assert.deepEqual(await model(), before, 'undo puts the same spring back at the same place with the same id');
  await page.evaluate((s) => window.hooke.inspector.show({ kind: 'spring', index: s }), S);
  assert.equal(await page.locator('#inspector h3').textContent(), heading);
  await page.click('#redo');
  await until(page, (n) => window.hooke.client.model.springs.length === n, before.ids.length - 1, 'the redo');
  assert.deepEqual(await model(), deleted, 'redo removes that same spring again');
  assert.deepEqual(page.check(), []);
  await page.close();
});

test('the integrator menus offer every integrator of the core (from hello), and choosing one switches the run', async () => {
  const page = await open(`${web.url}?lesson=${encodeURIComponent(lessons[0])}`);
  await until(page, () => window.hooke.client.advisor, null, 'the advisor');
  const seen = await page.evaluate(async () => ({
    hello: (await window.hooke.client.session.hello).integrators.map((i) => i.name),
    menu: [...document.querySelectorAll('#integrator option')].map((o) => o.value),
    compare: [...document.querySelectorAll('#compare-integrator option')].map((o) => o.value),
    texts: [...document.querySelectorAll('#integrator option')].map((o) => o.textContent),
    advised: Object.keys(window.hooke.client.advisor.stable),
  }));
  // the advisor rates every integrator of the registry: the menus offer exactly those
  assert.deepEqual([...seen.menu].sort(), [...seen.advised].sort(), 'menu vs the advisor\'s integrators');
  assert.deepEqual(seen.menu, seen.hello, 'menu in the order of hello');
  assert.deepEqual(seen.compare, seen.hello, 'compare menu in the order of hello');
  assert.ok(seen.menu.length >= 8, `${seen.menu.length} integrators offered`);
  assert.ok(seen.texts.some((t) => /implicit/.test(t) && /any dt/.test(t)), `kinds shown: ${seen.texts.join(' | ')}`);
  const last = seen.menu[seen.menu.length - 1];
  await page.selectOption('#integrator', last);
  await until(page, (n) => window.hooke.client.model.integrator === n, last, `the switch to ${last}`);
  await page.evaluate(() => window.hooke.client.send({ type: 'step', n: 5 }));
  await until(page, () => window.hooke.client.frame.named.steps >= 5, null, 'steps with the chosen integrator');
  assert.deepEqual(page.check(), []);
  await page.close();
});

test('the speed-vs-accuracy sweep runs protocol sessions and converges at each integrator\'s order', async () => {
  const id = lessons.find((l) => /^01-/.test(l));
  const page = await open(`${web.url}?lesson=${id}`);
  await until(page, () => window.hooke.client.advisor, null, 'the advisor');
  const names = await page.evaluate(async () => (await window.hooke.client.session.hello).integrators
    .filter((i) => !i.adaptive && !i.constraints && i.limit !== null && i.limit > 0).map((i) => i.name));
  // PHYSICS.md 3: symplectic Euler, Verlet and RK4 are the explicit fixed-step methods with a limit
  assert.deepEqual(names, ['symplectic_euler', 'verlet', 'rk4']);
  await page.click('#sweep-run');
  await until(page, () => window.hookeSweep && !window.hookeSweep.running && window.hookeSweep.points.length > 0, null, 'the sweep', 120000);
  const points = await page.evaluate(() => window.hookeSweep.points);
  const order = { symplectic_euler: 1, verlet: 2, rk4: 4 };
  const seen = {};
  for (const name of names) {
    const ps = points.filter((p) => p.integrator === name).sort((a, b) => b.dt - a.dt);
    assert.equal(ps.length, 4, `${name}: a point per level (none blew up below 80 % of its stable dt)`);
    for (let k = 1; k < ps.length; k++) {
      // halving dt doubles the steps, and so the force evaluations (a fixed count per step)
      assert.ok(Math.abs(ps[k].evals / ps[k - 1].evals - 2) < 0.01, `${name}: evals ${ps[k - 1].evals} -> ${ps[k].evals}`);
      assert.ok(ps[k].error < ps[k - 1].error, `${name}: error grows as dt shrinks`);
    }
    // observed order of the two finest levels: log2 of the error ratio
    const p = Math.log2(ps[2].error / ps[3].error);
    seen[name] = p;
    assert.ok(Math.abs(p - order[name]) < 0.5, `${name}: observed order ${p.toFixed(2)}, theory ${order[name]}`);
  }
  console.log(`sweep observed orders: ${JSON.stringify(seen)}`);
  // each integrator's line is drawn in its palette colour (sweep.ts: by position in the request)
  const drawn = await page.evaluate(() => {
    const c = document.querySelector('#sweep-plot');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    return [[0xa8, 0xe0, 0x5f], [0x4f, 0xa3, 0xff], [0xff, 0xd2, 0x3f]].map((rgb) => {
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - rgb[0]) < 30 && Math.abs(d[i + 1] - rgb[1]) < 30 && Math.abs(d[i + 2] - rgb[2]) < 30) n++;
      return n;
    });
  });
  drawn.forEach((n, i) => assert.ok(n > 50, `${names[i]}: ${n} pixels of its line`));
  assert.deepEqual(page.check(), []);
  await page.close();
});

/// Pixels of one colour (within 40 per channel) in the canvas of the plot titled `title`.
async function plotPixels(page, title, rgb) {
  return page.evaluate(([t, c]) => {
    const src = document.querySelector(`.plot[data-plot="${t}"] canvas`);
    if (!src) return -1;
    const d = src.getContext('2d').getImageData(0, 0, src.width, src.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - c[0]) < 40 && Math.abs(d[i + 1] - c[1]) < 40 && Math.abs(d[i + 2] - c[2]) < 40) n++;
    return n;
  }, [title, rgb]);
}

test('the top starts without ringing; "Unstretch springs" makes its springs ring, and the plot shows it', async () => {
  const id = lessons.find((l) => /^02-top$/.test(l));
  assert.ok(id, 'no 02-top lesson');
  const page = await open(`${web.url}?lesson=${id}`);
  const title = 'Energy in the spring vibrations';
  // 400 steps (0.1 s) from the lesson's equilibrium start: the vibration energy stays below 0.01 J
  let peak = 0;
  for (let n = 40; n <= 400; n += 40) {
    await page.evaluate(() => window.hooke.client.send({ type: 'step', n: 40 }));
    await until(page, (k) => window.hooke.client.frame.named.steps >= k, n, `${n} steps`);
    peak = Math.max(peak, (await diag(page)).vibration);
  }
  assert.ok(peak < 0.01, `started in equilibrium, the springs ring with ${peak} J`);
  const rest0 = await page.evaluate(() => window.hooke.client.model.rest.slice());
  await page.click('#unstretch');
  await until(page, (r) => window.hooke.client.model.rest.some((x, i) => x !== r[i]), rest0, 'the new rest lengths');
  let rung = 0;
  for (let i = 1; i <= 20; i++) {
    await page.evaluate(() => window.hooke.client.send({ type: 'step', n: 2 }));
    await until(page, (k) => window.hooke.client.frame.named.steps >= k, 400 + 2 * i, 'steps after unstretching');
    rung = Math.max(rung, (await diag(page)).vibration);
  }
  // the ring's centripetal load, no longer carried, sets the springs ringing (0.14 J at 2 ms, as
  // `hooke` measures on the same edit)
  assert.ok(rung > 0.1, `after "Unstretch springs" the vibration energy is only ${rung} J`);
  await page.waitForTimeout(400);  // the plots redraw every 100 ms
  // the series' colour as the page draws it (the theme picks it: dark or light/projector)
  const hex = await page.evaluate((t) => window.hooke.plots.all().find((p) => p.spec.title === t).views()[0].color, title);
  const rgb = [1, 3, 5].map((o) => parseInt(hex.slice(o, o + 2), 16));
  const px = await plotPixels(page, title, rgb);
  assert.ok(px > 30, `the vibration series is not drawn (${px} pixels of its colour)`);
  await page.screenshot({ path: join(shots, 'unstretch-ringing.png') });
  assert.deepEqual(page.check(), []);
  await page.close();
});

test('the stability lesson triggers the advisor, rewinds, and "use stable dt" runs on', async () => {
  const id = lessons.find((l) => /stab|blow/i.test(l));
  assert.ok(id, `no stability lesson among ${lessons.join(', ')}`);
  const page = await open(`${web.url}?lesson=${encodeURIComponent(id)}&play=1`);
  await until(page, () => !document.getElementById('blowup').hidden, null, 'the blow-up panel', 20000);
  await until(page, () => /rewound/.test(document.getElementById('rewind-msg').textContent), null, 'the rewind');
  const info = await page.evaluate(() => ({
    msg: document.getElementById('blowup-msg').textContent, t: window.hooke.client.frame.t,
    good: window.hooke.client.lastBlowup.t_good, status: window.hooke.client.status,
    stable: window.hooke.client.lastBlowup.stable_dt, gauge: document.getElementById('gauge').className,
  }));
  await page.screenshot({ path: join(shots, 'stability-blowup.png') });
  assert.match(info.msg, /dt/, 'the advisor message names the step');
  assert.ok(info.t <= info.good, `rewound to t = ${info.t} <= t_good = ${info.good}`);
  assert.notEqual(info.status, 'playing', 'the run pauses on a blow-up');
  assert.ok(info.stable > 0, 'a stable dt is offered');
  await page.click('#use-stable');
  await until(page, (dt) => window.hooke.client.model.dt < dt, info.stable, 'the stable dt');
  await page.keyboard.press('Space');
  await page.waitForTimeout(1500);
  const after = await page.evaluate(() => ({ status: window.hooke.client.status, t: window.hooke.client.frame.t, ratio: window.hooke.client.frame.named.h_omega / window.hooke.client.frame.named.limit }));
  assert.equal(after.status, 'playing', 'runs on with the stable dt');
  assert.ok(after.ratio < 1, `h*omega below the limit (ratio ${after.ratio})`);
  assert.deepEqual(page.check(), []);
  await page.close();
});

test('a share URL reopens the same scene', async () => {
  const page = await open(`${web.url}?lesson=${encodeURIComponent(lessons[0])}`);
  await page.evaluate(() => window.hooke.client.edit([{ op: 'set_spring', index: 0, k: 12345 }]));
  await until(page, () => window.hooke.client.model.k[0] === 12345, null, 'edit');
  await page.click('#share');
  const url = await until(page, () => location.hash.startsWith('#s=') && location.href, null, 'the share link');
  const scene = await page.evaluate(() => window.hooke.client.scene());
  const other = await open(url);
  const reopened = await other.evaluate(() => window.hooke.client.scene());
  assert.deepEqual(reopened, scene, 'same scene after reopening the link');
  assert.equal(await other.evaluate(() => window.hooke.client.model.k[0]), 12345);
  assert.deepEqual(page.check(), []);
  assert.deepEqual(other.check(), []);
  await page.close();
  await other.close();
});

const TOPIC_NAMES = { oscillations: 'Oscillations', 'numerical-methods': 'Numerical methods', rotation: 'Rotation', contact: 'Contact' };

test('the lesson picker groups the lessons by topic in course order; teacher mode shows the teacher\'s notes', async () => {
  const page = await open(`${web.url}?lesson=${encodeURIComponent(lessons[0])}`);
  // what the picker shows: one group per topic, in the course's topic order, each lesson's title
  // under its topic, by lesson.json order within a topic
  const groups = await page.evaluate(() => [...document.querySelectorAll('#lesson optgroup')].map((g) =>
    ({ label: g.label, options: [...g.querySelectorAll('option')].map((o) => ({ id: o.value, text: o.textContent })) })));
  const metas = lessons.filter((id) => existsSync(join(lessonsDir, id, 'lesson.json'))).map((id) => readJson(join(lessonsDir, id, 'lesson.json')));
  const order = Object.keys(TOPIC_NAMES);
  metas.sort((a, b) => order.indexOf(a.topic) - order.indexOf(b.topic) || a.order - b.order || a.id.localeCompare(b.id));
  const want = [];
  for (const m of metas) {
    if (!want.length || want[want.length - 1].label !== TOPIC_NAMES[m.topic]) want.push({ label: TOPIC_NAMES[m.topic], options: [] });
    want[want.length - 1].options.push({ id: m.id, text: m.title });
  }
  assert.deepEqual(groups, want, 'picker groups');
  assert.ok(new Set(groups.map((g) => g.label)).size === groups.length, 'each topic once');
  // student view: the lesson text, no teacher's notes
  const text = page.locator('#lesson-text');
  assert.match(await text.innerText(), /Predict/);
  assert.equal(await page.locator('#teacher-notes').count(), 0, 'no teacher notes outside teacher mode');
  await page.locator('#teacher-mode').check();  // (page.check is this file's error check)
  const notes = page.locator('#teacher-notes');
  await notes.waitFor({ state: 'visible' });
  const shown = await notes.innerText();
  assert.match(shown, /Teacher's notes/i);
  assert.match(shown, /Answers/);
  // the table of theory and measured numbers is there and readable (a number of expected.json)
  const ex = readJson(join(lessonsDir, lessons[0], 'expected.json')).observables;
  const some = Object.values(ex).find((o) => typeof o.theory === 'number' && o.theory !== 0);
  if (some) assert.ok(shown.includes(String(Number(some.theory.toPrecision(7)))), `teacher notes show the theory value ${some.theory}`);
  const box = await notes.boundingBox();
  assert.ok(box && box.width > 100 && box.height > 50, 'teacher notes take room on the page');
  await notes.scrollIntoViewIfNeeded();
  await page.screenshot({ path: join(shots, 'teacher-mode.png') });
  await page.locator('#teacher-mode').uncheck();
  assert.equal(await page.locator('#teacher-notes').count(), 0, 'teacher mode off again');
  assert.deepEqual(page.check(), []);
  await page.close();
});

// ---- with a server ----
const TEACHER_KEY = 'browser-test-teacher-key';
const startServer = () => startTestServer({ teacherKey: TEACHER_KEY, lessonsDir });

test('remote mode: the page runs the lesson on hooke-server and shows its frames', { skip: !haveServer && 'no hooke-server built' }, async () => {
  const srv = await startServer();
  try {
    const page = await open(`${srv.url}?lesson=${encodeURIComponent(lessons[0])}&run=server&play=1`, { staticHost: false });
    assert.equal(await page.evaluate(() => window.hooke.client.where), 'server');
    const seq0 = await page.evaluate(() => window.hooke.client.frameCount);
    await page.waitForTimeout(1500);
    const st = await page.evaluate(() => ({ frames: window.hooke.client.frameCount, t: window.hooke.client.frame.t, badge: document.getElementById('where').textContent }));
    await page.screenshot({ path: join(shots, 'remote.png') });
    assert.ok(st.frames - seq0 >= 10, `only ${st.frames - seq0} frames from the server in 1.5 s`);
    assert.ok(st.t > 0, 'server time advances');
    assert.match(st.badge, /server/);
    const px = await litPixels(page);
    assert.ok(px.lit > px.total * 0.005, 'canvas not blank');
    assert.deepEqual(page.check(), []);
    await page.close();
  } finally { await srv.stop(); }
});

test("class mode: the viewer receives the teacher's edit and cannot edit", { skip: !haveServer && 'no hooke-server built' }, async () => {
  const srv = await startServer();
  try {
    const teacher = await open(`${srv.url}?lesson=${encodeURIComponent(lessons[0])}`, { staticHost: false });
    teacher.once('dialog', (d) => d.accept(TEACHER_KEY));  // "Host class" asks for the server's teacher key
    await teacher.click('#host-class');
    const code = await until(teacher, () => window.hooke.classCode, null, 'the class code');
    const student = await open(`${srv.url}?join=${encodeURIComponent(code)}`, { staticHost: false });
    await until(student, () => window.hooke.client.role === 'viewer' && window.hooke.client.model, null, 'joining');
    assert.equal(await student.evaluate(() => document.getElementById('play').disabled), true, 'viewer controls are read-only');
    // the host always sees the teacher's notes; the student cannot switch them on
    await teacher.locator('#teacher-notes').waitFor({ state: 'visible' });
    assert.equal(await teacher.locator('#teacher-mode').isDisabled(), true, 'host: teacher mode is always on');
    assert.equal(await student.locator('#teacher-notes').count(), 0, 'student: no teacher notes');
    assert.equal(await student.locator('#teacher-mode').isDisabled(), true, 'student: teacher mode cannot be switched on');
    await teacher.evaluate(() => window.hooke.client.edit([{ op: 'set_spring', index: 0, k: 54321 }]));
    await until(student, () => window.hooke.client.model.k[0] === 54321, null, "the teacher's edit at the student");
    // a student edit is refused by the server and changes nothing
    await student.evaluate(() => window.hooke.client.send({ type: 'edit', edit: { op: 'set_spring', index: 0, k: 1 } }));
    await until(student, () => window.hooke.client.events.some((e) => e.type === 'error' && e.code === 'read_only'), null, 'read_only error');
    assert.equal(await teacher.evaluate(() => window.hooke.client.model.k[0]), 54321);
    await student.screenshot({ path: join(shots, 'class-viewer.png') });
    assert.deepEqual(teacher.check(), []);
    await teacher.close();
    await student.close();
  } finally { await srv.stop(); }
});

// ---- what a user sees: every lesson, local and server, comparison off and on ----

const PLAY_S = 2.5;    // simulated seconds played before the plots are checked
const LATER_S = 30;    // the body must still be in view after this much simulated time
const readJson = (f) => JSON.parse(readFileSync(f, 'utf8'));
const teacherText = (id) => readFileSync(join(lessonsDir, id, 'teacher.md'), 'utf8');

/// Numbers the teacher's notes say the class will see, where the page shows them. `quote` must
/// appear in teacher.md (so this table follows the text; lesson.md asks, it does not tell); each value is read back from what is
/// visible on the page and must agree to half a unit in the last digit the text states. (The
/// stability lesson's rewind time, t = 0.0015 s, is left out: it is where the page's first "good"
/// snapshot lands, which depends on timing; on the server it is t = 0.)
const WATCH = {
  '02-top': [{ quote: 'between 30 and 32.4 degrees', plot: 'Tilt of the axis', series: 'tilt [deg]', min: '30', max: '32.4' }],
  '03-elongated-top': [{ quote: 'between 20 and 51 degrees', plot: 'Tilt of the axis', series: 'tilt [deg]', min: '20', max: '51' }],
  '06-free-top': [{ quote: 'The tilt stays near 20 degrees', plot: 'Tilt of the axis', series: 'tilt [deg]', last: '20' }],
  '11-euler-gains-energy': [
    { quote: 'unstable at t = 0.9952', el: '#blowup-msg', text: 't = 0.9952' },
    { quote: 'explicit Euler is unstable at every dt on undamped springs', el: '#blowup-msg', text: 'explicit Euler is unstable at every dt on undamped springs' },
    { quote: 'use symplectic_euler, verlet or rk4', el: '#blowup-msg', text: 'use symplectic_euler, verlet or rk4' },
  ],
  '08-stability': [
    { quote: 'stops by itself at t = 0.008 s', el: '#blowup-msg', text: '0.008' },
    { quote: 'h*omega_step = 4.78', el: '#blowup-msg', text: '4.78' },
    { quote: "exceeds RK4's limit 2.83", el: '#blowup-msg', text: '2.83' },
    { quote: 'stable for dt <= 2.96e-04', el: '#blowup-msg', text: '2.96e-04' },
  ],
};
const halfUnit = (s) => { const d = s.includes('.') ? s.split('.')[1].length : 0; return 0.5 * 10 ** -d; };

/// The rigid-theory lines a lesson has: those of its expected.json observables with a theory value.
function theoryLines(id) {
  const obs = readJson(join(lessonsDir, id, 'expected.json')).observables ?? {};
  const has = (re) => Object.entries(obs).some(([k, v]) => re.test(k) && typeof v.theory === 'number');
  return { 'rigid tilt max': has(/max_tilt/), 'rigid tilt min': has(/min_tilt/), 'rigid mean precession': has(/mean_precession/) };
}
const isTop = (id) => { const ids = readJson(join(lessonsDir, id, 'scene.json')).particles.map((q) => q.id); return ids.includes('v') && ids.includes('p'); };

/// Every plot shows every series that has data: the series' colour is found in at least 40 % of
/// the pixel columns its data spans, 30 % for a dashed line (drawn on 50 to 60 % of its length,
/// and blended where it runs over another line); a series with
/// no data is not drawn, one that is exactly zero is hidden and its readout says "= 0".
async function checkPlots(page, id, comparing, where) {
  const plots = await plotLines(page);
  const titles = plots.map((p) => p.title);
  const want = ['Energy', 'Energy drift E + W - E0', 'Angular momentum L_z', 'Energy in the spring vibrations', ...(isTop(id) ? ['Tilt of the axis', 'Precession angle'] : [])];
  assert.deepEqual(titles, want, `${where}: plots on the page`);
  const theory = theoryLines(id);
  for (const p of plots) {
    const colours = p.series.map((s) => s.color);
    assert.equal(new Set(colours).size, colours.length, `${where} ${p.title}: every series needs its own colour`);
    for (const s of p.series) {
      const name = `${where} "${p.title}" / "${s.label}"`;
      let expectData = true;
      if (/compare/.test(s.label)) expectData = comparing;
      if (s.label in theory) expectData = theory[s.label];
      assert.equal(s.finite > 0, expectData, `${name}: ${expectData ? 'has no data' : 'has data but should be absent'}`);
      if (!expectData) { assert.equal(s.drawn, false, `${name}: absent but drawn`); continue; }
      if (s.zero && p.title === 'Energy') { assert.match(p.readout, new RegExp(`${s.label.replace(/[+]/g, '\\+')}: = 0`), `${name}: zero series not marked`); continue; }
      assert.ok(s.drawn, `${name}: has data but is not drawn`);
      const need = Math.max(5, Math.floor((s.dashed ? 0.3 : 0.4) * s.spanFraction * p.width));
      assert.ok(s.columns >= need, `${name}: its colour ${s.color} is in ${s.columns} of ${p.width} pixel columns, want >= ${need}`);
    }
  }
  return plots;
}

async function checkNumbers(page, id, where) {
  const text = teacherText(id);
  for (const w of WATCH[id] ?? []) {
    assert.ok(text.includes(w.quote), `${id}: teacher.md no longer says "${w.quote}" (update WATCH)`);
    if (w.el) {
      const shown = (await page.locator(w.el).isVisible()) ? await page.locator(w.el).innerText() : '';
      assert.ok(shown.includes(w.text), `${where}: "${w.text}" (teacher.md: "${w.quote}") not visible in ${w.el}: "${shown}"`);
      continue;
    }
    const ro = await readout(page, w.plot);
    const esc = w.series.replace(/[[\]]/g, '\\$&');
    const m = new RegExp(`${esc}: (-?[\\d.e+-]+)(?: \\(min (-?[\\d.e+-]+), max (-?[\\d.e+-]+)\\))?`).exec(ro);
    assert.ok(m, `${where}: no readout of "${w.series}" visible under "${w.plot}": "${ro}"`);
    const got = { last: Number(m[1]), min: Number(m[2] ?? m[1]), max: Number(m[3] ?? m[1]) };
    for (const k of ['min', 'max', 'last']) {
      if (w[k] === undefined) continue;
      const tol = halfUnit(w[k]);
      assert.ok(Math.abs(got[k] - Number(w[k])) <= tol, `${where}: ${w.series} ${k} shows ${got[k]}, teacher.md says ${w[k]} (+-${tol}): "${ro}"`);
    }
  }
}

/// The body's projected 3D bounding box lies inside the view's canvas (waits up to `ms` for the
/// view to glide there).
async function checkInView(page, where, ms = 10000) {
  try {
    await page.waitForFunction(() => {
      const b = window.hooke.view.projectedBox();
      return b && !b.behind && b.left >= b.canvas.left && b.right <= b.canvas.right && b.top >= b.canvas.top && b.bottom <= b.canvas.bottom;
    }, null, { timeout: ms, polling: 100 });
  } catch {
    const b = await page.evaluate(() => window.hooke.view.projectedBox());
    assert.fail(`${where}: the body is not inside the view: box ${JSON.stringify(b)}`);
  }
}

/// Advance the main session to simulated time `t` with `step` messages (each at most max_step_n).
async function stepTo(page, t) {
  for (let k = 0; k < 20; k++) {
    const st = await page.evaluate(() => ({ t: window.hooke.client.frame.t, dt: window.hooke.client.model.dt, steps: window.hooke.client.frame.named.steps }));
    if (st.t >= t - 0.5 * st.dt) return;
    const n = Math.min(50000, Math.ceil((t - st.t) / st.dt));
    await page.evaluate((n) => window.hooke.client.send({ type: 'step', n }), n);
    await until(page, (s) => window.hooke.client.frame.named.steps > s, st.steps, `${n} steps`, 30000);
  }
  throw new Error(`could not step to t = ${t}`);
}

// Server mode runs the same core behind a WebSocket: it checks the transport, so it plays the lessons
// whose frames take the paths that differ (a rigid body swinging, a spinning top, floor contact, the
// advisor's rewind, the explicit-Euler monitor) and leaves the other nine to local mode, which plays
// every lesson. HOOKE_WEB_ALL_LESSONS=1 plays all of them in server mode too.
const SERVER_LESSONS = /^(01|02|05|08|11)-/;
const serverLessons = process.env.HOOKE_WEB_ALL_LESSONS === '1' ? lessons : lessons.filter((id) => SERVER_LESSONS.test(id));

async function seenByUser(base, mode, t) {
  for (const id of mode === 'server' ? serverLessons : lessons) {
    await t.test(`${mode}: ${id}`, async () => {
      const where = `${mode} ${id}`;
      const page = await open(`${base}?lesson=${encodeURIComponent(id)}&play=1${mode === 'server' ? '&run=server' : ''}`, { staticHost: mode === 'local' });
      assert.equal(await page.evaluate(() => window.hooke.client.where), mode === 'server' ? 'server' : 'worker');
      await until(page, () => window.hooke.client.frame, null, 'the first frame');
      await checkInView(page, `${where} at the start`);
      if (/stab|blow/i.test(id)) {
        // blows up at once on purpose; the numbers of the advisor's message are what to watch
        await until(page, () => /rewound/.test(document.getElementById('rewind-msg').textContent), null, 'the rewind', 20000);
        await checkNumbers(page, id, where);
        await page.click('#use-stable');
        await until(page, () => document.getElementById('blowup').hidden, null, 'the stable dt');
        // start over with the stable dt: the rewound state still carries the instability's 4 J
        // spring-energy spike, which would flatten every other line of the energy plot
        await page.click('#reset');
        await until(page, () => window.hooke.client.frame.named.steps === 0, null, 'the reset');
        await page.click('#play');
      }
      if (/euler-gains-energy/.test(id)) {
        // explicit Euler gains energy until the monitor stops it (about 1 s); then, as the lesson
        // says, the student switches to symplectic Euler and plays again from the start
        await until(page, () => !document.getElementById('blowup').hidden && /explicit/i.test(document.getElementById('blowup-msg').textContent), null, 'the monitor stopping explicit Euler', 40000);
        await checkNumbers(page, id, where);
        await page.selectOption('#integrator', 'symplectic_euler');
        await until(page, () => window.hooke.client.model.integrator === 'symplectic_euler', null, 'the integrator switch');
        await page.click('#reset');
        await until(page, () => window.hooke.client.frame.diag[22] === 0, null, 'the reset');
        await page.click('#play');
      }
      await until(page, (s) => window.hooke.client.frame.t >= s, PLAY_S, `t >= ${PLAY_S} s`, 40000);
      await page.waitForTimeout(300); // one plot redraw (every 100 ms)
      const px = await litPixels(page);
      assert.ok(px.lit > px.total * 0.005, `${where}: the 3D view looks blank (${px.lit} lit of ${px.total} pixels)`);
      await page.screenshot({ path: join(shots, `seen-${mode}-${id}.png`) });
      await page.locator('#plots').screenshot({ path: join(shots, `seen-${mode}-${id}-plots.png`) });
      await checkPlots(page, id, false, `${where}, no comparison`);
      if (!/stab|blow|euler-gains-energy/i.test(id)) await checkNumbers(page, id, where);
      // comparison on: the compared integrator's drift and L_z join their plots
      await page.locator('#compare-on').check(); // (page.check is this file's console-error check)
      await until(page, () => window.hooke.plots.drift.cols[2].filter(Number.isFinite).length >= 15, null, 'compared rows', 45000)
        .catch(async (e) => {
          const c = await page.evaluate(() => ({ on: document.getElementById('compare-on').checked, status: window.hooke.compare?.status, t: window.hooke.compare?.frame?.t, events: window.hooke.compare?.events.map((x) => x.type), main: window.hooke.client.status }));
          throw new Error(`${e.message}: compare ${JSON.stringify(c)}`);
        });
      await page.waitForTimeout(300);
      await page.locator('#plots').screenshot({ path: join(shots, `seen-${mode}-${id}-compare-plots.png`) });
      await checkPlots(page, id, true, `${where}, comparison on`);
      await page.locator('#compare-on').uncheck();
      await stepTo(page, LATER_S);
      await checkInView(page, `${where} after ${LATER_S} s`);
      await page.screenshot({ path: join(shots, `seen-${mode}-${id}-${LATER_S}s.png`) });
      assert.deepEqual(page.check(), [], `${where}: console errors`);
      await page.close();
    });
  }
}

test('what a user sees, local mode: plots draw every series, the numbers to watch, the body in view', async (t) => {
  assert.ok(lessons.length > 0, `no lessons in ${lessonsDir}`);
  await seenByUser(web.url, 'local', t);
});

test('what a user sees, server mode', { skip: !haveServer && 'no hooke-server built' }, async (t) => {
  const srv = await startServer();
  try { await seenByUser(srv.url, 'server', t); } finally { await srv.stop(); }
});

test('screenshots of the top and the cube after 10 s at three window sizes', async () => {
  // One page per lesson, played to t = 10 s once and then shown at each window size (the view and
  // the plots follow the window).
  for (const id of lessons.filter((l) => /cube|^02-top/.test(l))) {
    const page = await open(`${web.url}?lesson=${encodeURIComponent(id)}`);
    await page.fill('#rate', '4');
    await page.locator('#rate').dispatchEvent('change');
    await page.click('#play');
    await until(page, () => window.hooke.client.frame.t >= 10, null, 't >= 10 s', 40000);
    await page.click('#play');
    for (const [w, h] of [[1400, 850], [1024, 700], [1920, 1080]]) {
      await page.setViewportSize({ width: w, height: h });
      await page.waitForTimeout(300);  // the resize, then a plot redraw (every 100 ms)
      await page.screenshot({ path: join(shots, `${id}-10s-${w}x${h}.png`) });
      const plotBoxes = page.locator('#plots .plot');
      for (let k = 0; k < await plotBoxes.count(); k++) await plotBoxes.nth(k).screenshot({ path: join(shots, `${id}-10s-${w}x${h}-plot${k}.png`) });
      await checkPlots(page, id, false, `${id} ${w}x${h}`);
      await checkInView(page, `${id} ${w}x${h} after 10 s`);
    }
    assert.deepEqual(page.check(), []);
    await page.close();
  }
});
