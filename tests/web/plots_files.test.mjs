// Browser checks of the lesson sliders, the plot builder, spin blur, scene files and the server's
// lessons (issue 13 B), in Debian's Chromium through npm playwright-core: one page for the local
// checks, one against a test hooke-server with an extra lesson folder.
// Run: node --test --test-concurrency=1 tests/web/plots_files.test.mjs
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { colourPixels, openPage, startSite, until as untilIn, withoutConfig404 } from './browser.mjs';
import { haveServer, startServer } from './server.mjs';

const src = process.env.HOOKE_SOURCE_DIR;
const site = process.env.HOOKE_SITE;
const tmp = mkdtempSync(join(process.env.TMPDIR ?? '/tmp', 'hooke-plots-files-'));

let web, browser;
before(async () => {
  ({ web, browser } = await startSite());
});
after(async () => { await browser?.close(); await web?.close(); rmSync(tmp, { recursive: true, force: true }); });

const until = (page, fn, arg, what, timeout = 90000) => untilIn(page, fn, arg, what, timeout, 50);

/// Pixel columns of each series' colour in each builder plot (as browser.mjs plotLines does for
/// the fixed plots: a pixel counts when within 36 of the colour, summed over R, G, B).
function builderLines(page) {
  return page.evaluate(() => window.hookeBuilder.plots.map((p) => {
    const a = p.u.bbox, w = Math.floor(a.width), h = Math.floor(a.height);
    const d = p.u.ctx.canvas.getContext('2d').getImageData(Math.round(a.left), Math.round(a.top), w, h).data;
    const series = p.allSeries();
    const rgb = series.map((s) => [1, 3, 5].map((o) => parseInt(s.color.slice(o, o + 2), 16)));
    const cols = series.map(() => new Uint8Array(w));
    for (let y = 0; y < h; y++) for (let x = 0; x < w; x++) {
      const i = 4 * (y * w + x);
      if (d[i + 3] < 96) continue;
      rgb.forEach((c, k) => { if (Math.abs(d[i] - c[0]) + Math.abs(d[i + 1] - c[1]) + Math.abs(d[i + 2] - c[2]) <= 36) cols[k][x] = 1; });
    }
    // uPlot draws the axis labels on the canvas: read the labels it was given
    return { title: p.title, phase: p.phase, width: w, text: `${p.u.axes.map((x) => x.label).join(' | ')}\n${p.box.innerText}`,
      series: series.map((s, k) => ({ label: s.label, columns: cols[k].reduce((n, v) => n + v, 0) })) };
  }));
}

/// Step the session `n` steps at a time to `duration`, collecting (t, tilt, precession) of every frame.
function stepAndSample(page, duration, n) {
  return page.evaluate(async ({ duration, n }) => {
    const c = window.hooke.client;
    const ch = new MessageChannel();
    const yieldNow = () => new Promise((r) => { ch.port1.onmessage = () => r(); ch.port2.postMessage(0); });
    const out = [];
    for (;;) {
      const f = c.frame;
      out.push([f.t, f.named.tilt, f.named.precession]);
      if (f.t >= duration) return out;
      const seq = f.seq;
      c.send({ type: 'step', n });
      while (c.frame.seq === seq) await yieldNow();
    }
  }, { duration, n });
}

/// Mean precession rate between the first and last tilt maxima (one per excursion above the mid
/// level, 10 % hysteresis; parabola through the largest sample and its neighbours).
function meanPrecession(samples) {
  const t = samples.map((s) => s[0]), tilt = samples.map((s) => s[1]), phi = samples.map((s) => s[2]);
  const mn = Math.min(...tilt), mx = Math.max(...tilt), mid = (mn + mx) / 2, eps = 0.1 * (mx - mn);
  const maxima = [];
  let above = tilt[0] > mid, have = false, best = 0;
  for (let i = 0; i < tilt.length; i++) {
    if (!above && tilt[i] > mid + eps) { above = true; have = true; best = i; }
    if (!above) continue;
    if (tilt[i] > tilt[best]) best = i;
    if (tilt[i] < mid - eps) {
      above = false;
      if (have && best > 0 && best + 1 < tilt.length) {
        const den = tilt[best - 1] - 2 * tilt[best] + tilt[best + 1];
        const off = den !== 0 ? (0.5 * (tilt[best - 1] - tilt[best + 1])) / den : 0;
        maxima.push(t[best] + off * (t[best + 1] - t[best]));
      }
      have = false;
    }
  }
  assert.ok(maxima.length >= 2, `only ${maxima.length} tilt maxima`);
  const phiAt = (x) => {
    let i = 1;
    while (i + 1 < t.length && t[i] < x) i++;
    return phi[i - 1] + ((x - t[i - 1]) / (t[i] - t[i - 1])) * (phi[i] - phi[i - 1]);
  };
  const a = maxima[0], b = maxima[maxima.length - 1];
  return (phiAt(b) - phiAt(a)) / (b - a);
}

async function download(page, click) {
  const [d] = await Promise.all([page.waitForEvent('download'), click()]);
  const path = join(tmp, d.suggestedFilename());
  await d.saveAs(path);
  return { path, text: readFileSync(path, 'utf8') };
}

test('sliders, plot builder, spin blur and files on the top (local mode)', async () => {
  const lesson = JSON.parse(readFileSync(join(src, 'lessons/02-top/lesson.json'), 'utf8'));
  const tolerance = lesson.observables.find((o) => o.name === 'mean_precession').tolerance;
  const expected = JSON.parse(readFileSync(join(src, 'lessons/02-top/expected.json'), 'utf8'));
  const { page, errors } = await openPage(browser.context, `${web.url}?lesson=02-top`);
  await until(page, () => window.hooke?.client?.model?.parameters, null, 'the lesson with its parameters');

  // ---- 1. sliders: units and ranges shown; omega typed from the keyboard rebuilds the top ----
  const omegaRow = page.locator('#sliders .slider[data-param="omega"]');
  assert.match(await omegaRow.innerText(), /spin \(omega\) \[rad\/s\] restarts the run/);
  assert.match(await omegaRow.innerText(), /20 … 200 rad\/s/);
  assert.match(await page.locator('#sliders .slider[data-param="k"]').innerText(), /\[N\/m\] live[\s\S]*\(log scale\)/);
  const theoryText = () => page.locator('#lesson-theory [data-observable="mean_precession"] b').innerText();
  assert.equal(Number(await theoryText()), Number(expected.observables.mean_precession.theory.toPrecision(6)));
  await page.locator('#param-omega-value').focus();
  await page.keyboard.press('Control+A');
  await page.keyboard.type('50');
  await page.keyboard.press('Enter');
  await until(page, () => window.hooke.client.model.reason === 'param'
    && window.hooke.client.model.parameters.find((p) => p.name === 'omega').value === 50, null, 'the rebuilt top');
  const theory50 = Number(await theoryText());
  assert.ok(theory50 > 1.5 * expected.observables.mean_precession.theory, `theory at omega 50: ${theory50}`);
  // the range input follows the value (position 1000 * (50 - 20) / 180)
  assert.equal(Number(await page.locator('#param-omega').inputValue()), Math.round((1000 * 30) / 180));
  const t0 = Date.now();
  const samples = await stepAndSample(page, lesson.analysis.duration, 16);
  const measured = meanPrecession(samples);
  console.log(`# omega 50: measured mean precession ${measured} rad/s, theory ${theory50} (shown to 6 digits), `
    + `relative ${(Math.abs(measured - theory50) / theory50).toExponential(2)}, tolerance ${tolerance}; `
    + `${samples.length} frames in ${Date.now() - t0} ms`);
  // the shown theory has 6 digits: its own rounding is below 1e-5 of it
  assert.ok(Math.abs(measured - theory50) / theory50 <= tolerance + 1e-5, `measured ${measured} vs theory ${theory50}`);

  // ---- 2. plot builder: particle, spring and diagnostic series, a phase plot, theory line ----
  await page.locator('#reset').click();
  await until(page, () => window.hooke.client.frame.t === 0, null, 'reset');
  const pick = async (axis, kind, id, q) => {
    await page.selectOption(`#pb-${axis}`, kind);
    if (id) { await page.selectOption(`#pb-${axis}-id`, id); await page.selectOption(`#pb-${axis}-q`, q); }
  };
  await pick('y', 'particle', 'r0', 'z'); await pick('x', 'diag:t');
  await page.selectOption('#pb-into', 'new'); await page.locator('#pb-add').click();
  await pick('y', 'spring', 's0', 'length');
  await page.selectOption('#pb-into', '0'); await page.locator('#pb-add').click();
  await pick('y', 'particle', 'r0', 'vz'); await pick('x', 'particle', 'r0', 'z');
  await page.selectOption('#pb-into', 'new'); await page.locator('#pb-add').click();
  await pick('y', 'diag:precession'); await pick('x', 'diag:t');
  await page.selectOption('#pb-into', 'new');
  await page.locator('#pb-add').focus();
  await page.keyboard.press('Enter');  // the keyboard works the builder too
  await until(page, () => window.hookeBuilder.plots.length === 3 && window.hooke.client.events.some((e) => e.type === 'watching' && e.series.length === 3),
    null, 'three plots and three watched series');
  await page.locator('#play').click();
  await until(page, () => window.hooke.client.frame.t > 1.5, null, '1.5 s of play');
  await page.locator('#play').click();
  await page.waitForTimeout(300);  // a redraw of the plots (every 100 ms)
  // the watched values are the core's state: z of r0 as the frame's (float32) position
  const w = await page.evaluate(() => {
    const c = window.hooke.client, f = c.frame, i = c.model.ids.indexOf('r0');
    const p = window.hookeBuilder.plots[0];
    return { z: f.positions[3 * i + 2], last: p.cols[0][p.cols[0].length - 1], t: f.t, lastT: p.xs[p.xs.length - 1] };
  });
  assert.equal(w.lastT, w.t);
  assert.ok(Math.abs(w.last - w.z) < 1e-6, `watched z ${w.last} vs frame position ${w.z}`);
  const plots = await builderLines(page);
  await page.screenshot({ path: join(site, '..', 'screenshots', 'plot-builder.png'), fullPage: true }).catch(() => {});
  assert.equal(plots.length, 3);
  for (const p of plots) {
    for (const s of p.series) assert.ok(s.columns >= (p.phase ? 8 : 0.3 * p.width), `${p.title}: "${s.label}" drawn in ${s.columns} of ${p.width} columns`);
  }
  assert.deepEqual(plots[0].series.map((s) => s.label), ['z of r0', 'length of spring s0']);
  assert.match(plots[0].text, /\[m\]/);  // axis labels carry units
  assert.match(plots[0].text, /t \[s\]/);
  assert.match(plots[1].text, /z of r0 \[m\]/);
  assert.match(plots[1].text, /vz of r0 \[m\/s\]/);
  assert.deepEqual(plots[2].series.map((s) => s.label), ['precession', 'theory: rigid mean precession']);
  assert.match(plots[2].text, /precession: -?[\d.]+ rad \(min/);  // value readout without hover
  // hover: the values under the pointer
  // (the builder's plots sit below the fold: scroll the first one into view, as a user would)
  await page.evaluate(() => window.hookeBuilder.plots[0].u.over.scrollIntoView({ block: 'center' }));
  const box = await page.evaluate(() => { const r = window.hookeBuilder.plots[0].u.over.getBoundingClientRect(); return { x: r.x, y: r.y, w: r.width, h: r.height }; });
  await page.mouse.move(box.x + box.w * 0.5, box.y + box.h * 0.5);
  await page.waitForTimeout(100);
  assert.match(await page.locator('.custom-plot .hover').first().innerText(), /^t = [\d.]+ s: z of r0 = -?[\d.e-]+ m, length of spring s0 = [\d.e-]+ m$/);

  // ---- 3. spin blur: the option changes what is drawn; the readout gives the spin ----
  await page.locator('#play').click();
  await page.waitForTimeout(600);
  const off = await colourPixels(page, '#7fd4ff');
  await page.locator('#spin-blur').focus();
  await page.keyboard.press('Space');
  await page.waitForTimeout(400);
  const on = await colourPixels(page, '#7fd4ff');
  const spinText = await page.locator('#spin-readout').innerText();
  await page.screenshot({ path: join(site, '..', 'screenshots', 'spin-blur.png') }).catch(() => {});
  await page.locator('#play').click();
  console.log(`# spin blur: ${off} -> ${on} trail-coloured pixels; "${spinText}"`);
  const m = /^spin (-?[\d.]+) rad\/s = ([\d.]+) turns\/s; (\d+)° between frames shown$/.exec(spinText);
  assert.ok(m, spinText);
  // the arcs are as long as the angle swept between two frames shown, which falls as the frame rate
  // rises (104° on CI, about 2.5 pixels per degree): ask for at least one pixel per degree swept
  const deg = Number(m[3]);
  assert.ok(deg >= 10 && on > off + Math.max(50, deg), `spin blur on: ${on} trail pixels, off: ${off}, ${deg}° between frames`);
  assert.ok(Math.abs(Number(m[1]) - 50) < 0.5, `spin ${m[1]} rad/s at omega = 50`);
  assert.ok(Math.abs(Number(m[2]) - Number(m[1]) / (2 * Math.PI)) < 0.01);

  // ---- 4. files: the downloaded scene reopens to the same state, bit for bit ----
  await page.locator('#reset').click();
  await until(page, () => window.hooke.client.frame.t === 0 && window.hooke.client.status === 'paused', null, 'reset');
  const stepHash = () => page.evaluate(async () => {
    const c = window.hooke.client, seq = c.frame.seq;
    c.send({ type: 'step', n: 800 });
    while (c.frame.seq === seq) await new Promise((r) => setTimeout(r, 5));
    return String(c.frame.hash);
  });
  const h0 = await page.evaluate(() => String(window.hooke.client.frame.hash));
  const scene = await download(page, () => page.locator('#download-scene').click());
  const hA = await stepHash();
  assert.equal(JSON.parse(scene.text).particles.length, await page.evaluate(() => window.hooke.client.model.ids.length));
  await page.setInputFiles('#open-scene', scene.path);
  await until(page, () => window.hooke.client.model.source?.scene === true && window.hooke.client.frame.t === 0, null, 'the opened file');
  assert.equal(await page.evaluate(() => String(window.hooke.client.frame.hash)), h0, 'same state hash at t = 0');
  assert.equal(await stepHash(), hA, 'same state hash after 800 steps');
  // a file dropped on the page runs too; a bad one is refused with the core's message
  const cube = readFileSync(join(src, 'lessons/01-cube-pendulum/scene.json'), 'utf8');
  const drop = (text, name) => page.evaluate(({ text, name }) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], name, { type: 'application/json' }));
    document.getElementById('view').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, { text, name });
  await drop(cube, 'cube.json');
  await until(page, () => window.hooke.client.model.ids.length === 8, null, 'the dropped cube');
  await page.locator('#play').click();
  await until(page, () => window.hooke.client.frame.t > 0.6, null, 'the dropped cube runs');
  await page.locator('#play').click();
  await drop(cube.replace('"k": 100000.0', '"k": -1'), 'broken.json');
  await until(page, () => /\/scene\/defaults\/k/.test(document.getElementById('toast').textContent), null, 'the error naming the field');
  assert.equal(await page.evaluate(() => window.hooke.client.model.ids.length), 8, 'the cube still loaded');

  // ---- the CSV: one wide table, units in the header ----
  const csv = await download(page, () => page.locator('#csv').click());
  const rows = csv.text.trim().split('\n');
  const header = rows[0].split(',').map((h) => JSON.parse(h));
  assert.equal(header[0], 't [s]');
  for (const h of ['kinetic [J]', 'E + W [J]', 'L_z [kg m^2/s]', 'spring vibrations [J]']) assert.ok(header.includes(h), `${h} in ${header}`);
  assert.ok(header.every((h) => /\[[^\]]+\]$/.test(h)), 'a unit on every column');
  assert.ok(rows.length > 10);
  let lastT = -Infinity;
  for (const r of rows.slice(1)) {
    const cells = r.split(',');
    assert.equal(cells.length, header.length);
    assert.ok(Number(cells[0]) > lastT, 'one row per time, in time order');
    lastT = Number(cells[0]);
  }
  // (the static server has no /api: the page's api/config probe is a 404)
  assert.deepEqual(errors.filter((e) => !/Failed to load resource.*404/.test(e)), []);
  await page.close();
});

// ---- the server's lessons folder ----

test('a lesson folder the teacher adds to the server appears in the picker and runs', { skip: !haveServer && 'no hooke-server built' }, async () => {
  const lessonsDir = join(tmp, 'lessons');
  cpSync(join(src, 'lessons'), lessonsDir, { recursive: true });
  const srv = await startServer({ teacherKey: 'plots-files-key', lessonsDir, tag: 'plots-files', timeout: 15000 });
  const url = srv.url;
  try {
    // added while the server runs: the teacher's own lesson (the cube, under another title)
    const id = '09-teacher-cube';
    cpSync(join(lessonsDir, '01-cube-pendulum'), join(lessonsDir, id), { recursive: true });
    const meta = JSON.parse(readFileSync(join(lessonsDir, id, 'lesson.json'), 'utf8'));
    meta.id = id;
    meta.title = 'Our own cube';
    writeFileSync(join(lessonsDir, id, 'lesson.json'), JSON.stringify(meta, null, 2));
    writeFileSync(join(lessonsDir, id, 'lesson.md'), '# Our own cube\n\nA lesson this class wrote.\n');
    const { page, errors } = await openPage(browser.context, `${url}?lesson=01-cube-pendulum`);
    await until(page, () => window.hooke?.client?.model, null, 'the first scene');
    await until(page, (id) => [...document.querySelectorAll('#lesson option')].some((o) => o.value === id), id, 'the teacher lesson in the picker');
    assert.equal(await page.locator(`#lesson option[value="${id}"]`).innerText(), 'Our own cube');
    await page.locator('#lesson').focus();
    await page.selectOption('#lesson', id);
    await until(page, (id) => window.hooke.client.model?.source?.lesson === id, id, 'the teacher lesson loaded');
    assert.equal(await page.evaluate(() => window.hooke.client.where), 'server');
    assert.match(await page.locator('#lesson-text').innerText(), /A lesson this class wrote/);
    // its parameters come from its lesson.json, through the server's session
    assert.match(await page.locator('#sliders .slider[data-param="k"]').innerText(), /spring stiffness \(k\) \[N\/m\]/);
    await page.locator('#play').click();
    await until(page, () => window.hooke.client.frame.t > 0.2, null, 'the teacher lesson runs on the server');
    assert.deepEqual(errors.filter((e) => !/api\/config/.test(e)), []);
    await page.close();
  } finally {
    await srv.stop();
  }
});

test('the accuracy dial\'s choice is marked on the speed-vs-accuracy plot, at the report\'s error and cost', async () => {
  const t0 = Date.now();
  const { page, errors } = await openPage(browser.context, `${web.url}?lesson=01-cube-pendulum`);
  await until(page, () => window.hooke?.client?.advisor && window.hookeSweep, null, 'the lesson');
  // the page's accuracy control (measure: position, the default): the scene reloads with "auto"
  await page.selectOption('#accuracy', '1e-4');
  await until(page, () => window.hooke.client.advisor?.auto?.measure === 'position', null, 'the dial\'s choice');
  const tDial = Date.now();
  // a short sweep (Verlet and RK4, two steps each) through the panel's own run, as its button does
  await page.evaluate(async () => window.hookeSweep.run(JSON.stringify(await window.hooke.client.scene()), ['verlet', 'rk4'], 0.2, 2));
  await until(page, () => !window.hookeSweep.running && window.hookeSweep.points.length > 0, null, 'the sweep', 120000);
  const tSweep = Date.now();
  /// Marker pixels (AUTO_COLOUR #ff5ce1 within 40 per channel) within `r` px of (x, y), in the legend
  /// row below the integrators' and, for a line, in the column x over the plot's height.
  const read = () => page.evaluate(() => {
    const s = window.hookeSweep, a = window.hooke.client.advisor.auto, p = s.autoPoint();
    const c = document.querySelector('#sweep-plot'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const hit = (x, y) => { const i = 4 * (y * c.width + x); return Math.abs(d[i] - 0xff) < 40 && Math.abs(d[i + 1] - 0x5c) < 40 && Math.abs(d[i + 2] - 0xe1) < 40; };
    const px = p && s.toPixel(p.evals, p.error ?? 1);
    let near = 0, column = 0, legend = 0;
    if (px) {
      const [x, y] = px.map(Math.round);
      for (let v = y - 8; v <= y + 8; v++) for (let u = x - 8; u <= x + 8; u++) if (u >= 0 && v >= 0 && u < c.width && v < c.height && hit(u, v)) near++;
      for (let v = 0; v < c.height; v++) if (hit(x, v)) column++;
    }
    const names = new Set(s.points.map((q) => q.integrator)).size;
    for (let v = 8 + 13 * names; v < 8 + 13 * (names + 1) + 2; v++) for (let u = c.width - 108; u < c.width; u++) if (hit(u, v)) legend++;
    return { a, p, px, near, column, legend, duration: s.duration, W: c.width, H: c.height, choice: document.querySelector('#accuracy-choice').textContent };
  });
  const r = await read();
  console.log(`# dial: ${r.choice}; marker at ${JSON.stringify(r.px)}, ${r.near} pixels near it, legend ${r.legend}`);
  assert.ok(r.a.met, r.choice);
  // the marker's x and y are the report's cost over the sweep's duration and its predicted error
  assert.ok(Math.abs(r.p.evals - r.a.evals_per_second * r.duration) <= 1e-9 * r.p.evals, `evals ${r.p.evals}`);
  assert.equal(r.p.error, r.a.predicted_error);
  assert.ok(r.duration > 0.1 && r.duration < 0.4, `sweep duration ${r.duration}`);
  // inside the plot area (margins L 46, B 30, R 8, T 8 of sweep.ts) and drawn there: the diamond's
  // 6 px half-diagonals fill about 72 pixels
  const [x, y] = r.px;
  assert.ok(x >= 46 && x <= r.W - 8 && y >= 8 && y <= r.H - 30, `marker at ${x}, ${y} outside the plot`);
  assert.ok(r.near >= 40, `${r.near} marker pixels at its point`);
  assert.ok(r.legend >= 10, `${r.legend} pixels of the marker's legend entry`);
  // measure "observable": a relative error, not this plot's y; the choice is marked at its cost only
  await page.selectOption('#accuracy-measure', 'observable');
  await until(page, () => window.hooke.client.advisor?.auto?.measure === 'observable', null, 'the observable choice', 120000);
  const tObs = Date.now();
  const o = await read();
  console.log(`# dial (observable): ${o.choice}; line at x ${o.px?.[0]}, ${o.column} pixels in its column`);
  assert.equal(o.p.error, null);
  assert.ok(o.a.observables?.period?.reference > 2.5 && o.a.observables.period.reference < 2.6, JSON.stringify(o.a.observables));
  assert.match(await page.locator('#accuracy-unit').innerText(), /relative/);
  assert.ok(o.column >= 0.5 * (o.H - 38), `${o.column} pixels of the dashed line in its column`);
  assert.deepEqual(withoutConfig404(errors), []);
  await page.close();
  console.log(`# dial on the plot: ${Date.now() - t0} ms (position dial ${tDial - t0} ms, sweep ${tSweep - tDial} ms, observable dial ${tObs - tSweep} ms)`);
});
