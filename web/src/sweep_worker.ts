// Speed vs accuracy: a small work-precision sweep in its own worker (the live session keeps
// running). For each integrator and a ladder of steps h0 / 2^k, run the scene for the same number
// of simulated seconds and measure the largest position error against a reference run (RK4 at a
// quarter of the finest step), and the cost in force evaluations. Every run is a protocol session
// (hooke::Controller through the wasm bridge), driven by the same messages as the page's.
/// <reference lib="webworker" />
import createHooke from '@wasm/hooke_wasm.mjs';
import wasmUrl from '@wasm/hooke_wasm.wasm?url';
import { decodeFrame, type AdvisorEvent, type Control, type HelloEvent, type SimEvent } from './protocol';
import type { HookeModule, WasmController } from './wasm_types';

declare const self: DedicatedWorkerGlobalScope;

export interface SweepRequest { scene: string; integrators: string[]; levels: number; duration: number }
export interface SweepPoint { integrator: string; dt: number; error: number; evals: number; ms: number }
export type SweepMessage =
  | { type: 'start'; duration: number }
  | { type: 'progress'; done: number; total: number }
  | { type: 'point'; point: SweepPoint }
  | { type: 'done'; reference: { integrator: string; dt: number } }
  | { type: 'error'; message: string };

let mod: HookeModule | null = null;

/// One message to a session: its events, or an Error with the core's message.
function send(c: WasmController, msg: Control): SimEvent[] {
  const r = c.handle(JSON.stringify(msg));
  const events = [...r.reply, ...r.broadcast].map((t) => JSON.parse(t) as SimEvent);
  const err = events.find((e) => e.type === 'error');
  if (err) throw new Error((err as { message: string }).message);
  return events;
}

/// A session with the scene loaded, integrator and dt set.
function session(scene: string, integrator: string, dt: number): WasmController {
  const c = new mod!.Controller();
  try {
    send(c, { type: 'load', scene });
    send(c, { type: 'set_integrator', name: integrator });
    send(c, { type: 'set_dt', dt });
  } catch (e) { c.delete(); throw e; }
  return c;
}

/// Take n steps in messages of at most the session's max_step_n; false on a blow-up.
function steps(c: WasmController, n: number, maxStep: number): boolean {
  for (let left = n; left > 0; left -= maxStep) {
    send(c, { type: 'step', n: Math.min(left, maxStep) });
    if (c.status() === 3 /* unstable */) return false;
  }
  return true;
}

async function run(req: SweepRequest): Promise<void> {
  mod ??= (await createHooke({ locateFile: () => wasmUrl })) as HookeModule;
  const probe = new mod.Controller();
  const hello = JSON.parse(probe.hello()) as HelloEvent;
  const maxStep = hello.limits.max_step_n;
  let adv: AdvisorEvent;
  try {
    adv = send(probe, { type: 'load', scene: req.scene }).find((e): e is AdvisorEvent => e.type === 'advisor')!;
  } finally { probe.delete(); }
  // Top of the ladder per integrator: 80 % of its stable step (capped at the scene's dt times 4).
  const h0: Record<string, number> = {};
  for (const name of req.integrators) {
    const lim = adv.stable[name] ?? adv.dt;
    h0[name] = lim > 0 ? Math.min(0.8 * lim, 4 * adv.dt) : adv.dt;
  }
  const hMax = Math.max(...Object.values(h0));
  const steps0 = Math.max(4, Math.round(req.duration / hMax));
  const T = steps0 * hMax; // every run ends at this time: n_k * h_k = T exactly up to rounding
  self.postMessage({ type: 'start', duration: T } satisfies SweepMessage);
  const hMin = Math.min(...Object.values(h0)) / 2 ** (req.levels - 1);
  const nRef = Math.ceil(T / (hMin / 4));
  const hRef = T / nRef;
  const total = req.integrators.length * req.levels + 1;
  let done = 0;
  const ref = session(req.scene, 'rk4', hRef);
  steps(ref, nRef, maxStep);
  self.postMessage({ type: 'progress', done: ++done, total } satisfies SweepMessage);
  for (const name of req.integrators) {
    for (let k = 0; k < req.levels; k++) {
      const n = Math.ceil(T / (h0[name] / 2 ** k));
      const h = T / n;
      const s = session(req.scene, name, h);
      const t0 = performance.now();
      const ok = steps(s, n, maxStep);
      const ms = performance.now() - t0;
      if (ok) {
        const frame = decodeFrame(s.frame(Date.now(), false).slice().buffer, hello.frame.diagnostics);
        const point: SweepPoint = { integrator: name, dt: h, error: s.maxPositionDifference(ref), evals: frame.named.force_evals, ms };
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
