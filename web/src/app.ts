// The page's model of one simulation session: it sends protocol messages, keeps the newest frame
// and the model (from `loaded`), feeds the view, plots, gauge and inspector, and handles blow-ups
// (pause, advisor message, rewind to the last good snapshot, "use stable dt").
import { type AdvisorEvent, type BlowupEvent, type Control, type EditedValues, type ErrorEvent, type Frame, type Loaded, type SimEvent, type Status } from './protocol';
import { errorText } from './i18n_page';
import { SocketSession, WorkerSession, type Session, type SessionHandlers } from './transport';
import type { Edit } from './history';

export type Role = 'solo' | 'teacher' | 'viewer';

export interface AppListener {
  loaded(m: Loaded): void;
  status(s: Status): void;
  advisor(a: AdvisorEvent): void;
  blowup(b: BlowupEvent, rewound: Promise<number | null>): void;
  error(message: string, event?: ErrorEvent): void;
  classInfo(code: string, role: Role, viewers: number): void;
  edited(): void;
  closed(why: string): void;
  /// Every event as it arrives (the class dashboard reads roster, students, handin, class).
  event?(e: SimEvent): void;
}

/// A simulation session and what the page knows about it.
export class SimClient {
  session: Session;
  model: Loaded | null = null;
  frame: Frame | null = null;
  frameCount = 0;
  status: Status = 'empty';
  advisor: AdvisorEvent | null = null;
  role: Role = 'solo';
  rate = 1;
  lastBlowup: BlowupEvent | null = null;
  events: SimEvent[] = [];  // recent events (tests and debugging)
  /// Called with every frame as it arrives (the page draws only the newest; the description needs each).
  frameListeners: ((f: Frame) => void)[] = [];
  readonly eventHooks: ((e: SimEvent) => void)[] = [];  // every event, after the client's own handling
  private nextReq = 1;
  private pending = new Map<string, { resolve: (e: SimEvent) => void; reject: (e: Error) => void; type: string }>();
  private goodSnapshot = false;
  private lastSnapshotMs = 0;

  constructor(where: 'worker' | { url: string; resume?: boolean }, private listener: AppListener, readonly name = 'main') {
    const h: SessionHandlers = {
      onEvent: (e) => this.onEvent(e),
      onFrame: (f) => { this.frame = f; this.frameCount++; this.maybeSnapshot(f); for (const l of this.frameListeners) l(f); },
      onClose: (why) => listener.closed(why),
    };
    this.session = where === 'worker' ? new WorkerSession(h) : new SocketSession(where.url, h, where.resume);
  }

  get where(): 'worker' | 'server' { return this.session.where; }
  get readOnly(): boolean { return this.role === 'viewer'; }

  send(msg: Control): void { this.session.send(msg); }

  /// Send and wait for the reply event of type `type` carrying the same req (or its error).
  ask(msg: Control, type: string, timeoutMs = 10000): Promise<SimEvent> {
    const req = `${this.name}-${this.nextReq++}`;
    return new Promise((resolve, reject) => {
      this.pending.set(req, { resolve, reject, type });
      this.send({ ...msg, req });
      setTimeout(() => { if (this.pending.delete(req)) reject(new Error(`no ${type} reply to ${msg.type}`)); }, timeoutMs);
    });
  }

  async scene(): Promise<Record<string, unknown>> {
    const e = (await this.ask({ type: 'get_scene' }, 'scene')) as { scene: Record<string, unknown> };
    return e.scene;
  }

  edit(edits: Edit[]): void { this.send({ type: 'edit', edit: edits.length === 1 ? edits[0] : edits }); }

  close(): void { this.session.close(); }

  /// Periodic "good" snapshot while the run is healthy: the rewind target after a blow-up.
  private maybeSnapshot(f: Frame): void {
    if (this.readOnly || f.status !== 'playing') return;
    const now = performance.now();
    if (now - this.lastSnapshotMs > 2000 && f.named.level !== 2) {  // 2: unstable
      this.lastSnapshotMs = now;
      this.send({ type: 'snapshot', name: 'good' });
    }
  }

  private onEvent(e: SimEvent): void {
    this.events.push(e);
    if (this.events.length > 300) this.events.splice(0, 100);
    this.listener.event?.(e);
    const req = (e as { req?: unknown }).req;
    let answered = false;  // an error that a pending ask() receives is reported by its caller
    if (typeof req === 'string' && this.pending.has(req)) {
      const p = this.pending.get(req)!;
      if (e.type === 'error') { this.pending.delete(req); answered = true; p.reject(new Error(errorText(e))); }
      else if (e.type === p.type) { this.pending.delete(req); p.resolve(e); }
    } else if (req === undefined && e.type !== 'error') {
      // Broadcast events (loaded, class) may come without the req: the oldest ask of that type takes it.
      for (const [k, p] of this.pending) if (p.type === e.type) { this.pending.delete(k); p.resolve(e); break; }
    }
    switch (e.type) {
      case 'hello': this.role = e.role; break;
      case 'loaded':
        this.model = e;
        if ((e.reason === 'load' || e.reason === 'reset') && !this.readOnly) {
          this.send({ type: 'snapshot', name: 'good' });
          this.goodSnapshot = true;
          this.lastSnapshotMs = performance.now();
        }
        this.listener.loaded(e);
        break;
      case 'status': this.status = e.status; this.rate = e.rate; this.listener.status(e.status); break;
      case 'advisor': this.advisor = e; this.listener.advisor(e); break;
      case 'blowup': this.onBlowup(e); break;
      case 'edited': this.showEdited(e.values); this.listener.edited(); break;
      case 'class': this.role = e.role; this.listener.classInfo(e.code, e.role, e.viewers); break;
      case 'error': if (!answered) this.listener.error(e.message, e); break;
      default: break;
    }
    for (const hook of this.eventHooks) hook(e);
  }

  private onBlowup(b: BlowupEvent): void {
    this.lastBlowup = b;
    // The run is paused at the core's last good state; rewind further, to the page's last good
    // snapshot, so the student sees the motion from a healthy moment again.
    const rewound = this.goodSnapshot && !this.readOnly
      ? this.ask({ type: 'restore', name: 'good' }, 'loaded').then((ev) => (ev as Loaded).t).catch(() => null)
      : Promise.resolve(null);
    this.listener.blowup(b, rewound);
  }

  /// Keep the local model copy in step with accepted edits: the values come from the core's
  /// answer (a structural edit also sends a whole new `loaded` model).
  private showEdited(v: EditedValues | undefined): void {
    const m = this.model;
    if (!m || !v) return;
    for (const s of v.springs) {
      if (m.spring_ids[s.index] !== s.id) continue;  // a `loaded` with the new spring order follows
      m.k[s.index] = s.k; m.c[s.index] = s.c; m.rest[s.index] = s.rest;
    }
    for (const p of v.particles) if (m.ids[p.index] === p.id) m.mass[p.index] = p.m;
    m.dt = v.dt;
    m.integrator = v.integrator;
  }
}
