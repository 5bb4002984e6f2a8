// Share and export: the scene and settings compressed into the URL (deflate + base64url in the
// fragment, so it never reaches a server log), "save" to a short link on hooke-server
// (POST /api/scenes), downloads of the plotted series (CSV, JSON) and a PNG of the view.
import { t } from './i18n';

export interface Shared {
  scene: unknown;          // the scene object (scene format), edits included
  lesson?: string;         // lesson it came from (for the lesson text)
  rate?: number;           // real-time rate [-]
  compare?: string | null; // second integrator, if comparing
}

function toBase64Url(bytes: Uint8Array): string {
  let bin = '';
  for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function fromBase64Url(text: string): Uint8Array {
  const b64 = text.replace(/-/g, '+').replace(/_/g, '/') + '='.repeat((4 - (text.length % 4)) % 4);
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

async function pipe(bytes: Uint8Array, stream: CompressionStream | DecompressionStream): Promise<Uint8Array> {
  const out = new Blob([bytes as BlobPart]).stream().pipeThrough(stream);
  return new Uint8Array(await new Response(out).arrayBuffer());
}

/// "#s=..." for the current scene and settings.
export async function encodeShare(s: Shared): Promise<string> {
  const bytes = new TextEncoder().encode(JSON.stringify(s));
  return 's=' + toBase64Url(await pipe(bytes, new CompressionStream('deflate-raw')));
}

/// The shared state in a URL fragment, or null when there is none. Throws on a corrupt link.
export async function decodeShare(hash: string): Promise<Shared | null> {
  const m = /(?:^#|&)s=([A-Za-z0-9_-]+)/.exec(hash);
  if (!m) return null;
  const bytes = await pipe(fromBase64Url(m[1]), new DecompressionStream('deflate-raw'));
  const s = JSON.parse(new TextDecoder().decode(bytes)) as Shared;
  if (!s || typeof s !== 'object' || !('scene' in s)) throw new Error(t('share.noScene'));
  return s;
}

/// Save on the server; returns the short id.
export async function saveScene(scene: unknown): Promise<string> {
  const r = await fetch('api/scenes', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(scene) });
  const body = (await r.json().catch(() => ({}))) as { id?: string; error?: { message?: string } | string };
  if (!r.ok) {
    const why = typeof body.error === 'string' ? body.error : body.error?.message ?? '';
    throw new Error(t('share.saveFailed', { status: r.status, why }));
  }
  const id = body.id;
  if (!id) throw new Error(t('share.noId'));
  return id;
}

export async function loadSavedScene(id: string): Promise<unknown> {
  const r = await fetch(`api/scenes/${encodeURIComponent(id)}`);
  if (!r.ok) throw new Error(t('share.loadFailed', { id, status: r.status }));
  const body = (await r.json()) as { scene?: unknown };
  return body.scene ?? body;
}

export function download(name: string, data: string | Blob, type = 'text/plain'): void {
  const blob = typeof data === 'string' ? new Blob([data], { type }) : data;
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

export function downloadCanvasPng(canvas: HTMLCanvasElement, name: string): void {
  canvas.toBlob((b) => { if (b) download(name, b); }, 'image/png');
}
