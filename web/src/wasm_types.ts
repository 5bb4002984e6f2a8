// Types of the embind module built from web/wasm (bindings.cpp, protocol_bridge.cpp).

export interface WasmReply {
  reply: string[];
  broadcast: string[];
  frame: boolean;
  subscribe: { rate_hz: number; strains: boolean } | null;
}

/// hooke::Controller (docs/protocol.md): the page's worker and the sweep drive the core through it.
export interface WasmController {
  addLesson(id: string, scene: string, markdown: string, expected: string, lessonJson: string): void;
  handle(text: string): WasmReply;
  advance(wallSeconds: number): WasmReply;
  frame(sendMs: number, strains: boolean): Uint8Array;
  hello(): string;
  status(): number;
  loaded(): boolean;
  hash(): string;
  time(): number;
  /// Largest coordinate difference to another session of the same model, in double precision [m].
  maxPositionDifference(other: WasmController): number;
  delete(): void;
}

export interface HookeModule {
  Controller: new () => WasmController;
  generateScene(kind: string, paramsJson: string): string;
}
