// Benchmark (not a test): what the stability advisor costs the wasm core through the protocol
// controller, as the page's worker runs it: the load of bench/wasm_bench.cjs's lattice of N cells
// per edge (the advice with pilots), then T seconds of simulated time under Verlet at dt = 5e-4 s in step
// messages of 100 steps (rate 1: 2,000 steps per wall second is real time), counting the
// advisor events (re-linearisations during play) and the wall time of the stepping.
//   node --no-experimental-fetch bench/advisor_play.cjs [--wasm build-wasm/wasm/hooke_node.cjs] [--sizes 4,8] [--t 5]
const path = require('node:path');
const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const wasmPath = path.resolve(arg('--wasm', path.join(__dirname, '..', 'build-wasm/wasm/hooke_node.cjs')));
const sizes = arg('--sizes', '4,8').split(',').map(Number);
const horizon = Number(arg('--t', '5'));

/// bench/wasm_bench.cjs's lattice: (n+1)^3 particles of 0.1 kg, spacing 0.1 m, 13 neighbours
/// (edges, face and body diagonals), k = 1e4, c = 0.1, the top face pinned: it sags and rings, so
/// the advice is re-linearised during play.
function lattice(n) {
  const id = (i, j, l) => `p${i}_${j}_${l}`;
  const particles = [], springs = [];
  const inside = (i, j, l) => i >= 0 && j >= 0 && l >= 0 && i <= n && j <= n && l <= n;
  for (let i = 0; i <= n; i++) for (let j = 0; j <= n; j++) for (let l = 0; l <= n; l++)
    particles.push({ id: id(i, j, l), x: [i * 0.1, j * 0.1, l * 0.1], m: 0.1, ...(l === n ? { pinned: true } : {}) });
  const offsets = [];
  for (const di of [-1, 0, 1]) for (const dj of [-1, 0, 1]) for (const dl of [-1, 0, 1])
    if ([di, dj, dl].find((v) => v !== 0) === 1) offsets.push([di, dj, dl]);
  for (let i = 0; i <= n; i++) for (let j = 0; j <= n; j++) for (let l = 0; l <= n; l++)
    for (const [di, dj, dl] of offsets)
      if (inside(i + di, j + dj, l + dl)) springs.push({ a: id(i, j, l), b: id(i + di, j + dj, l + dl), k: 1e4, c: 0.1 });
  return { name: `lattice ${n}`, particles, springs, integrator: { name: 'verlet', dt: 5e-4 } };
}

(async () => {
  const mod = await require(wasmPath)();
  const ms = (t0) => Number(process.hrtime.bigint() - t0) / 1e6;
  console.log(`module ${wasmPath}`);
  console.log('lattice  springs  load [s]  play wall [s]  sim t [s]  sim/wall  advisor events');
  for (const n of sizes) {
    const scene = lattice(n);
    const c = new mod.Controller();
    const events = (r) => [...r.reply, ...r.broadcast].map((e) => JSON.parse(e));
    let t0 = process.hrtime.bigint();
    const loaded = events(c.handle(JSON.stringify({ type: 'load', scene: JSON.stringify(scene) })));
    const load = ms(t0) / 1e3;
    if (loaded.some((e) => e.type === 'error')) throw new Error(JSON.stringify(loaded));
    // Play at rate 1 for `horizon` wall seconds, advancing by the wall time since the last call
    // as the worker does at each frame (the controller caps its catch-up).
    events(c.handle(JSON.stringify({ type: 'play' })));
    let advisor = 0, last = process.hrtime.bigint();
    const start = last, t_start = c.time();
    while (ms(start) < 1e3 * horizon) {
      const now = process.hrtime.bigint();
      const wall = Number(now - last) / 1e9;
      last = now;
      advisor += events(c.advance(wall)).filter((e) => e.type === 'advisor').length;
    }
    const play = ms(start) / 1e3, simulated = c.time() - t_start;
    console.log(`${String(n).padStart(7)}  ${String(scene.springs.length).padStart(7)}  ${load.toFixed(2).padStart(8)}  ${play.toFixed(2).padStart(13)}  ${simulated.toFixed(3).padStart(9)}  ${(simulated / play).toFixed(2).padStart(8)}  ${String(advisor).padStart(14)}`);
  }
})();
