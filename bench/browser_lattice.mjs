// Benchmark (not a test): the largest lattice the browser page's own simulation worker keeps in
// real time. Serves build-wasm's site on 127.0.0.1 (a port chosen at run time), opens it in
// Debian's Chromium (headless, through playwright-core, as tests/web/browser.mjs launches it),
// loads lattice cubes of growing size into the page's worker (the wasm the page uses, through
// window.hooke.client) and measures steps per wall second there: played at a few times real time
// (5 x for RK4 and Verlet, 20 x for xpbd) for 5 s (the worker steps as fast as it can up to that
// rate in its own tick loop, encoding frames for the page meanwhile), simulated over wall time
// from the frames the page receives. The rate is a cap: a lattice that reaches it is reported as
// "at least" that factor. (Played much faster, one tick of the worker owes up to its catch-up cap,
// 0.25 s of wall time at that rate, which takes longer than the window to step: no frame arrives.)
// RK4 and Verlet at dt = 5e-4 s (real time: 2,000 steps/s), xpbd at dt = 1/60 s with 8 substeps
// (real time: 60 steps/s; at its default of 1 substep this lattice blows up). Beside each: node's steps/s for the same scene on the
// node build of the same core (bench/wasm_bench.cjs's lattice and timing), in this run. The
// largest size of each that keeps real time is then played at rate 1 for 3 s, and what the page
// sees is reported (simulated / wall time, the `behind` flag of its frames). Stops by itself.
//
//   node bench/browser_lattice.mjs [--site build-wasm/site]   (plain node: playwright-core needs fetch)
//        [--wasm build-wasm/wasm/hooke_node.cjs] [--quick] [--only rk4|verlet|xpbd] [--from N]
// --only plays one integrator's lattices, --from starts its sizes at N cells per edge.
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

/// Steps per wall second of `scene` in the page's worker: played at `rate` x real time for
/// `seconds`, simulated time over wall time between two frames the page received, over dt.
async function pageStepsPerSecond(page, scene, seconds, rate) {
  return page.evaluate(async ({ scene, seconds, rate }) => {
    const c = window.hooke.client;
    // The first frame whose t passed t0 ({t, wall}), or null after ms.
    const movedFrame = (c, t0, ms) => new Promise((ok) => {
      const m = (f) => { if (f.t > t0) { stop(); ok({ t: f.t, wall: performance.now() }); } };
      const timer = setTimeout(() => { stop(); ok(null); }, ms);
      const stop = () => { clearTimeout(timer); const i = c.frameListeners.indexOf(m); if (i >= 0) c.frameListeners.splice(i, 1); };
      c.frameListeners.push(m);
    });
    c.send({ type: 'pause' });
    await c.ask({ type: 'load', scene }, 'loaded', 300000);
    // The worker handles messages in order: its pong comes after the load's advisor and the
    // page's own follow-ups (snapshot, watch), so the window below holds only the stepping.
    await c.ask({ type: 'ping', t: 0 }, 'pong', 300000);
    let unstable = false;
    const l = (f) => { unstable ||= f.status === 'unstable'; };
    c.frameListeners.push(l);
    c.send({ type: 'set_rate', rate });
    c.send({ type: 'play' });
    // The window opens at the first frame that has moved (the worker refreshes its advisor when
    // play starts: seconds for a lattice).
    const t0 = c.frame.t;
    const first = await movedFrame(c, t0, 60000);
    if (!first) {  // nothing moved within a minute: 0 steps/s in the page
      c.frameListeners.splice(c.frameListeners.indexOf(l), 1);
      c.send({ type: 'pause' });
      return { sps: 0, unstable, stalled: true };
    }
    await new Promise((r) => setTimeout(r, seconds * 1000));
    const sps = (c.frame.t - first.t) / ((performance.now() - first.wall) / 1000) / scene.integrator.dt;
    c.frameListeners.splice(c.frameListeners.indexOf(l), 1);
    c.send({ type: 'pause' });
    c.send({ type: 'set_rate', rate: 1 });
    return { sps, unstable };
  }, { scene, seconds, rate });
}

/// Plays `scene` at rate 1 for `seconds` in the page: simulated / wall time and whether any frame said `behind`.
async function pagePlay(page, scene, seconds) {
  return page.evaluate(async ({ scene, seconds }) => {
    const c = window.hooke.client;
    // The first frame whose t passed t0 ({t, wall}), or null after ms.
    const movedFrame = (c, t0, ms) => new Promise((ok) => {
      const m = (f) => { if (f.t > t0) { stop(); ok({ t: f.t, wall: performance.now() }); } };
      const timer = setTimeout(() => { stop(); ok(null); }, ms);
      const stop = () => { clearTimeout(timer); const i = c.frameListeners.indexOf(m); if (i >= 0) c.frameListeners.splice(i, 1); };
      c.frameListeners.push(m);
    });
    c.send({ type: 'pause' });
    await c.ask({ type: 'load', scene }, 'loaded', 300000);
    await c.ask({ type: 'ping', t: 0 }, 'pong', 300000);
    c.send({ type: 'set_rate', rate: 1 });
    c.send({ type: 'play' });
    const first = await movedFrame(c, c.frame.t, 60000);  // past the advisor's refresh at play
    if (!first) { c.send({ type: 'pause' }); return { factor: 0, behind: true, unstable: false }; }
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
  console.log('The page\'s own worker (its wasm, the default SIMD128 path) plays each lattice for 5 s at 5 x real time (RK4, Verlet) or 20 x (xpbd): a factor');
  console.log('that reaches the rate played (within 2 %) is a lower bound, marked ">=".');
  console.log('steps/s = simulated time over wall time between the frames the page receives, over dt. node: the node build');
  console.log('of the same core (Sim.step, no frames), same scene, in this run. The page draws the lattice meanwhile (three.js, main thread).');
  console.log('');
  console.log('| integrator | dt [s] | n | particles | springs | page worker steps/s | real-time factor (page) | node steps/s | page / node |');
  console.log('|---|---|---|---|---|---|---|---|---|');
  const cases = [
    // From 8 cells per edge: loading a smaller lattice takes the worker much longer (the load's
    // advice: about 100 s at 4 cells per edge in node, 5 s at 8; 20 s at 8 in this page).
    { name: 'rk4', dt: 5e-4, rate: 5, sizes: [8, 9, 10, 11, 12] },
    { name: 'verlet', dt: 5e-4, rate: 5, sizes: [8, 10, 12, 14, 16] },
    // xpbd with wasm_bench's 8 substeps: at its default of 1 the 8-cell lattice blows up (node, this bench).
    { name: 'xpbd', dt: 1 / 60, rate: 20, sizes: [8, 10, 12, 14, 16, 18, 20, 22], options: { substeps: 8 } },
  ];
  const only = arg('--only', null), from = Number(arg('--from', '0'));
  const largest = [];
  for (const cs of cases.filter((c) => !only || c.name === only)) {
    cs.sizes = cs.sizes.filter((n) => n >= from);
    let best = null;
    const need = 1 / cs.dt;
    for (const n of cs.sizes) {
      const scene = lattice(n, cs.name, cs.dt, 0.1, 1e4, 0.1, cs.options);
      const p = await pageStepsPerSecond(page, scene, quick ? 2 : 5, cs.rate);
      const w = wasmStepsPerSecond(mod, scene, quick ? 500 : 1000);
      console.log(`| ${cs.name} | ${cs.dt === 5e-4 ? '5e-4' : '1/60'} | ${n} | ${scene.particles.length} | ${scene.springs.length} | ${p.sps.toFixed(0)} | ${p.sps >= 0.98 * cs.rate * need ? '>= ' : ''}${(p.sps / need).toFixed(2)} | ${w.sps.toFixed(0)} | ${(p.sps / w.sps).toFixed(2)} |${p.stalled ? ' (no frame moved within 60 s of play)' : ''}${p.unstable ? ' (a frame said unstable)' : ''}`);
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
