// Determinism across platforms (ARCHITECTURE "Determinism by construction"): for every lesson, and
// for each generated preset, the wasm core's state hash after 20,000 steps (a protocol session, as
// the page runs it) equals the native one printed by `hooke hash SCENE --steps 20000`.
// Run: node --no-experimental-fetch --test tests/web/wasm_hash.test.cjs
// Env: HOOKE_SOURCE_DIR (repo), HOOKE_CLI (native hooke), HOOKE_WASM_NODE (build-wasm/wasm/hooke_node.cjs).
const test = require('node:test');
const assert = require('node:assert/strict');
const { execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');

const STEPS = 20000;
const src = process.env.HOOKE_SOURCE_DIR ?? path.resolve(__dirname, '../..');
const cli = process.env.HOOKE_CLI;
const wasmPath = process.env.HOOKE_WASM_NODE ?? path.join(src, 'build-wasm/wasm/hooke_node.cjs');

function nativeHash(scenePath) {
  try {
    return execFileSync(cli, ['hash', scenePath, '--steps', String(STEPS)], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }).trim();
  } catch (e) {
    // a blow-up exits non-zero but still prints the hash of the (restored) last good state
    if (e.stdout && /^[0-9a-f]{16}$/.test(e.stdout.trim())) return e.stdout.trim();
    throw new Error(`hooke hash ${scenePath}: ${e.stderr || e.message}`);
  }
}

/// The state hash after STEPS steps of a protocol session in the wasm core: the Controller the
/// page's worker runs, driven by the same messages (load, then steps of at most hello's max_step_n).
function wasmHash(mod, text) {
  const c = new mod.Controller();
  const events = (r) => [...r.reply, ...r.broadcast].map((e) => JSON.parse(e));
  const loaded = events(c.handle(JSON.stringify({ type: 'load', scene: text })));
  assert.deepEqual(loaded.filter((e) => e.type === 'error'), [], 'wasm load');
  const maxStep = JSON.parse(c.hello()).limits.max_step_n;
  for (let left = STEPS; left > 0 && c.status() !== 3 /* unstable: stopped at the last good state */; left -= maxStep) {
    const r = events(c.handle(JSON.stringify({ type: 'step', n: Math.min(left, maxStep) })));
    assert.deepEqual(r.filter((e) => e.type === 'error'), [], 'wasm step');
  }
  const h = c.hash();
  c.delete();
  return h;
}

const lessonsDir = path.join(src, 'lessons');
const lessons = fs.existsSync(lessonsDir)
  ? fs.readdirSync(lessonsDir).filter((d) => fs.existsSync(path.join(lessonsDir, d, 'scene.json'))).sort()
  : [];

test('native CLI and wasm module are built', () => {
  assert.ok(cli && fs.existsSync(cli), `HOOKE_CLI must name the native hooke binary (got ${cli})`);
  assert.ok(fs.existsSync(wasmPath), `wasm node module missing: ${wasmPath} (run scripts/build-web.sh)`);
});

test('wasm state hash equals native after 20,000 steps', async (t) => {
  const mod = await require(wasmPath)();
  const tmp = fs.mkdtempSync(path.join(process.env.TMPDIR ?? os.tmpdir(), 'hooke-hash-'));
  const cases = lessons.map((id) => ({ name: `lesson ${id}`, file: path.join(lessonsDir, id, 'scene.json') }));
  // The presets as the core generates them (also exercised while lessons are being written).
  for (const [kind, params] of [['top', {}], ['cube', {}], ['rope', {}], ['irregular', {}], ['cube', { lattice: 3 }]]) {
    const text = mod.generateScene(kind, JSON.stringify(params));
    assert.ok(!text.startsWith('error:'), text);
    const file = path.join(tmp, `${kind}-${Object.values(params).join('-') || 'default'}.json`);
    fs.writeFileSync(file, text);
    cases.push({ name: `generated ${path.basename(file)}`, file });
  }
  for (const c of cases) {
    await t.test(c.name, () => {
      const text = fs.readFileSync(c.file, 'utf8');
      const native = nativeHash(c.file);
      assert.match(native, /^[0-9a-f]{16}$/);
      assert.equal(wasmHash(mod, text), native, `${c.name}: wasm and native states differ after ${STEPS} steps`);
    });
  }
  fs.rmSync(tmp, { recursive: true, force: true });
});

test('every wasm force path (scalar reference, SIMD128) gives the native state hash of every lesson', async () => {
  const mod = await require(wasmPath)();
  const paths = JSON.parse(mod.forcePaths());
  assert.deepEqual(paths, ['scalar', 'simd128'], 'the browser build compiles the SIMD128 kernel (-msimd128)');
  assert.equal(mod.forcePath(), 'simd128', 'the best path is the default');
  assert.equal(mod.setForcePath('avx2'), false, 'an x86 path is not available in wasm');
  for (const id of lessons) {
    const file = path.join(lessonsDir, id, 'scene.json');
    const native = nativeHash(file);
    for (const p of paths) {
      assert.equal(mod.setForcePath(p), true);
      assert.equal(wasmHash(mod, fs.readFileSync(file, 'utf8')), native, `lesson ${id}, wasm path ${p}`);
    }
  }
  mod.setForcePath('auto');
});

test('xpbd gives the native state hash on every wasm path (its SIMD128 sweep and damping work)', async () => {
  const mod = await require(wasmPath)();
  const tmp = fs.mkdtempSync(path.join(process.env.TMPDIR ?? os.tmpdir(), 'hooke-xpbd-'));
  // Lessons with a pivot, a floor with friction, an incline; and a damped lattice with several
  // iterations and a tolerance (the sweep's worst correction ends them), 1/60 s steps.
  const scenes = ['01-cube-pendulum', '05-irregular-object', '14-block-on-incline'].filter((id) => lessons.includes(id))
    .map((id) => {
      const s = JSON.parse(fs.readFileSync(path.join(lessonsDir, id, 'scene.json'), 'utf8'));
      s.integrator = { name: 'xpbd', dt: 2e-3, options: { substeps: 4 } };
      return { name: id, scene: s };
    });
  const lattice = JSON.parse(mod.generateScene('cube', JSON.stringify({ lattice: 5, c: 0.1 })));
  lattice.integrator = { name: 'xpbd', dt: 1 / 60, options: { substeps: 8, iterations: 4, tolerance: 1e-9 } };
  scenes.push({ name: 'damped lattice 5', scene: lattice });
  const steps = 300;
  for (const { name, scene } of scenes) {
    const file = path.join(tmp, 'scene.json');
    fs.writeFileSync(file, JSON.stringify(scene));
    let native;
    try {
      native = execFileSync(cli, ['hash', file, '--steps', String(steps)], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }).trim();
    } catch (e) {
      native = (e.stdout ?? '').trim();  // a run the monitor stopped still prints its last good state's hash
    }
    assert.match(native, /^[0-9a-f]{16}$/, `${name}: native hash`);
    for (const p of JSON.parse(mod.forcePaths())) {
      assert.equal(mod.setForcePath(p), true);
      const c = new mod.Controller();
      const loaded = [...c.handle(JSON.stringify({ type: 'load', scene: JSON.stringify(scene) })).reply].map((e) => JSON.parse(e));
      assert.deepEqual(loaded.filter((e) => e.type === 'error'), [], `${name}: wasm load`);
      const maxStep = JSON.parse(c.hello()).limits.max_step_n;
      for (let left = steps; left > 0 && c.status() !== 3 /* unstable: stopped at the last good state */; left -= maxStep)
        c.handle(JSON.stringify({ type: 'step', n: Math.min(left, maxStep) }));
      assert.equal(c.hash(), native, `${name}, wasm path ${p}`);
      c.delete();
    }
  }
  mod.setForcePath('auto');
  fs.rmSync(tmp, { recursive: true, force: true });
});
