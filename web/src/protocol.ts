// The session protocol of docs/protocol.md (version 1), as the page reads it: event types and the
// binary frame layout. The same bytes come from the Web Worker (wasm core) and from hooke-server.

export const FRAME_MAGIC = 0x52464b48; // bytes "H K F R"
export const FRAME_HEADER_BYTES = 56;
export const PROTOCOL_VERSION = 1;

/// The stability levels of the `level` diagnostic (0, 1, 2) and of the advisor event.
export const LEVELS = ['ok', 'warning', 'unstable'] as const;

export type Status = 'empty' | 'paused' | 'playing' | 'unstable';
const STATUS_CODES: Status[] = ['empty', 'paused', 'playing', 'unstable'];

export interface Frame {
  seq: number;
  status: Status;
  behind: boolean;
  t: number;          // simulation time [s]
  sendMs: number;     // transport clock [ms since epoch]
  n: number;          // particles
  s: number;          // springs
  revision: number;   // model revision (low 32 bits)
  hash: bigint;       // hooke::state_hash
  diag: Float64Array; // diagnostics, in the order of hello's frame.diagnostics
  /// The same diagnostics by their name in hello's frame.diagnostics (e.g. named.Lz, named.vibration);
  /// a name the session does not send is undefined.
  named: Readonly<Record<string, number>>;
  positions: Float32Array; // 3n, model order [m]
  strains: Float32Array | null; // s, scene order [-]
}

/// Decode one binary frame; throws with the reason on a malformed buffer. `names` are the
/// diagnostics' names from the session's hello (docs/protocol.md: the one source of the order).
export function decodeFrame(buf: ArrayBuffer, names: readonly string[] = []): Frame {
  if (buf.byteLength < FRAME_HEADER_BYTES) throw new Error(`frame: ${buf.byteLength} bytes is shorter than the header`);
  const dv = new DataView(buf);
  const magic = dv.getUint32(0, true);
  if (magic !== FRAME_MAGIC) throw new Error(`frame: bad magic 0x${magic.toString(16)}`);
  const version = dv.getUint16(4, true);
  if (version !== PROTOCOL_VERSION) throw new Error(`frame: protocol version ${version}, expected ${PROTOCOL_VERSION}`);
  const flags = dv.getUint16(6, true);
  const n = dv.getUint32(32, true), s = dv.getUint32(36, true), d = dv.getUint32(40, true);
  const hasStrains = (flags & 1) !== 0;
  const need = FRAME_HEADER_BYTES + 8 * d + 12 * n + (hasStrains ? 4 * s : 0);
  if (buf.byteLength < need) throw new Error(`frame: ${buf.byteLength} bytes, header announces ${need}`);
  const posOff = FRAME_HEADER_BYTES + 8 * d;
  const diag = new Float64Array(buf, FRAME_HEADER_BYTES, d);
  const named: Record<string, number> = {};
  names.forEach((name, i) => { if (i < d) named[name] = diag[i]; });
  return {
    seq: dv.getUint32(8, true),
    status: STATUS_CODES[dv.getUint32(12, true)] ?? 'empty',
    behind: (flags & 2) !== 0,
    t: dv.getFloat64(16, true),
    sendMs: dv.getFloat64(24, true),
    n, s,
    revision: dv.getUint32(44, true),
    hash: dv.getBigUint64(48, true),
    diag, named,
    positions: new Float32Array(buf, posOff, 3 * n),
    strains: hasStrains ? new Float32Array(buf, posOff + 12 * n, s) : null,
  };
}

export interface Plane { point: number[]; normal: number[]; reach: number; strength: number; friction: number; damping: number }

/// The `loaded` event: the model in model order.
export interface Loaded {
  type: 'loaded';
  source?: { lesson?: string; scene?: boolean };
  name: string; description: string; revision: number; t: number;
  ids: string[]; scene_index: number[]; mass: number[]; pinned: boolean[];
  springs: [number, number][]; spring_ids: string[]; rest: number[]; k: number[]; c: number[];
  planes: Plane[]; gravity: number[]; integrator: string; dt: number;
  tracked: Record<string, number>;          // the role particles keyed by their ids (older pages)
  roles: { pivot?: number; axis?: number };  // model indices of the scene's role particles
  reason: 'load' | 'reset' | 'restore' | 'edit' | 'param';  // param: built again by set_param
}

export interface StatusEvent { type: 'status'; status: Status; t: number; rate: number; dt: number; integrator: string; behind: boolean }
/// The advisor's warning that its advice may not hold (docs/protocol.md, "advisor").
/// A coded message's numbers (null: not finite) and texts by name (docs/protocol.md, "Message codes").
export type MessageParams = Record<string, number | string | null>;
export interface AdvisorWarning { code: string; message: string; value: number | null; limit: number; params?: MessageParams }
export interface AdvisorEvent {
  type: 'advisor'; omega_max: number; omega_body: number; omega_step: number; zeta: number; dt: number; t: number;
  integrator: string; h_omega: number; basis: string | null; stable_basis: Record<string, string>;
  warnings: AdvisorWarning[];
  limit: number | null; ratio: number; stable_dt: number | null; stable: Record<string, number | null>;
  level: 'ok' | 'warning' | 'unstable';
  /// The accuracy dial's choice (scene loaded with integrator "auto").
  auto?: {
    target: number; horizon: number; met: boolean; predicted_error: number; evals_per_second: number; summary: string; code?: string; params?: MessageParams;
    /// "position" (predicted_error, target in m) or "observable" (relative errors of `observables`, read over `cycles` cycles)
    measure?: 'position' | 'observable'; wall_per_second?: number | null; dt?: number; tol?: number; cycles?: number;
    observables?: Record<string, { reference: number | null; predicted: number | null }>;
  };
}
export interface BlowupEvent { type: 'blowup'; t_detected: number; t_good: number; h: number; omega_max: number; stable_dt: number | null; reason: string; message: string; code?: string; reason_code?: string; params?: MessageParams }
export interface ErrorEvent { type: 'error'; code: string; message: string; pointer?: string; req?: unknown; issues?: { pointer: string; message: string }[] }
/// One integrator of the core (hello.integrators): `limit` is its h*omega stability limit on the
/// undamped mode (0: no step is stable, null: every step is).
export interface IntegratorInfo { name: string; label: string; adaptive: boolean; implicit: boolean; constraints: boolean; limit: number | null }
export interface HelloEvent {
  type: 'hello'; protocol: number; version: string; transport: 'server' | 'worker'; role: 'solo' | 'teacher' | 'viewer';
  limits: Record<string, number>;
  frame: { magic: number; version: number; header_bytes: number; diagnostics: string[]; diagnostic_units: string[] };
  integrators: IntegratorInfo[];
}
export interface ClassEvent { type: 'class'; code: string; role: 'solo' | 'teacher' | 'viewer'; viewers: number }
/// What the accepted edits changed, as the core's model now has it (the page applies these values, never the edits).
export interface EditedValues {
  dt: number; integrator: string;
  springs: { index: number; id: string; k: number; c: number; rest: number }[];
  particles: { index: number; id: string; m: number; pinned: boolean }[];
}
export interface EditedEvent { type: 'edited'; edits: Record<string, unknown>[]; revision: number; values: EditedValues }
export interface SnapshotEvent { type: 'snapshot'; name: string; t: number; revision: number; names: string[] }
export interface SceneEvent { type: 'scene'; scene: Record<string, unknown> }

export type SimEvent = Loaded | StatusEvent | AdvisorEvent | BlowupEvent | ErrorEvent | HelloEvent | ClassEvent |
  EditedEvent | SnapshotEvent | SceneEvent | { type: 'subscribed' | 'pong' | 'param' | 'watching'; [k: string]: unknown };

/// A control message (docs/protocol.md "Client -> simulation").
export type Control = { type: string; req?: unknown; [k: string]: unknown };
