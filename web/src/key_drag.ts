// Drag from the keyboard: with a particle selected (the "Select" model list, a click or a
// shift-click), G (or Enter on the focused 3D view) grabs it with the core's drag spring, as a
// pointer drag does (drag.ts); the arrow keys then pull the spring's end in the view plane (right,
// left, up, down on the screen; Shift for steps ten times finer), PageUp / PageDown toward or away
// from the viewer, and G or Escape lets go. Each grab, pull and release is said through the live
// region, and the `?` help lists the keys.
import { announce, shortcutBlocked } from './a11y';
import type { SimClient } from './app';
import type { DragTool } from './drag';
import { onLocaleChange, t } from './i18n';
import type { View3D } from './view3d';

const STEP = 0.05;          // one arrow press: this fraction of the scene's size [-]
const FINE = 0.1;           // Shift: this fraction of a step
const SAY_AFTER_MS = 400;   // a pull is read out once the keys rest this long

export class KeyDrag {
  private helpRow: HTMLTableRowElement | null = null;
  private sayTimer = 0;
  private start: { x: number; y: number; z: number } | null = null;

  constructor(private view: View3D, private drag: DragTool, private client: () => SimClient,
    private selected: () => number | undefined) {
    // capture on window: before the view's own arrow keys (which turn the camera)
    window.addEventListener('keydown', (e) => this.key(e), { capture: true });
    onLocaleChange(() => this.relabel());
  }

  /// The particle the keys grab: the view's selection, else the first of the hands-on selection.
  private target(): number | undefined {
    const s = this.view.selection;
    return s?.kind === 'particle' ? s.index : this.selected();
  }

  private key(e: KeyboardEvent): void {
    const a = this.drag.active, grabbedByKey = !!a && this.start !== null;
    const onView = e.target === this.view.parts.canvas;
    if (grabbedByKey && e.key === 'Escape') { this.stop(e); return; }
    if (shortcutBlocked(e) || e.ctrlKey || e.metaKey) return;
    if (e.key === 'g' || e.key === 'G' || (onView && e.key === 'Enter')) {
      if (grabbedByKey) { this.stop(e); return; }
      if (a) return;  // a pointer drag is on
      e.preventDefault();
      e.stopPropagation();
      this.grab();
      return;
    }
    if (!grabbedByKey) return;
    const step = STEP * this.view.parts.sceneSize * (e.shiftKey ? FINE : 1);
    const moves: Record<string, [number, number, number]> = {
      ArrowRight: [step, 0, 0], ArrowLeft: [-step, 0, 0], ArrowUp: [0, step, 0], ArrowDown: [0, -step, 0],
      PageUp: [0, 0, step], PageDown: [0, 0, -step],
    };
    const m = moves[e.key];
    if (!m) return;
    e.preventDefault();
    e.stopPropagation();
    this.drag.keyMove(...m);
    clearTimeout(this.sayTimer);
    this.sayTimer = window.setTimeout(() => { this.sayTimer = 0; this.sayPull(); }, SAY_AFTER_MS);
  }

  private grab(): void {
    const m = this.client()?.model, i = this.target();
    if (!m || i === undefined || i >= m.ids.length) { announce(t('keyDrag.none')); return; }
    if (m.pinned[i]) { announce(t('keyDrag.pinned', { id: m.ids[i] })); return; }
    if (!this.drag.keyGrab(i)) { announce(t('keyDrag.cannot', { id: m.ids[i] })); return; }
    const p = this.drag.active!.target;
    this.start = { x: p.x, y: p.y, z: p.z };
    announce(t('keyDrag.grabbed', { id: m.ids[i] }));
  }

  private stop(e: KeyboardEvent): void {
    e.preventDefault();
    e.stopPropagation();
    const id = this.drag.active?.id ?? '';
    // a pull not yet read out (the keys rested less than SAY_AFTER_MS) is read before the release
    if (this.sayTimer) this.sayPull();
    clearTimeout(this.sayTimer);
    this.sayTimer = 0;
    this.drag.release();
    this.start = null;
    announce(t('keyDrag.released', { id }));
  }

  /// The spring's end, from where it was grabbed, read out.
  private sayPull(): void {
    const a = this.drag.active, s = this.start;
    if (!a || !s) return;
    const d = Math.hypot(a.target.x - s.x, a.target.y - s.y, a.target.z - s.z);
    announce(t('keyDrag.pulled', { id: a.id, d }));
  }

  /// A pointer drag or a new model ends a keyboard grab (called each displayed frame); the help
  /// overlay gets its row once a11y.ts has built it.
  tick(): void {
    if (this.start && !this.drag.active) this.start = null;
    if (!this.helpRow) {
      const body = document.querySelector('#help tbody');
      if (body) {
        this.helpRow = document.createElement('tr');
        this.helpRow.id = 'help-grab';
        body.append(this.helpRow);
        this.relabel();
      }
    }
  }

  private relabel(): void {
    if (!this.helpRow) return;
    const k = document.createElement('kbd'), d = document.createElement('td'), a = document.createElement('td');
    k.textContent = 'G, ← → ↑ ↓, PgUp PgDn, Esc';
    d.append(k);
    a.textContent = t('keyDrag.help');
    this.helpRow.replaceChildren(d, a);
  }
}
