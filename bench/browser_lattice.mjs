// Benchmark (not a test): the largest lattice the browser page's own simulation worker keeps in
// real time. Serves build-wasm's site on 127.0.0.1 (a port chosen at run time), opens it in
// Debian's Chromium (headless, through playwright-core, as tests/web/browser.mjs launches it),
// loads lattice cubes of growing size into the page's worker (the wasm the page uses, through
// window.hooke.client) and measures steps per wall second there: `step n` from the page to the
// frame after the last step, n growing until one measurement takes >= 0.4 s, fastest of 3.
// RK4 and Verlet at dt = 5e-4 s (real time: 2,000 steps/s), xpbd at dt = 1/60 s with its
// default substeps (real time: 60 steps/s). Beside each: node's steps/s for the same scene on the
// node build of the same core (bench/wasm_bench.cjs's lattice and timing), in this run. The
// largest size of each that keeps real time is then played at rate 1 for 3 s, and what the page
// sees is reported (simulated / wall time, the `behind` flag of its frames). Stops by itself.
//
//   node bench/browser_lattice.mjs [--site build-wasm/site]   (plain node: playwright-core needs fetch)
//        [--wasm build-wasm/wasm/hooke_node.cjs] [--quick]
import { createRequire } from 'node:module';
import { existsSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import os from 'node:os';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const quick = process.argv.includes('--quick');
const site = resolve(arg('--site', join(root, 'build-wasm/site')));
const wasmPath = resolve(arg('--wasm', join(root, 'build-wasm/wasm/hooke_node.cjs')));
process.env.HOOKE_WEB_DIR ??= join(root, 'web');  // where browser.mjs finds playwright-core
if (!existsSync(join(site, 'index.html'))) {
  console.log(`(no site at ${site}: run scripts/build-web.sh for the browser table)`);
  process.exit(0);
}
const { launch, openPage } = await import('../tests/web/browser.mjs');
const { serveStatic } = await import('../tests/web/static_server.mjs');
const require = createRequire(import.meta.url);
const { lattice, wasmStepsPerSecond } = require('./wasm_bench.cjs');

/// Steps per wall second of `scene` in the page's worker (fastest of `rounds` timed `step n`).
async function pageStepsPerSecond(page, scene, rounds) {
  return page.evaluate(async ({ scene, rounds }) => {
    const c = window.hooke.client;
    const dt = scene.integrator.dt;
    const next = (pred, ms) => new Promise((ok, fail) => {
      const l = (f) => {
        if (f.status === 'unstable') { done(); fail(new Error(`${scene.name} blew up`)); } else if (pred(f)) { done(); ok(f); }
      };
      const timer = setTimeout(() => { done(); fail(new Error(`${scene.name}: no frame in ${ms} ms`)); }, ms);
      const done = () => { clearTimeout(timer); const i = c.frameListeners.indexOf(l); if (i >= 0) c.frameListeners.splice(i, 1); };
      c.frameListeners.push(l);
    });
    c.send({ type: 'pause' });
    await c.ask({ type: 'load', scene }, 'loaded', 300000);
    let t = (await next(() => true, 60000)).t;
    const steps = async (n) => {
      const target = t + n * dt - dt / 2;
      const t0 = performance.now();
      const waiting = next((f) => f.t >= target, 120000);
      c.send({ type: 'step', n });
      t = (await waiting).t;
      return performance.now() - t0;
    };
    await steps(20);  // warm-up (JIT tiers, caches)
    let n = 20, ms = 0;
    while ((ms = await steps(n)) < 400 && n < 100000) n = Math.min(100000, Math.ceil(n * Math.max(2, 500 / Math.max(ms, 1))));
    let best = ms;
    for (let r = 1; r < rounds; r++) best = Math.min(best, await steps(n));
    return { sps: (n / best) * 1000, n };
  }, { scene, rounds });
}

/// Plays `scene` at rate 1 for `seconds` in the page: simulated / wall time and whether any frame said `behind`.
async function pagePlay(page, scene, seconds) {
  return page.evaluate(async ({ scene, seconds }) => {
    const c = window.hooke.client;
    c.send({ type: 'pause' });
    await c.ask({ type: 'load', scene }, 'loaded', 300000);
    c.send({ type: 'set_rate', rate: 1 });
    c.send({ type: 'play' });
    await new Promise((r) => setTimeout(r, 700));  // past the start-up
    const first = { t: c.frame.t, wall: performance.now() };
    let behind = false, unstable = false;
    const l = (f) => { behind ||= f.behind; unstable ||= f.status === 'unstable'; };
    c.frameListeners.push(l);
    await new Promise((r) => setTimeout(r, seconds * 1000));
    c.frameListeners.splice(c.frameListeners.indexOf(l), 1);
    const factor = (c.frame.t - first.t) / ((performance.now() - first.wall) / 1000);
    c.send({ type: 'pause' });
    return { factor, behind, unstable };
  }, { scene, seconds });
}

// Emscripten's node loader reads the .wasm with fetch when node has one (playwright needs it): hide it meanwhile.
const savedFetch = globalThis.fetch;
globalThis.fetch = undefined;
const mod = await require(wasmPath)();
globalThis.fetch = savedFetch;
const server = await serveStatic(site);
const browser = await launch();
try {
  const { page, errors } = await openPage(browser.context, server.url);
  await page.waitForFunction(() => window.hooke?.client?.model, null, { timeout: 60000 });
  const ua = await page.evaluate(() => navigator.userAgent);
  const chrome = /Chrome\/([\d.]+)/.exec(ua)?.[1] ?? ua;
  console.log(`## Browser worker: largest lattice in real time, measured in the page (Chromium ${chrome}, headless) beside node ${process.version}`);
  console.log('');
  console.log(`Site ${site} served on 127.0.0.1; ${os.cpus()[0]?.model ?? '?'}, ${os.cpus().length} cores, load average ${os.loadavg().map((x) => x.toFixed(2)).join(' ')} at the start.`);
  console.log('The page\'s own worker (its wasm, the default SIMD128 path) runs `step n`; steps/s are n over the wall time from');
  console.log('the page\'s message to the frame after the last step (fastest of 3). node: the node build of the same core,');
  console.log('same scene, in this run. The page draws the lattice meanwhile (three.js, main thread).');
  console.log('');
  console.log('| integrator | dt [s] | n | particles | springs | page worker steps/s | real-time factor (page) | node steps/s | page / node |');
  console.log('|---|---|---|---|---|---|---|---|---|');
  const cases = [
    // From 8 cells per edge: loading a smaller lattice takes the page much longer (the load's
    // constraint advice: about 100 s at 4 cells per edge in node, 5 s at 8).
    { name: 'rk4', dt: 5e-4, sizes: [8, 9, 10, 11, 12, 13, 14] },
    { name: 'verlet', dt: 5e-4, sizes: [8, 10, 11, 12, 13, 14, 15, 16, 18, 20] },
    { name: 'xpbd', dt: 1 / 60, sizes: [8, 10, 12, 14, 16, 18, 20, 22, 24, 28] },
  ];
  const largest = [];
  for (const cs of cases) {
    let best = null;
    const need = 1 / cs.dt;
    for (const n of cs.sizes) {
      const scene = lattice(n, cs.name, cs.dt);
      const p = await pageStepsPerSecond(page, scene, quick ? 2 : 3);
      const w = wasmStepsPerSecond(mod, scene, quick ? 500 : 1000);
      console.log(`| ${cs.name} | ${cs.dt === 5e-4 ? '5e-4' : '1/60'} | ${n} | ${scene.particles.length} | ${scene.springs.length} | ${p.sps.toFixed(0)} | ${(p.sps / need).toFixed(2)} | ${w.sps.toFixed(0)} | ${(p.sps / w.sps).toFixed(2)} |`);
      if (p.sps >= need) best = { n, scene, sps: p.sps }; else break;
    }
    largest.push({ cs, best });
  }
  console.log('');
  console.log('Largest size in real time in the page worker, then played there at rate 1 for 3 s (simulated / wall seconds as the page\'s frames show):');
  console.log('');
  console.log('| integrator | n | springs | page worker steps/s | played: simulated / wall time | frames flagged `behind` |');
  console.log('|---|---|---|---|---|---|');
  for (const { cs, best } of largest) {
    if (!best) { console.log(`| ${cs.name} | none of the sizes tried | | | | |`); continue; }
    const r = await pagePlay(page, best.scene, 3);
    console.log(`| ${cs.name} | **${best.n}** | **${best.scene.springs.length}** | ${best.sps.toFixed(0)} | ${r.factor.toFixed(3)} | ${r.behind ? 'yes' : 'no'}${r.unstable ? ' (blew up)' : ''} |`);
  }
  if (errors.length) console.log(`\npage errors: ${errors.join('; ')}`);
  console.log(`\nLoad average at the end: ${os.loadavg().map((x) => x.toFixed(2)).join(' ')}.`);
} finally {
  await browser.close();
  await server.close();
}
