// Speed vs accuracy: a small work-precision sweep in its own worker (the live session keeps
// running). For each integrator and a ladder of steps h0 / 2^k, run the scene for the same number
// of simulated seconds and measure the largest position error against a reference run (RK4 at a
// quarter of the finest step), and the cost in force evaluations.
/// <reference lib="webworker" />
import createHooke from '@wasm/hooke_wasm.mjs';
import wasmUrl from '@wasm/hooke_wasm.wasm?url';
import type { HookeModule, WasmSim } from './wasm_types';

declare const self: DedicatedWorkerGlobalScope;

export interface SweepRequest { scene: string; integrators: string[]; levels: number; duration: number }
export interface SweepPoint { integrator: string; dt: number; error: number; evals: number; ms: number }
export type SweepMessage =
  | { type: 'progress'; done: number; total: number }
  | { type: 'point'; point: SweepPoint }
  | { type: 'done'; reference: { integrator: string; dt: number } }
  | { type: 'error'; message: string };

let mod: HookeModule | null = null;

function sim(scene: string, integrator: string, dt: number): WasmSim {
  const s = new mod!.Sim();
  const err = s.load(scene) || s.setIntegrator(integrator) || s.setDt(dt);
  if (err) { s.delete(); throw new Error(err); }
  return s;
}

async function run(req: SweepRequest): Promise<void> {
  mod ??= (await createHooke({ locateFile: () => wasmUrl })) as HookeModule;
  const slots = JSON.parse(mod.diagSlots()) as Record<string, number>;
  const probe = new mod.Sim();
  const e = probe.load(req.scene);
  if (e) { probe.delete(); throw new Error(e); }
  const adv = JSON.parse(probe.advisor()) as { limits: { integrator: string; stable_dt: number }[]; dt: number };
  probe.delete();
  // Top of the ladder per integrator: 80 % of its stable step (capped at the scene's dt times 4).
  const h0: Record<string, number> = {};
  for (const name of req.integrators) {
    const lim = adv.limits.find((l) => l.integrator === name)?.stable_dt ?? adv.dt;
    h0[name] = lim > 0 ? Math.min(0.8 * lim, 4 * adv.dt) : adv.dt;
  }
  const hMax = Math.max(...Object.values(h0));
  const steps0 = Math.max(4, Math.round(req.duration / hMax));
  const T = steps0 * hMax; // every run ends at this time: n_k * h_k = T exactly up to rounding
  const hMin = Math.min(...Object.values(h0)) / 2 ** (req.levels - 1);
  const nRef = Math.ceil(T / (hMin / 4));
  const hRef = T / nRef;
  const total = req.integrators.length * req.levels + 1;
  let done = 0;
  const ref = sim(req.scene, 'rk4', hRef);
  ref.step(nRef);
  self.postMessage({ type: 'progress', done: ++done, total } satisfies SweepMessage);
  for (const name of req.integrators) {
    for (let k = 0; k < req.levels; k++) {
      const n = Math.ceil(T / (h0[name] / 2 ** k));
      const h = T / n;
      const s = sim(req.scene, name, h);
      const t0 = performance.now();
      const status = s.step(n);
      const ms = performance.now() - t0;
      const evals = s.diag()[slots.force_evals];
      if (status === 0) {
        const point: SweepPoint = { integrator: name, dt: h, error: s.maxPositionDifference(ref), evals, ms };
        self.postMessage({ type: 'point', point } satisfies SweepMessage);
      }
      s.delete();
      self.postMessage({ type: 'progress', done: ++done, total } satisfies SweepMessage);
      await new Promise((r) => setTimeout(r, 0)); // let progress messages out
    }
  }
  ref.delete();
  self.postMessage({ type: 'done', reference: { integrator: 'rk4', dt: hRef } } satisfies SweepMessage);
}

self.onmessage = (e: MessageEvent<SweepRequest>) => {
  run(e.data).catch((err) => self.postMessage({ type: 'error', message: String(err) } satisfies SweepMessage));
};
