// One protocol, two transports (ARCHITECTURE): the page talks to a simulation through `Session`,
// backed either by a Web Worker running the wasm core or by a WebSocket to hooke-server.
// The page never needs to know which, except to show where the simulation runs.
import { decodeFrame, type Control, type Frame, type HelloEvent, type SimEvent } from './protocol';

export type Where = 'worker' | 'server';

export interface Session {
  readonly where: Where;
  send(msg: Control): void;
  close(): void;
  /// Resolves when the transport is open (the worker's wasm is loaded / the socket is connected).
  ready: Promise<void>;
  /// Resolves with the session's first hello: its integrators, diagnostics layout and limits.
  hello: Promise<HelloEvent>;
}

export interface SessionHandlers {
  onEvent(ev: SimEvent): void;
  onFrame(frame: Frame): void;
  onClose?(why: string): void;
}

/// Reads what one session sends: events, and frames decoded with the diagnostics names of its hello.
class Receiver {
  readonly hello: Promise<HelloEvent>;
  private names: readonly string[] = [];
  private gotHello!: (h: HelloEvent) => void;

  constructor(private h: SessionHandlers) {
    this.hello = new Promise((r) => { this.gotHello = r; });
  }

  dispatch(data: unknown): void {
    if (typeof data === 'string') {
      let ev: SimEvent;
      try { ev = JSON.parse(data) as SimEvent; } catch (e) { console.warn('bad event JSON', e); return; }
      if (ev.type === 'hello') { this.names = ev.frame?.diagnostics ?? []; this.gotHello(ev); }
      this.h.onEvent(ev);
    } else if (data instanceof ArrayBuffer) {
      this.h.onFrame(decodeFrame(data, this.names));
    }
  }
}

/// The simulation in a Web Worker (local mode: works with no server at all).
export class WorkerSession implements Session {
  readonly where = 'worker' as const;
  readonly ready: Promise<void>;
  readonly hello: Promise<HelloEvent>;
  private worker: Worker;
  private queue: string[] = [];
  private open = false;

  constructor(h: SessionHandlers) {
    this.worker = new Worker(new URL('./sim_worker.ts', import.meta.url), { type: 'module' });
    const rx = new Receiver(h);
    this.hello = rx.hello;
    // The worker's first event is its hello: it has loaded the wasm core and takes messages.
    this.ready = rx.hello.then(() => {
      this.open = true;
      for (const m of this.queue) this.worker.postMessage(m);
      this.queue = [];
    });
    this.worker.onmessage = (e: MessageEvent) => rx.dispatch(e.data);
    this.worker.onerror = (e) => { console.error('worker error', e.message); h.onClose?.(`worker failed: ${e.message}`); };
  }

  send(msg: Control): void {
    const text = JSON.stringify(msg);
    if (this.open) this.worker.postMessage(text); else this.queue.push(text);
  }

  close(): void { this.worker.terminate(); }
}

/// The simulation on hooke-server over a WebSocket (same messages).
export class SocketSession implements Session {
  readonly where = 'server' as const;
  readonly ready: Promise<void>;
  readonly hello: Promise<HelloEvent>;
  private ws: WebSocket;
  private queue: string[] = [];

  constructor(url: string, h: SessionHandlers) {
    this.ws = new WebSocket(url);
    this.ws.binaryType = 'arraybuffer';
    this.ready = new Promise((resolve, reject) => {
      this.ws.onopen = () => {
        for (const m of this.queue) this.ws.send(m);
        this.queue = [];
        resolve();
      };
      this.ws.onerror = () => reject(new Error(`cannot connect to ${url}`));
    });
    const rx = new Receiver(h);
    this.hello = rx.hello;
    this.ws.onmessage = (e: MessageEvent) => rx.dispatch(e.data);
    this.ws.onclose = (e) => h.onClose?.(`server connection closed (${e.code}${e.reason ? ': ' + e.reason : ''})`);
  }

  send(msg: Control): void {
    const text = JSON.stringify(msg);
    if (this.ws.readyState === WebSocket.OPEN) this.ws.send(text); else this.queue.push(text);
  }

  close(): void { this.ws.close(); }
}

/// Server configuration from GET /api/config, or null when the page is served statically.
export interface ServerConfig { ws_port: number; ws_path?: string; ws_url?: string | null; version?: string; limits?: Record<string, number> }

export async function fetchServerConfig(): Promise<ServerConfig | null> {
  try {
    const r = await fetch('api/config', { headers: { Accept: 'application/json' } });
    if (!r.ok || !(r.headers.get('content-type') ?? '').includes('json')) return null;
    return (await r.json()) as ServerConfig;
  } catch {
    return null;
  }
}

export function socketUrl(cfg: ServerConfig): string {
  if (cfg.ws_url) return cfg.ws_url;
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${location.hostname}:${cfg.ws_port}${cfg.ws_path ?? '/ws'}`;
}
