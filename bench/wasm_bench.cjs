// Benchmark (not a test): wasm vs native steps/s, and the largest lattice the wasm core keeps in
// real time at dt = 5e-4 s (2,000 steps per wall second) with RK4 and with Verlet, and with xpbd
// at one step of 1/60 s per frame (60 frames per wall second; --xpbd-substeps S, default 8).
// Also ns per spring evaluation on the scalar reference kernel vs the SIMD128 kernel (the module's
// setForcePath; both give bit-identical states). Prints tables. Node runs the same V8 engine as Chromium's workers, so the wasm figures stand for a
// browser worker (the page's worker also spends a little time encoding frames at 30 Hz).
//
//   node --no-experimental-fetch bench/wasm_bench.cjs [--cli build/hooke] [--wasm build-wasm/wasm/hooke_node.cjs]
//
// Native steps/s come from the native CLI: time(`hooke hash S --steps N`) - time(`--steps 1`), so
// process start and scene parsing cancel; both sides run the same scene, integrator and steps.
const { execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');

const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const root = path.resolve(__dirname, '..');
const cli = arg('--cli', ['build/hooke', 'build-wasm/native/hooke', 'build-server/hooke'].map((p) => path.join(root, p)).find((p) => fs.existsSync(p)));
const wasmPath = arg('--wasm', path.join(root, 'build-wasm/wasm/hooke_node.cjs'));
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'hooke-wasm-bench-'));

/// A cubic lattice of (n+1)^3 particles, spacing a: edges, face diagonals and body diagonals, the
/// top face pinned (a block hanging from a ceiling). n = 7 gives 512 particles and 5,068 springs.
function lattice(n, integrator, dt, a = 0.1, k = 1e4, c = 0.1, options = undefined) {
  const id = (i, j, l) => `p${i}_${j}_${l}`;
  const particles = [], springs = [];
  for (let i = 0; i <= n; i++) for (let j = 0; j <= n; j++) for (let l = 0; l <= n; l++)
    particles.push({ id: id(i, j, l), x: [i * a, j * a, l * a], m: 0.1, ...(l === n ? { pinned: true } : {}) });
  const inside = (i, j, l) => i >= 0 && j >= 0 && l >= 0 && i <= n && j <= n && l <= n;
  const offsets = [];
  for (const di of [-1, 0, 1]) for (const dj of [-1, 0, 1]) for (const dl of [-1, 0, 1]) {
    const key = [di, dj, dl];
    // each unordered pair once: first non-zero component positive
    const first = key.find((v) => v !== 0);
    if (first === 1) offsets.push(key);
  }
  for (let i = 0; i <= n; i++) for (let j = 0; j <= n; j++) for (let l = 0; l <= n; l++)
    for (const [di, dj, dl] of offsets) // 13 neighbours: 3 edges, 6 face and 4 body diagonals
      if (inside(i + di, j + dj, l + dl)) {
        // xpbd makes every spring a constraint and rejects one between two pinned particles (within
        // the pinned top face, where a spring moves nothing): its lattice leaves those out
        const pinnedPair = l === n && l + dl === n;
        if (!(integrator === 'xpbd' && pinnedPair)) springs.push({ a: id(i, j, l), b: id(i + di, j + dj, l + dl), k, c });
      }
  return { name: `lattice ${n}`, particles, springs, integrator: { name: integrator, dt, ...(options ? { options } : {}) } };
}

function top(integrator, dt, mod) {
  const scene = JSON.parse(mod.generateScene('top', '{}'));
  scene.integrator = { name: integrator, dt };
  return scene;
}

/// Fastest time per step (ms) over batches of about 2 ms during `sliceMs` (the machine may be shared:
/// the fastest batch ran undisturbed).
function bestStepMs(sim, sliceMs) {
  sim.step(5);
  let t0 = process.hrtime.bigint();
  sim.step(5);
  const one = Math.max(1e-6, Number(process.hrtime.bigint() - t0) / 1e6 / 5);
  const batch = Math.max(1, Math.round(2 / one));
  let best = Infinity;
  const start = process.hrtime.bigint();
  while (Number(process.hrtime.bigint() - start) / 1e6 < sliceMs) {
    t0 = process.hrtime.bigint();
    if (sim.step(batch) !== 0) throw new Error('blew up during the benchmark');
    best = Math.min(best, Number(process.hrtime.bigint() - t0) / 1e6 / batch);
  }
  return best;
}

function wasmStepsPerSecond(mod, scene, minMs = 1500) {
  const sim = new mod.Sim();
  const err = sim.load(JSON.stringify(scene));
  if (err) throw new Error(err);
  sim.step(50); // warm-up (JIT tiers, caches)
  let steps = 0, n = 100;
  const t0 = process.hrtime.bigint();
  let ms = 0;
  while (ms < minMs) {
    if (sim.step(n) !== 0) throw new Error(`${scene.name}: blew up during the benchmark`);
    steps += n;
    ms = Number(process.hrtime.bigint() - t0) / 1e6;
    n = Math.min(n * 2, 20000);
  }
  sim.delete();
  return { sps: (steps / ms) * 1000, steps, n: scene.particles.length, springs: scene.springs.length };
}

function nativeStepsPerSecond(scene, steps) {
  const file = path.join(tmp, 'scene.json');
  fs.writeFileSync(file, JSON.stringify(scene));
  const time = (n) => {
    const t0 = process.hrtime.bigint();
    try { execFileSync(cli, ['hash', file, '--steps', String(n)], { stdio: 'ignore' }); } catch { /* unstable exit still timed */ }
    return Number(process.hrtime.bigint() - t0) / 1e6;
  };
  time(1);
  const base = Math.min(time(1), time(1), time(1));
  const full = Math.min(time(steps), time(steps));
  return (steps / Math.max(1e-3, full - base)) * 1000;
}

// bench/browser_lattice.mjs measures the same lattices in the page's worker beside these.
module.exports = { lattice, wasmStepsPerSecond };

if (require.main === module) (async () => {
  const mod = await require(wasmPath)();
  console.log(`wasm module: ${wasmPath}`);
  console.log(`native CLI:  ${cli ?? '(none found: wasm-only figures)'}`);
  console.log(`machine: ${os.cpus()[0]?.model ?? '?'}, node ${process.version}\n`);

  const paths = mod.forcePaths ? JSON.parse(mod.forcePaths()) : ['scalar'];
  const simd = paths.includes('simd128') ? 'simd128' : null;
  const maxSprings = Number(arg('--max-springs', '120000'));
  console.log(`force paths in this module: ${paths.join(', ')}\n`);
  console.log('## ns per spring evaluation in wasm: scalar reference vs SIMD128 (Verlet steps, 1 force evaluation each, lattice with dashpots; fastest of interleaved rounds)');
  // "unfused": the reference sequence of separate passes (setFusedUpdates(false)), the same bits.
  const unfused = simd && mod.setFusedUpdates ? `${simd} unfused` : null;
  console.log(`| n | particles | springs | scalar ns/spring | ${unfused ? unfused + ' ns/spring | ' : ''}${simd ?? 'simd128'} ns/spring | scalar / simd128 |${unfused ? ' fused / unfused speed |' : ''}`);
  console.log(unfused ? '|---|---|---|---|---|---|---|---|' : '|---|---|---|---|---|---|');
  for (const n of [2, 4, 9, 19, 42]) {
    const scene = lattice(n, 'verlet', 1e-4);
    if (scene.springs.length > maxSprings) break;
    const sim = new mod.Sim();
    const err = sim.load(JSON.stringify(scene));
    if (err) throw new Error(err);
    const best = { scalar: Infinity, simd: Infinity, unfused: Infinity };
    for (let r = 0; r < 5; r++) {
      for (const p of simd ? ['scalar', simd] : ['scalar']) {
        mod.setForcePath(p);
        best[p === 'scalar' ? 'scalar' : 'simd'] = Math.min(best[p === 'scalar' ? 'scalar' : 'simd'], bestStepMs(sim, 150));
      }
      if (unfused) {
        mod.setFusedUpdates(false);
        best.unfused = Math.min(best.unfused, bestStepMs(sim, 150));
        mod.setFusedUpdates(true);
      }
    }
    const ns = (ms) => (ms * 1e6) / scene.springs.length;
    console.log(`| ${n} | ${scene.particles.length} | ${scene.springs.length} | ${ns(best.scalar).toFixed(3)} | ${unfused ? ns(best.unfused).toFixed(3) + ' | ' : ''}${simd ? ns(best.simd).toFixed(3) : '-'} | ${simd ? (best.scalar / best.simd).toFixed(2) + 'x' : '-'} |${unfused ? ' ' + (best.unfused / best.simd).toFixed(2) + 'x |' : ''}`);
    sim.delete();
  }
  if (mod.setForcePath) mod.setForcePath('auto');
  console.log('');

  console.log('## wasm vs native (same scene, integrator, steps; one run)');
  console.log('| model | particles | springs | integrator | wasm steps/s | native steps/s | native/wasm speed ratio |');
  console.log('|---|---|---|---|---|---|---|');
  for (const [name, scene] of [['top', top('rk4', 2.5e-4, mod)], ['lattice 5k springs', lattice(7, 'rk4', 2.5e-4)], ['lattice 5k springs', lattice(7, 'verlet', 2.5e-4)]]) {
    const w = wasmStepsPerSecond(mod, scene);
    const nat = cli ? nativeStepsPerSecond(scene, Math.max(200, Math.round(w.sps * 1.5))) : NaN;
    console.log(`| ${name} | ${w.n} | ${w.springs} | ${scene.integrator.name} | ${w.sps.toFixed(0)} | ${cli ? nat.toFixed(0) : '-'} | ${cli ? (nat / w.sps).toFixed(2) + 'x' : '-'} |`);
  }

  console.log('\n## largest lattice in real time at dt = 5e-4 s (needs 2,000 steps/s), wasm: scalar kernel (before) and SIMD128 (after)');
  console.log('| kernel | integrator | n | particles | springs | steps/s | real-time factor |');
  console.log('|---|---|---|---|---|---|---|');
  for (const p of simd ? ['scalar', simd] : ['scalar']) {
    if (mod.setForcePath) mod.setForcePath(p);
    for (const integ of ['rk4', 'verlet']) {
      let best = null;
      for (let n = 4; n <= 24; n++) {
        const w = wasmStepsPerSecond(mod, lattice(n, integ, 5e-4), 600);
        const factor = (w.sps * 5e-4);
        console.log(`| ${p} | ${integ} | ${n} | ${w.n} | ${w.springs} | ${w.sps.toFixed(0)} | ${factor.toFixed(2)} |`);
        if (factor >= 1) best = { n, particles: w.n, springs: w.springs, sps: w.sps }; else break;
      }
      console.log(best ? `| **${p}** | **${integ}: largest in real time** | ${best.n} | ${best.particles} | **${best.springs}** | ${best.sps.toFixed(0)} | |` : `| ${p} | **${integ}**: none of the sizes tried keeps real time | | | | | |`);
    }
  }
  if (mod.setForcePath) mod.setForcePath('auto');

  // xpbd: one step of dt = 1/60 s per frame (its substeps inside), so real time is 60 steps/s.
  const substeps = Number(arg('--xpbd-substeps', '8'));
  console.log(`\n## largest lattice xpbd keeps in real time: dt = 1/60 s, ${substeps} substeps of one iteration (needs 60 steps/s), wasm and native`);
  console.log('| n | particles | springs | wasm frames/s | wasm real-time factor | native frames/s |');
  console.log('|---|---|---|---|---|---|');
  let bestX = null;
  for (let n = 8; n <= 40; n += 2) {
    const scene = lattice(n, 'xpbd', 1 / 60, 0.1, 1e4, 0.1, { substeps });
    const w = wasmStepsPerSecond(mod, scene, 1200);
    const nat = cli ? nativeStepsPerSecond(scene, Math.max(30, Math.round(w.sps * 2))) : NaN;
    console.log(`| ${n} | ${w.n} | ${w.springs} | ${w.sps.toFixed(1)} | ${(w.sps / 60).toFixed(2)} | ${cli ? nat.toFixed(1) : '-'} |`);
    if (w.sps >= 60) bestX = { n, particles: w.n, springs: w.springs, sps: w.sps }; else break;
  }
  console.log(bestX ? `| **${bestX.n}: largest in real time (wasm)** | ${bestX.particles} | **${bestX.springs}** | ${bestX.sps.toFixed(1)} | | |` : '| none of the sizes tried keeps real time | | | | | |');
  fs.rmSync(tmp, { recursive: true, force: true });
})();
else fs.rmSync(tmp, { recursive: true, force: true });
