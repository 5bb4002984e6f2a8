// Browser tests of the hooke page (issue 5) in Debian's Chromium through npm playwright-core.
// The built site is served by a tiny static server on 127.0.0.1 (port 0) started here; remote and
// class mode start a test hooke-server (HOOKE_SERVER) on 127.0.0.1 with ports chosen by the OS.
// Screenshots go to HOOKE_SHOTS (build-wasm/screenshots).
// Run: node --test --test-concurrency=1 tests/web/browser.test.mjs
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { launch, litPixels, openPage } from './browser.mjs';
import { serveStatic } from './static_server.mjs';

const src = process.env.HOOKE_SOURCE_DIR;
const site = process.env.HOOKE_SITE;
const shots = process.env.HOOKE_SHOTS ?? join(site, '..', 'screenshots');
const lessonsDir = process.env.HOOKE_LESSONS_DIR ?? join(src, 'lessons');
const lessons = readdirSync(lessonsDir).filter((d) => existsSync(join(lessonsDir, d, 'scene.json'))).sort();
mkdirSync(shots, { recursive: true });

let web, browser;
before(async () => {
  assert.ok(existsSync(join(site, 'index.html')), `no built site in ${site} (scripts/build-web.sh)`);
  web = await serveStatic(site);
  browser = await launch();
});
after(async () => { await browser?.close(); await web?.close(); });

/// Poll `fn` in the page until it returns a truthy value.
async function until(page, fn, arg, what, timeout = 15000) {
  try {
    const h = await page.waitForFunction(fn, arg, { timeout, polling: 100 });
    return h.jsonValue();
  } catch {
    throw new Error(`timed out waiting for ${what}`);
  }
}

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

const diag = (page) => page.evaluate(() => Array.from(window.hooke.client.frame.diag));
const DIAG = { kinetic: 1, spring: 2, total: 6, steps: 22 };

test('every lesson loads, runs 2 s, draws, plots, no console errors', async (t) => {
  assert.ok(lessons.length > 0, `no lessons in ${lessonsDir}`);
  for (const id of lessons) {
    await t.test(id, async () => {
      const page = await open(`${web.url}?lesson=${encodeURIComponent(id)}&play=1`);
      const t0 = await page.evaluate(() => window.hooke.client.frame?.t ?? 0);
      await page.waitForTimeout(2000);
      const st = await page.evaluate(() => ({ t: window.hooke.client.frame.t, rows: window.hooke.plotRows(), status: window.hooke.client.status, name: window.hooke.client.model.name }));
      await page.screenshot({ path: join(shots, `lesson-${id}.png`) });
      const px = await litPixels(page);
      assert.ok(px.lit > px.total * 0.005, `${id}: canvas looks blank (${px.lit} lit of ${px.total} pixels)`);
      if (/stab|blow/i.test(id)) {
        // The stability lesson blows up within 0.01 s on purpose: the run stops at the last good state
        // and the advisor's panel is shown (its rewind is tested in detail below).
        const shown = await page.evaluate(() => !document.getElementById('blowup').hidden);
        assert.ok(shown, `${id}: the blow-up panel is not shown`);
        assert.notEqual(st.status, 'playing', `${id}: still playing after the blow-up`);
      } else {
        assert.ok(st.t > t0, `${id}: simulated time did not advance (t = ${st.t})`);
        assert.ok(st.rows >= 10, `${id}: only ${st.rows} plot rows after 2 s`);
      }
      assert.deepEqual(page.check(), [], `${id}: console errors`);
      await page.close();
    });
  }
});

test("editing a spring's k in the inspector changes the diagnostics", async () => {
  const page = await open(`${web.url}?lesson=${encodeURIComponent(lessons[0])}`);
  const N = 400;
  // baseline: N steps with the lesson's springs
  await page.evaluate((n) => window.hooke.client.send({ type: 'step', n }), N);
  await until(page, (n) => window.hooke.client.frame.diag[22] >= n, N, 'baseline steps');
  const base = await diag(page);
  await page.keyboard.press('r');
  await until(page, () => window.hooke.client.frame.diag[22] === 0, null, 'reset');
  // open spring 0 in the inspector and type a new k
  const k0 = await page.evaluate(() => { window.hooke.inspector.show({ kind: 'spring', index: 0 }); return window.hooke.client.model.k[0]; });
  const input = page.locator('#inspector input[data-f=k]');
  await input.fill(String(k0 * 0.25));
  await input.press('Enter');
  await input.dispatchEvent('change');
  await until(page, (k) => window.hooke.client.model.k[0] === k, k0 * 0.25, 'the edited event');
  await page.evaluate((n) => window.hooke.client.send({ type: 'step', n }), N);
  await until(page, (n) => window.hooke.client.frame.diag[22] >= n, N, 'edited steps');
  const edited = await diag(page);
  assert.equal(edited[0], base[0], 'same simulated time');
  assert.notEqual(edited[DIAG.spring], base[DIAG.spring], 'spring energy must differ after the k edit');
  // undo restores the old k
  await page.click('#undo');
  await until(page, (k) => window.hooke.client.model.k[0] === k, k0, 'undo');
  await page.screenshot({ path: join(shots, 'edit-spring.png') });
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
  const after = await page.evaluate(() => ({ status: window.hooke.client.status, t: window.hooke.client.frame.t, ratio: window.hooke.client.frame.diag[20] / window.hooke.client.frame.diag[21] }));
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

// ---- with a server ----
async function startServer() {
  const bin = process.env.HOOKE_SERVER;
  const data = mkdtempSync(join(process.env.TMPDIR ?? '/tmp', 'hooke-web-srv-'));
  const proc = spawn(bin, ['--host', '127.0.0.1', '--port', '0', '--ws-port', '0', '--web-root', site,
    '--data-dir', data, '--lessons-dir', lessonsDir], { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  proc.stderr.on('data', (d) => { log += d; });
  const url = await new Promise((ok, fail) => {
    let out = '';
    proc.stdout.on('data', (d) => { out += d; const m = /hooke-server: (http:\/\/[^/\s]+\/)/.exec(out); if (m) ok(m[1]); });
    proc.on('exit', (c) => fail(new Error(`hooke-server exited (${c}): ${log}`)));
    setTimeout(() => fail(new Error(`hooke-server did not start: ${log}`)), 10000);
  });
  return { url, stop: async () => { proc.kill('SIGTERM'); await new Promise((r) => proc.once('exit', r)); rmSync(data, { recursive: true, force: true }); } };
}

const haveServer = !!process.env.HOOKE_SERVER && existsSync(process.env.HOOKE_SERVER);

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
    await teacher.click('#host-class');
    const code = await until(teacher, () => window.hooke.classCode, null, 'the class code');
    const student = await open(`${srv.url}?join=${encodeURIComponent(code)}`, { staticHost: false });
    await until(student, () => window.hooke.client.role === 'viewer' && window.hooke.client.model, null, 'joining');
    assert.equal(await student.evaluate(() => document.getElementById('play').disabled), true, 'viewer controls are read-only');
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
