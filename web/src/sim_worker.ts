// The local transport: a Web Worker running hooke::Controller compiled to wasm (the same state
// machine hooke-server runs). Messages in: protocol JSON text. Out: event JSON text and binary
// frames (transferred ArrayBuffers). The worker owns the clock: it calls advance() with the wall
// time since the last call and sends frames at the page's subscription rate.
/// <reference lib="webworker" />
import createHooke from '@wasm/hooke_wasm.mjs';
import wasmUrl from '@wasm/hooke_wasm.wasm?url';
import { lessonFiles } from './lessons';
import type { HookeModule, WasmController, WasmReply } from './wasm_types';

declare const self: DedicatedWorkerGlobalScope;

let ctl: WasmController;
let rateHz = 30;       // frames per second the page asked for
let strains = false;   // include spring strains in frames
let lastAdvance = performance.now();
let lastFrame = 0;
const inbox: string[] = [];
let started = false;

function post(r: WasmReply): void {
  for (const e of r.reply) self.postMessage(e);
  for (const e of r.broadcast) self.postMessage(e);
  if (r.subscribe) { rateHz = r.subscribe.rate_hz; strains = r.subscribe.strains; }
  if (r.frame) sendFrame();
}

function sendFrame(): void {
  const view = ctl.frame(Date.now(), strains);
  const copy = view.slice().buffer; // the view points into wasm memory: copy, then transfer
  self.postMessage(copy, [copy]);
  lastFrame = performance.now();
}

function handle(text: string): void {
  post(ctl.handle(text));
}

/// The real-time loop: a short timer; each tick advances by the wall time elapsed (the controller
/// bounds catch-up) and sends a frame when the subscription period has passed.
function tick(): void {
  const now = performance.now();
  const wall = (now - lastAdvance) / 1000;
  lastAdvance = now;
  const r = ctl.advance(wall);
  post(r);
  if (ctl.status() === 2 /* playing */ && rateHz > 0 && now - lastFrame >= 1000 / rateHz) sendFrame();
  const spent = performance.now() - now;
  // Keep the worker responsive to messages: never schedule back-to-back with no gap.
  setTimeout(tick, Math.max(1, 4 - spent));
}

self.onmessage = (e: MessageEvent) => {
  if (typeof e.data !== 'string') return;
  if (!started) inbox.push(e.data); else handle(e.data);
};

(async () => {
  const mod = (await createHooke({ locateFile: () => wasmUrl })) as HookeModule;
  ctl = new mod.Controller();
  for (const l of lessonFiles()) ctl.addLesson(l.id, l.scene, l.markdown, l.expected, l.json);
  started = true;
  self.postMessage(ctl.hello());
  for (const m of inbox.splice(0)) handle(m);
  lastAdvance = performance.now();
  tick();
})().catch((err) => {
  self.postMessage(JSON.stringify({ type: 'error', code: 'internal', message: `wasm failed to start: ${err}` }));
});
