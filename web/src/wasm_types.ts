// Types of the embind module built from web/wasm (bindings.cpp, protocol_bridge.cpp).

export interface WasmReply {
  reply: string[];
  broadcast: string[];
  frame: boolean;
  subscribe: { rate_hz: number; strains: boolean } | null;
}

/// hooke::Controller (docs/protocol.md) behind the worker transport.
export interface WasmController {
  addLesson(id: string, scene: string, markdown: string, expected: string): void;
  handle(text: string): WasmReply;
  advance(wallSeconds: number): WasmReply;
  frame(sendMs: number, strains: boolean): Uint8Array;
  hello(): string;
  status(): number;
  loaded(): boolean;
  hash(): string;
  time(): number;
  delete(): void;
}

/// hooke::Simulation behind WasmSim (direct use: sweeps, tests, benchmarks).
export interface WasmSim {
  load(json: string): string;
  loaded(): boolean;
  step(n: number): number;
  runUntil(t: number): number;
  reset(): void;
  applyEdit(json: string): string;
  setIntegrator(name: string): string;
  setDt(dt: number): string;
  clearBlowup(): void;
  positions(): Float64Array;
  strains(): Float64Array;
  diag(): Float64Array;
  info(): string;
  diagnostics(): string;
  advisor(): string;
  blowup(): string;
  sceneJson(): string;
  hash(): string;
  time(): number;
  snapshot(): number;
  restore(slot: number): string;
  dropSnapshot(slot: number): void;
  maxPositionDifference(other: WasmSim): number;
  delete(): void;
}

export interface HookeModule {
  Controller: new () => WasmController;
  Sim: new () => WasmSim;
  validateScene(json: string): string;
  integratorNames(): string;
  stabilityLimit(name: string, zeta: number): number;
  diagSlots(): string;
  generateScene(kind: string, paramsJson: string): string;
}
