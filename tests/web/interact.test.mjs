// Browser tests of the hands-on tools (web/src/drag.ts, tools.ts, scrubber.ts) in Debian's
// Chromium: one page, many checks. A real pointer drag grabs a particle (the energy plot's E + W
// rises by the hand's work, E + W - reference stays the drift, after release E + W is conserved
// again), a bulk k x 4 on all springs doubles the advisor's omega_max, the period readout of a
// mass on a spring matches 2 pi sqrt(m/k), step and rate buttons, scrub back 5 s and resume
// bit-identically, named snapshots, build (add, connect, delete), plane edits, the stopwatch, and
// every control focusable with a visible label; a keyboard drag (G, arrows, Escape, announced);
// rate presets and steps reaching the comparison session; the stroboscope on the spinning top.
// Run: node --test --test-concurrency=1 tests/web/interact.test.mjs
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { openPage, startSite, until as untilIn } from './browser.mjs';

const site = process.env.HOOKE_SITE;
const shots = process.env.HOOKE_SHOTS ?? join(site, '..', 'screenshots');
mkdirSync(shots, { recursive: true });

let web, browser;
before(async () => {
  ({ web, browser } = await startSite());
});
after(async () => { await browser?.close(); await web?.close(); });

/// browser.mjs's until, with the session's last events in the message when it times out.
async function until(page, fn, arg, what, timeout = 20000) {
  try {
    return await untilIn(page, fn, arg, what, timeout, 50);
  } catch (e) {
    const last = await page.evaluate(() => window.hooke?.client?.events.slice(-4).map((x) => JSON.stringify(x).slice(0, 300))).catch(() => []);
    throw new Error(`${e.message}; the session's last events: ${last.join(' | ')}`);
  }
}
const named = (page) => page.evaluate(() => ({ ...window.hooke.client.frame.named, t: window.hooke.client.frame.t, hash: window.hooke.client.frame.hash.toString(), seq: window.hooke.client.frame.seq }));
/// Send a step message and wait for its frame (t moved by n dt).
async function step(page, n) {
  const t0 = await page.evaluate(() => window.hooke.client.frame.t);
  await page.evaluate((k) => window.hooke.client.send({ type: 'step', n: k }), n);
  await until(page, (t) => window.hooke.client.frame.t > t && window.hooke.client.status === 'paused', t0, `${n} steps`);
}
/// A mass on a spring (PHYSICS.md's linear oscillator): anchor pinned at the origin, mass m on the x
/// axis at 1 + x0, rest length 1, no gravity, RK4 at dt = 1e-3.
const springMass = (k, m) => ({
  name: 'mass on a spring', gravity: [0, 0, 0], integrator: { name: 'rk4', dt: 1e-3 },
  particles: [{ id: 'anchor', x: [0, 0, 0], m: 1, pinned: true }, { id: 'mass', x: [1.05, 0, 0], m }],
  springs: [{ a: 'anchor', b: 'mass', k, rest: 1 }],
});
async function loadScene(page, scene) {
  // a new "loaded" event makes a new model object (revisions restart at each load: no identity)
  await page.evaluate((s) => { window.__before = window.hooke.client.model; window.hooke.client.send({ type: 'load', scene: s }); }, scene);
  await until(page, () => window.hooke.client.model && window.hooke.client.model !== window.__before && window.hooke.client.model.reason === 'load'
    && window.hooke.client.frame?.n === window.hooke.client.model.ids.length && window.hooke.client.frame.t === 0, null, 'the scene');
}

test('hands on: drag, bulk edit, period readout, steps and rates, scrub and resume, snapshots, build, planes, keyboard', async () => {
  const t0 = Date.now();
  const { page, errors } = await openPage(browser.context, `${web.url}?lesson=01-cube-pendulum`);
  await until(page, () => window.hooke?.client?.model && window.hooke.client.frame && window.hooke.client.advisor, null, 'the first lesson');

  // ---- every control of the hands-on panel: focusable, with a visible label ----
  const unlabeled = await page.evaluate(() => [...document.querySelectorAll('#hands-on button, #hands-on input, #hands-on select')]
    .filter((e) => e.tabIndex < 0 || !((e.tagName === 'BUTTON' && e.textContent.trim()) || e.closest('label')?.textContent.trim() || e.getAttribute('aria-label')))
    .map((e) => e.id || e.outerHTML.slice(0, 60)));
  assert.deepEqual(unlabeled, [], 'every control is focusable and labelled');

  // ---- 1. drag with the pointer: grab a free particle, pull, release ----
  // pressed on the body at rest (where the test sees it is where it is drawn), pulled while it runs
  const before = await named(page);
  const target = await page.evaluate(() => {
    const m = window.hooke.client.model;
    const i = m.pinned.findIndex((p) => !p);
    return { i, s: window.hooke.view.screenOf(i) };
  });
  await page.mouse.move(target.s.x, target.s.y);
  await page.mouse.down();
  for (let k = 1; k <= 3; k++) { await page.mouse.move(target.s.x + 8 * k, target.s.y - 5 * k); await page.waitForTimeout(40); }
  await until(page, () => window.hooke.client.events.some((e) => e.type === 'drag' && e.action === 'grab'), null, 'the grab');
  await page.evaluate(() => window.hooke.client.send({ type: 'play' }));
  await until(page, () => window.hooke.client.status === 'playing', null, 'playing');
  for (let k = 4; k <= 12; k++) { await page.mouse.move(target.s.x + 8 * k, target.s.y - 5 * k); await page.waitForTimeout(40); }
  await page.waitForTimeout(600);
  const during = await named(page);
  assert.ok(during.drag > 0, `the drag spring holds energy: ${during.drag}`);
  assert.ok(Math.abs(during.work) > 1e-6, `the hand did work: ${during.work}`);
  // the lesson's own integration drift goes on (1e-5 J here); the hand's work is not in it
  assert.ok(Math.abs(during.drift - before.drift) < 1e-3 * Math.abs(during.work), `E + W - reference stays the drift while dragging: ${before.drift} -> ${during.drift}, work ${during.work}`);
  await page.mouse.up();
  await until(page, () => window.hooke.client.events.some((e) => e.type === 'drag' && e.action === 'release'), null, 'the release');
  await until(page, () => window.hooke.client.frame.named.drag === 0, null, 'the drag spring gone');
  const released = await named(page);
  await page.waitForTimeout(800);
  const later = await named(page);
  assert.ok(later.t > released.t, 'the run goes on');
  assert.equal(later.work, released.work, 'no more work after the release');
  assert.ok(Math.abs(later.total - released.total) < 1e-5 * Math.max(1, Math.abs(released.total)), `E + W conserved after release: ${released.total} -> ${later.total}`);
  // the energy plot's E + W line shows the work: it moved by the hand's work (less the drag spring's own energy at the end, 0)
  const plotted = await page.evaluate(() => { const e = window.hooke.plots.energy; const c = e.cols[e.names.indexOf('E + W')]; return { first: c.find(Number.isFinite), last: c[c.length - 1] }; });
  assert.ok(Math.abs((plotted.last - plotted.first) - later.work) < 1e-4 * Math.max(1, Math.abs(later.work)), `E + W in the plot moved by the work: ${plotted.first} -> ${plotted.last}, work ${later.work}`);
  const workText = await page.locator('#readout-work').innerText();
  assert.match(workText, /work by the hand -?[0-9.e+-]+ J/, workText);
  await page.click('#play');  // pause
  await until(page, () => window.hooke.client.status === 'paused', null, 'paused');
  await page.screenshot({ path: join(shots, 'interact-drag.png') });

  // ---- 1b. drag from the keyboard: select a particle, G grabs, arrows pull in the view plane ----
  const free = await page.evaluate(() => window.hooke.client.model.pinned.findIndex((p) => !p));
  await page.focus('#model-pick');
  await page.selectOption('#model-pick', `p${free}`);
  await page.uncheck('#follow');  // the camera holds still: the view plane is the one of the grab
  await page.waitForTimeout(400);  // a glide under way ends (350 ms)
  await page.focus('#view canvas');
  const cam0 = await page.evaluate(() => window.hooke.view.parts.camera.position.toArray());
  const spokenBefore = await page.evaluate(() => window.hooke.a11y.spoken.length);
  await page.keyboard.press('g');
  await until(page, (id) => window.hooke.client.events.some((e) => e.type === 'drag' && e.action === 'grab' && e.particle === id)
    && window.hooke.handsOn.drag.active, await page.evaluate((i) => window.hooke.client.model.ids[i], free), 'the keyboard grab');
  for (let k = 0; k < 3; k++) await page.keyboard.press('ArrowRight');
  for (let k = 0; k < 2; k++) await page.keyboard.press('Shift+ArrowUp');
  await page.keyboard.press('PageUp');
  // the spring's end moved 3 steps right, 2 fine steps (a tenth) up, 1 step toward the viewer
  const pulled = await page.evaluate(() => {
    // from where the keys grabbed it (the particle's drawn position then)
    const v = window.hooke.view.parts, a = window.hooke.handsOn.drag.active, s = window.hooke.handsOn.keyDrag.start;
    const dir = v.camera.getWorldDirection(a.target.clone());
    const right = dir.clone().cross(v.camera.up).normalize(), up = right.clone().cross(dir).normalize();
    const d = a.target.clone().sub(s);
    return { right: d.dot(right), up: d.dot(up), toward: -d.dot(dir), step: 0.05 * v.sceneSize };
  });
  const near = (a, b) => Math.abs(a - b) < 1e-9;
  assert.ok(near(pulled.right, 3 * pulled.step) && near(pulled.up, 0.2 * pulled.step) && near(pulled.toward, pulled.step),
    `target moved ${JSON.stringify(pulled)}`);
  // (to rounding: the orbit controls' update, run with each drawing, moves the camera by ~1e-14;
  // an arrow that turned the view would move it by a step, 0.05 of the scene's size)
  const cam1 = await page.evaluate(() => window.hooke.view.parts.camera.position.toArray());
  assert.ok(cam1.every((x, i) => Math.abs(x - cam0[i]) <= 1e-9 * pulled.step), `the arrows pulled, they did not turn the view: camera ${cam0} -> ${cam1}`);
  await page.waitForTimeout(100);  // the last "drag" (at most one every 33 ms) has gone out
  await step(page, 1);
  // the core's drag spring holds k |x - target|^2 / 2 for the target the keys set
  const held = await page.evaluate(() => {
    const c = window.hooke.client, a = window.hooke.handsOn.drag.active, x = c.frame.positions, i = a.index;
    const k = c.events.filter((e) => e.type === 'drag' && e.action === 'grab').at(-1).k;
    const d2 = (x[3 * i] - a.target.x) ** 2 + (x[3 * i + 1] - a.target.y) ** 2 + (x[3 * i + 2] - a.target.z) ** 2;
    return { expect: 0.5 * k * d2, got: c.frame.named.drag };
  });
  assert.ok(Math.abs(held.got - held.expect) < 1e-4 * held.expect, `drag spring energy ${held.got} vs k |x - target|^2 / 2 = ${held.expect}`);
  await page.keyboard.press('Escape');
  await until(page, (n) => window.hooke.client.events.filter((e) => e.type === 'drag' && e.action === 'release').length > n, 1, 'the keyboard release');
  // up to the release's (the pull is read out with it, or before it once the keys rested 400 ms)
  const said = await until(page, (n) => window.hooke.a11y.spoken.slice(n).some((x) => /released particle/.test(x)) && window.hooke.a11y.spoken.slice(n), spokenBefore, 'the announcements');
  assert.ok(said.some((x) => /grabbed particle \S+: the arrow keys/.test(x)), said.join(' | '));
  assert.ok(said.some((x) => /pulled [\d.e-]+ m from where it was grabbed/.test(x)), said.join(' | '));
  assert.ok(said.some((x) => /released particle/.test(x)), said.join(' | '));
  assert.match(await page.locator('#help-grab').innerText(), /G, ← → ↑ ↓[\s\S]*G \(or Enter on the 3D view\) grabs it/);
  await page.selectOption('#model-pick', '');
  await page.check('#follow');

  // ---- 2. bulk edit from the keyboard: all springs, k x 4 -> omega_max x 2 ----
  // the advisor linearises at the current state: ask it at the paused state, so both values are at one state
  await page.evaluate(() => { window.__adv = window.hooke.client.advisor; window.hooke.client.send({ type: 'advise' }); });
  await until(page, () => window.hooke.client.advisor !== window.__adv, null, 'the advisor at the paused state');
  const w0 = await page.evaluate(() => window.hooke.client.advisor.omega_max);
  await page.focus('#sel-all-springs');
  await page.keyboard.press('Enter');
  assert.match(await page.locator('#sel-text').innerText(), /28 springs/);
  await page.fill('#bulk-kfactor', '4');
  await page.focus('#bulk-scale-k');
  await page.keyboard.press('Space');
  // sqrt(4): the springs' own stiffness scales by 4; the geometric stiffness of their tension (set
  // by the motion, not by k) does not, a share of the order of the strain: the tolerance
  const strain = await page.evaluate(() => window.hooke.client.frame.named.max_strain);
  await until(page, ({ w, tol }) => Math.abs(window.hooke.client.advisor.omega_max / w - 2) < tol, { w: w0, tol: 1e-9 + 2 * Math.abs(strain) }, 'omega_max doubled');
  await page.click('#sel-clear');

  // ---- 3. the period readout of a mass on a spring: 2 pi sqrt(m/k) to 1e-4 ----
  const k = 40, m = 0.25, T = 2 * Math.PI * Math.sqrt(m / k);
  await loadScene(page, springMass(k, m));
  await step(page, 8000);
  const periodText = await page.locator('#readout-period').innerText();
  const shown = Number(periodText.match(/period ([0-9.e+-]+) s/)[1]);
  assert.ok(Math.abs(shown - T) / T < 1e-4, `period readout ${periodText} vs 2 pi sqrt(m/k) = ${T}`);
  assert.match(await page.locator('#view-readouts').innerText(), /T = [0-9.]+ s/);
  // step buttons: one period, 10 ms, one frame (in steps of dt = 1 ms)
  let t = (await named(page)).t;
  await page.click('#step-period');
  await until(page, (x) => window.hooke.client.frame.t > x, t, 'step one period');
  const afterPeriod = (await named(page)).t;
  assert.ok(Math.abs(afterPeriod - t - Math.round(T / 1e-3) * 1e-3) < 1e-9, `one period: ${afterPeriod - t}`);
  t = afterPeriod;
  await page.click('#step-10ms');
  await until(page, (x) => window.hooke.client.frame.t > x, t, 'step 10 ms');
  assert.ok(Math.abs((await named(page)).t - t - 0.01) < 1e-9);
  // stopwatch over a frame step (simulated time)
  await page.click('#stopwatch-toggle');
  t = (await named(page)).t;
  await page.click('#step-frame');
  await until(page, (x) => window.hooke.client.frame.t > x, t, 'step one frame');
  await page.click('#stopwatch-toggle');
  const dtFrame = (await named(page)).t - t;
  assert.ok(Math.abs(dtFrame - 0.033) < 1e-9, `a frame is round(1/30 / dt) steps: ${dtFrame}`);
  assert.match(await page.locator('#view-readouts').innerText(), new RegExp(`stopwatch ${dtFrame.toFixed(3)} s`));
  // rate presets (keyboard)
  await page.focus('#rate-1-10');
  await page.keyboard.press('Enter');
  await until(page, () => window.hooke.client.rate === 0.1, null, 'rate 1/10');
  await page.click('#rate-1-100');
  await until(page, () => window.hooke.client.rate === 0.01, null, 'rate 1/100');
  // the comparison session runs at the same rate and takes the same steps
  await page.check('#compare-on');
  await until(page, () => window.hooke.compare?.model && window.hooke.compare.frame?.n === window.hooke.compare.model.ids.length, null, 'the comparison session');
  await page.click('#rate-1-2');
  await until(page, () => window.hooke.client.rate === 0.5 && window.hooke.compare.rate === 0.5, null, 'rate 1/2 in both sessions');
  const ct = await page.evaluate(() => [window.hooke.client.frame.t, window.hooke.compare.frame.t]);
  await page.click('#step-10ms');
  await until(page, (x) => window.hooke.client.frame.t > x[0] && window.hooke.compare.frame.t > x[1], ct, 'both stepped 10 ms');
  const ct2 = await page.evaluate(() => [window.hooke.client.frame.t, window.hooke.compare.frame.t]);
  assert.ok(Math.abs(ct2[0] - ct[0] - 0.01) < 1e-9 && Math.abs(ct2[1] - ct[1] - 0.01) < 1e-9, `both stepped 10 ms: ${ct} -> ${ct2}`);
  await page.click('#rate-1');
  await until(page, () => window.hooke.client.rate === 1 && window.hooke.compare.rate === 1, null, 'rate 1 in both');
  await page.uncheck('#compare-on');
  await until(page, () => window.hooke.compare === null, null, 'the comparison stopped');

  // ---- 4. scrub back 5 s and resume: bit-identical to a run that never went back ----
  await page.evaluate(() => window.hooke.client.send({ type: 'set_rate', rate: 5 }));
  await loadScene(page, springMass(k, m));
  await page.evaluate(() => window.hooke.client.send({ type: 'play' }));
  await until(page, () => window.hooke.client.frame.t > 7, null, '7 s of simulated time', 30000);
  await page.evaluate(() => window.hooke.client.send({ type: 'pause' }));
  await until(page, () => window.hooke.client.status === 'paused', null, 'paused');
  const end = await named(page);
  assert.ok(end.history_t0 === 0 && end.history_t1 > end.t - 0.5, `history ${end.history_t0} .. ${end.history_t1} at t = ${end.t}`);
  // the slider: set near the goal, then one arrow key press (the keyboard moves it by its step, 10 ms)
  await page.evaluate((x) => { const s = document.querySelector('#scrub'); s.value = String(x); s.dispatchEvent(new Event('input')); }, end.t - 5 + 0.01);
  await page.focus('#scrub');
  await page.keyboard.press('ArrowLeft');
  await until(page, (x) => Math.abs(window.hooke.client.frame.t - x) < 0.2 && window.hooke.client.status === 'paused', end.t - 5, 'the seek');
  await page.waitForTimeout(300);  // the last seek of the slider's moves has arrived
  const back = await named(page);
  const N = 1500;
  await step(page, N);
  const resumed = await named(page);
  // the uninterrupted run: load, round(t/dt) steps, then N
  await loadScene(page, springMass(k, m));
  await step(page, Math.round(back.t / 1e-3));
  assert.equal((await named(page)).hash, back.hash, 'the stored state is the run\'s state at that time');
  await step(page, N);
  assert.equal((await named(page)).hash, resumed.hash, 'resumed run == uninterrupted run (state hash)');

  // ---- 5. named snapshots ----
  await page.fill('#snap-name', 'A');
  const tA = (await named(page)).t;
  await page.click('#snap-save');
  await until(page, () => [...document.querySelectorAll('.snap-restore')].some((b) => b.textContent === 'Restore A'), null, 'the snapshot button');
  await step(page, 500);
  await page.locator('.snap-restore', { hasText: 'Restore A' }).click();
  await until(page, (x) => window.hooke.client.frame.t === x, tA, 'the restore');

  // ---- 6. build: add a particle where I click, connect two, delete ----
  // (the model keeps pinned particles last: the added particle is the one not named mass or anchor)
  const count = await page.evaluate(() => window.hooke.client.model.ids.length);
  await page.check('#build-add');
  const box = await page.locator('#view canvas').boundingBox();
  await page.mouse.click(box.x + box.width * 0.5, box.y + box.height * 0.3);
  await until(page, (n) => window.hooke.client.model.ids.length === n + 1, count, 'the added particle');
  await page.uncheck('#build-add');
  await page.evaluate(() => { const h = window.hooke.handsOn; h.selParticles.clear(); h.selParticles.add(window.hooke.client.model.ids.indexOf('mass')); h.selParticles.add(window.hooke.client.model.ids.findIndex((id) => id !== 'mass' && id !== 'anchor')); });
  const springs = await page.evaluate(() => window.hooke.client.model.springs.length);
  await page.fill('#build-k', '500');
  await page.click('#build-connect');
  await until(page, (n) => window.hooke.client.model.springs.length === n + 1, springs, 'the new spring');
  await page.evaluate(() => { const h = window.hooke.handsOn; h.selParticles.clear(); h.selParticles.add(window.hooke.client.model.ids.findIndex((id) => id !== 'mass' && id !== 'anchor')); });
  await page.click('#build-delete');
  await until(page, (n) => window.hooke.client.model.ids.length === n && window.hooke.client.model.springs.length === 1, count, 'the delete');

  // ---- 7. plane edits on a lesson with a floor ----
  await page.evaluate(() => window.hooke.loadLesson('05-irregular-object'));
  await until(page, () => window.hooke.client.model?.planes.length > 0 && !document.querySelector('#plane-apply').disabled, null, 'a floor');
  await page.fill('#plane-friction', '0.7');
  await page.fill('#plane-damping', '3');
  await page.click('#plane-apply');
  await until(page, () => window.hooke.client.model.planes[0].friction === 0.7 && window.hooke.client.model.planes[0].damping === 3, null, 'the plane edit');
  await page.fill('#plane-normal', '0, 0, 0');
  await page.click('#plane-apply');
  await until(page, () => window.hooke.client.events.some((e) => e.type === 'error' && e.pointer === '/edit/normal'), null, 'the refused normal');

  // ---- 8. the stroboscope on the spinning top: the ring stands still, the precession shows ----
  await page.evaluate(() => window.hooke.loadLesson('02-top'));
  await until(page, () => window.hooke.client.model?.source?.lesson === '02-top' && window.hooke.client.frame?.n === window.hooke.client.model.ids.length
    && Number.isFinite(window.hooke.client.frame.named.spin), null, 'the top');
  await page.evaluate(() => window.hooke.client.send({ type: 'set_rate', rate: 1 }));
  /// What the view draws, image by image while playing: for each new image, the angle of ring
  /// particle r0 about the figure axis from the line of nodes (psi), the axis' azimuth (phi) and
  /// tilt (theta), all from the drawn positions; `key` picks when an image counts as new.
  const watchRing = (key, images) => page.evaluate(async ({ key, images }) => {
    const h = window.hooke, m = h.client.model, r0 = m.ids.indexOf('r0'), iv = m.roles.pivot, ia = m.roles.axis;
    const out = [];
    let last = null;
    while (out.length < images) {
      await new Promise((r) => requestAnimationFrame(r));
      const f = h.client.frame, x = h.view.parts.positions;
      const k = key === 'strobe' ? f.named.strobe_t : f.seq;
      if (k === last || !x || !Number.isFinite(k)) continue;
      last = k;
      const p = (i) => [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
      const [v, a, q] = [p(iv), p(ia), p(r0)];
      const e = a.map((c, j) => c - v[j]), le = Math.hypot(...e), e3 = e.map((c) => c / le);
      const nodes = [-e3[1], e3[0], 0], ln = Math.hypot(...nodes), n = nodes.map((c) => c / ln);
      const w = [e3[1] * n[2] - e3[2] * n[1], e3[2] * n[0] - e3[0] * n[2], e3[0] * n[1] - e3[1] * n[0]];  // e3 x n
      const r = q.map((c, j) => c - v[j]);
      out.push({ t: key === 'strobe' ? f.named.strobe_t : f.t, psi: Math.atan2(r[0] * w[0] + r[1] * w[1] + r[2] * w[2], r[0] * n[0] + r[1] * n[1] + r[2] * n[2]),
        phi: Math.atan2(e3[1], e3[0]), theta: Math.acos(e3[2]), spin: f.named.spin, text: document.getElementById('strobe-readout').textContent });
    }
    return out;
  }, { key, images });
  const wrap = (x) => Math.atan2(Math.sin(x), Math.cos(x));
  /// Each image's turn of the ring about its axis, less what the precession alone turns it by
  /// (Euler: omega3 = psi' + phi' cos theta, so over one spin period 2 pi / omega3 the ring's psi
  /// turns by 2 pi - delta phi cos theta): 0 when the images are one spin period apart.
  const residuals = (s) => s.slice(1).map((b, k) => { const a = s[k];
    return Math.abs(wrap(b.psi - a.psi + wrap(b.phi - a.phi) * Math.cos(0.5 * (a.theta + b.theta)))); });
  await page.click('#play');
  const plain = await watchRing('seq', 16);
  await page.focus('#strobe-on');
  await page.keyboard.press('Space');
  await until(page, () => Number.isFinite(window.hooke.client.frame.named.strobe_t), null, 'the first flash');
  const flashes = await watchRing('strobe', 10);
  await page.click('#play');
  const rPlain = residuals(plain), rFlash = residuals(flashes);
  const mean = (a) => a.reduce((x, y) => x + y, 0) / a.length;
  console.log(`# stroboscope: ring turn per image beyond the precession's, without ${mean(rPlain).toFixed(3)} rad (max ${Math.max(...rPlain).toFixed(3)}), `
    + `with ${mean(rFlash).toFixed(4)} rad (max ${Math.max(...rFlash).toFixed(4)}); flash gaps ${flashes.slice(1).map((b, k) => (b.t - flashes[k].t).toFixed(5)).join(' ')} s`);
  // the flash is at the step nearest to each spin period: omega3 dt / 2 = 0.006 rad, plus the springs' give
  assert.ok(Math.max(...rFlash) < 0.03, `with the stroboscope the ring stands still: ${rFlash}`);
  assert.ok(mean(rPlain) > 10 * Math.max(...rFlash), `without it the ring jumps between images: ${rPlain}`);
  // images a whole number of spin periods apart (one, unless the page missed a frame), each
  // flash at the step nearest to its instant (dt = 1.25e-4 s)
  for (let k = 1; k < flashes.length; k++) {
    const gap = flashes[k].t - flashes[k - 1].t, T = 2 * Math.PI / Math.abs(flashes[k - 1].spin);
    assert.ok(Math.round(gap / T) >= 1 && Math.abs(gap - Math.round(gap / T) * T) < 2e-4, `images ${gap} s apart, spin period ${T}`);
  }
  const dPhi = wrap(flashes.at(-1).phi - flashes[0].phi);
  assert.ok(Math.abs(dPhi) > 0.05, `the axis precessed between the flashes shown: ${dPhi} rad`);
  const shownText = flashes.at(-1).text, ms = Number(/flash every spin turn: ([\d.]+) ms of simulated time; showing t = [\d.]+ s/.exec(shownText)?.[1]);
  assert.ok(Math.abs(ms - 2000 * Math.PI / Math.abs(flashes.at(-1).spin)) < 0.05, `${shownText} vs spin ${flashes.at(-1).spin}`);
  await page.focus('#strobe-on');
  await page.keyboard.press('Space');
  await until(page, () => !Number.isFinite(window.hooke.client.frame.named.strobe_t), null, 'the stroboscope off');

  await page.screenshot({ path: join(shots, 'interact.png') });
  const real = errors.filter((e) => !(e.includes('Failed to load resource') && e.includes('404')));
  assert.deepEqual(real, []);
  await page.close();
  console.log(`interact: ${((Date.now() - t0) / 1000).toFixed(1)} s`);
});
