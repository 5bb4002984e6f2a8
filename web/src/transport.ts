// One protocol, two transports (ARCHITECTURE): the page talks to a simulation through `Session`,
// backed either by a Web Worker running the wasm core or by a WebSocket to hooke-server.
// The page never needs to know which, except to show where the simulation runs.
import { decodeFrame, type Control, type Frame, type HelloEvent, type SimEvent } from './protocol';
import { t } from './i18n';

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
    this.worker.onerror = (e) => { console.error('worker error', e.message); h.onClose?.(t('conn.workerFailed', { why: e.message })); };
  }

  send(msg: Control): void {
    const text = JSON.stringify(msg);
    if (this.open) this.worker.postMessage(text); else this.queue.push(text);
  }

  close(): void { this.worker.terminate(); }
}

/// What this tab's server connection is, kept in the tab's sessionStorage (never in the URL, never
/// logged): the class it hosts (with the teacher token) or watches, else the resume token of its
/// private session. A reconnect (or a reload of the page) sends the matching host, join or resume.
export interface SavedConnection { class?: string; role?: 'teacher' | 'viewer'; token?: string; resume?: string }
const savedKey = 'hooke-connection';

export function savedConnection(): SavedConnection | null {
  try {
    const s = JSON.parse(sessionStorage.getItem(savedKey) ?? 'null') as SavedConnection | null;
    return s && (s.class || s.resume) ? s : null;
  } catch { return null; }
}
function saveConnection(s: SavedConnection | null): void {
  try { if (s && (s.class || s.resume)) sessionStorage.setItem(savedKey, JSON.stringify(s)); else sessionStorage.removeItem(savedKey); } catch { /* storage off */ }
}

/// Reconnect delays: exponential from 250 ms, capped at 8 s, each drawn in [50 %, 100 %] of its
/// step (jitter, so a classroom whose Wi-Fi comes back does not reconnect in one burst).
export function reconnectDelayMs(attempt: number, random: () => number = Math.random): number {
  const step = Math.min(8000, 250 * 2 ** Math.min(attempt, 10));
  return step * (0.5 + 0.5 * random());
}

/// The req of the messages a reconnect sends by itself (an error answering one clears what was saved).
const reconnectReq = 'hooke-reconnect';
/// Messages kept while disconnected (the oldest dropped beyond).
const maxQueued = 256;

/// The simulation on hooke-server over a WebSocket (same messages). When the connection drops
/// without close() being called, it reconnects by itself and resumes what it was.
export class SocketSession implements Session {
  readonly where = 'server' as const;
  readonly ready: Promise<void>;
  readonly hello: Promise<HelloEvent>;
  /// Connections opened after the first one (tests and the status line).
  reconnects = 0;
  connected = false;
  private ws!: WebSocket;
  private queue: string[] = [];
  private closed = false;
  private attempt = 0;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private saved: SavedConnection;
  private lastSubscribe: string | null = null;
  private rx: Receiver;
  private opened!: () => void;
  private failed!: (e: Error) => void;

  /// `resume`: resume what this tab's sessionStorage says (a reloaded page) on the first connection
  /// too; otherwise only reconnects resume, and a new session starts from what is saved cleared.
  constructor(private url: string, private h: SessionHandlers, resume = false) {
    this.saved = resume ? (savedConnection() ?? {}) : {};
    if (!resume) saveConnection(null);
    this.ready = new Promise((resolve, reject) => { this.opened = resolve; this.failed = reject; });
    this.rx = new Receiver(h);
    this.hello = this.rx.hello;
    this.connect(resume);
  }

  private connect(resume: boolean): void {
    const ws = new WebSocket(this.url);
    this.ws = ws;
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => {
      this.connected = true;
      this.attempt = 0;
      if (resume) this.resume();
      for (const m of this.queue) ws.send(m);
      this.queue = [];
      this.opened();
    };
    ws.onerror = () => { if (this.reconnects === 0 && !this.connected) this.failed(new Error(t('conn.cannotConnect', { url: this.url }))); };
    ws.onmessage = (e: MessageEvent) => {
      if (typeof e.data === 'string') this.observe(e.data);
      this.rx.dispatch(e.data);
    };
    ws.onclose = (e) => {
      const was = this.connected;
      this.connected = false;
      if (this.closed || ws !== this.ws) return;
      const delay = reconnectDelayMs(this.attempt++);
      if (was) this.h.onClose?.(t('conn.closed', { code: e.code, reason: e.reason ? `: ${e.reason}` : '' }));
      this.timer = setTimeout(() => { this.timer = null; this.reconnects++; this.connect(true); }, delay);
    };
  }

  /// After a reconnect: back into the class (teacher or student) or the private session, with the
  /// frame subscription this page had.
  private resume(): void {
    const s = this.saved;
    if (s.class && s.role === 'teacher' && s.token) this.ws.send(JSON.stringify({ type: 'host', class: s.class, token: s.token, req: reconnectReq }));
    else if (s.class && s.role === 'viewer') this.ws.send(JSON.stringify({ type: 'join', class: s.class, req: reconnectReq }));
    else if (s.resume) this.ws.send(JSON.stringify({ type: 'resume', token: s.resume, req: reconnectReq }));
    if (this.lastSubscribe) this.ws.send(this.lastSubscribe);
  }

  /// What the server says about this connection: its resume token, its class role.
  private observe(text: string): void {
    if (!text.includes('"resumable"') && !text.includes('"class"') && !text.includes(reconnectReq)) return;
    let e: { type?: string; token?: string; code?: string | null; role?: string; req?: unknown };
    try { e = JSON.parse(text) as typeof e; } catch { return; }
    if (e.type === 'resumable' && typeof e.token === 'string') this.saved.resume = e.token;
    else if (e.type === 'class' && (e.role === 'solo' || !e.code)) { delete this.saved.class; delete this.saved.role; delete this.saved.token; }
    else if (e.type === 'error' && e.req === reconnectReq) this.saved = {};  // that class or session is gone
    else return;
    saveConnection(this.saved);
  }

  send(msg: Control): void {
    if (msg.type === 'host' && typeof msg.class === 'string' && typeof msg.token === 'string') this.saved = { ...this.saved, class: msg.class, role: 'teacher', token: msg.token };
    else if (msg.type === 'join' && typeof msg.class === 'string') this.saved = { ...this.saved, class: msg.class, role: 'viewer', token: undefined };
    else if (msg.type === 'leave') this.saved = { resume: this.saved.resume };
    if (msg.type === 'host' || msg.type === 'join' || msg.type === 'leave') saveConnection(this.saved);
    const text = JSON.stringify(msg);
    if (msg.type === 'subscribe') this.lastSubscribe = text;
    if (this.ws.readyState === WebSocket.OPEN) this.ws.send(text);
    else {
      this.queue.push(text);
      if (this.queue.length > maxQueued) this.queue.shift();
    }
  }

  /// Close the socket as a network failure would (it then reconnects): tests, "reconnect now".
  interrupt(): void { this.ws.close(4000, 'interrupted'); }

  close(): void {
    this.closed = true;
    if (this.timer) clearTimeout(this.timer);
    saveConnection(null);
    this.ws.close();
  }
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
