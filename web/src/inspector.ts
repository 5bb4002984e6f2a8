// Click-to-inspect: numeric fields of the selected particle (mass, pinned, position) or spring
// (k, c, rest length), applied live as protocol edits; add a spring between two particles; delete one.
import type { Loaded } from './protocol';
import type { Edit } from './history';
import type { Pick } from './view3d';
import { localDecimal, t } from './i18n';

export interface InspectorHost {
  model(): Loaded | null;
  positions(): Float32Array | null;
  strains(): Float32Array | null;
  /// Send edits and record them with their inverse for undo.
  edit(redo: Edit[], undo: Edit[]): void;
  select(p: Pick): void;
  readOnly(): boolean;
}

const fmt = (v: number) => (Number.isFinite(v) ? Number(v.toPrecision(6)).toString() : '');
/// Text for innerHTML (particle and spring ids come from the scene file).
const esc = (s: string) => s.replace(/[&<>"]/g, (c) => `&#${c.charCodeAt(0)};`);

export class Inspector {
  private sel: Pick = null;
  /// Particle index waiting for a second particle to connect a new spring to (-1: none).
  connectFrom = -1;

  constructor(private box: HTMLElement, private host: InspectorHost) {}

  get selection(): Pick { return this.sel; }

  /// A click on the view picked `p`. Returns true when it completed an "add spring".
  picked(p: Pick): boolean {
    const m = this.host.model();
    if (m && this.connectFrom >= 0 && p?.kind === 'particle' && p.index !== this.connectFrom) {
      const a = m.ids[this.connectFrom], b = m.ids[p.index];
      const ks = m.k.slice().sort((x, y) => x - y), cs = m.c.slice().sort((x, y) => x - y);
      const k = ks.length ? ks[ks.length >> 1] : 1e5, c = cs.length ? cs[cs.length >> 1] : 0;
      // the page names the new spring, so its undo (and a redo after it) address that same spring
      const used = new Set(m.spring_ids);
      let n = m.springs.length;
      while (used.has(`s${n}`)) n++;
      const id = `s${n}`;
      this.host.edit([{ op: 'add_spring', id, a, b, k, c }], [{ op: 'remove_spring', id }]);
      this.connectFrom = -1;
      this.show({ kind: 'spring', index: m.springs.length });
      return true;
    }
    this.connectFrom = -1;
    this.show(p);
    return false;
  }

  show(p: Pick): void {
    this.sel = p;
    this.host.select(p);
    this.render();
  }

  /// Re-render after a model change (indices may have moved: drop a stale selection).
  refresh(): void {
    const m = this.host.model();
    if (m && this.sel && ((this.sel.kind === 'particle' && this.sel.index >= m.ids.length) || (this.sel.kind === 'spring' && this.sel.index >= m.springs.length))) this.sel = null;
    this.host.select(this.sel);
    this.render();
  }

  private field(label: string, name: string, value: number, step = 'any'): string {
    const ro = this.host.readOnly() ? 'disabled' : '';
    return `<tr><td>${label}</td><td><input type="number" step="${step}" data-f="${name}" aria-label="${label}" value="${fmt(value)}" ${ro}></td></tr>`;
  }

  render(): void {
    const m = this.host.model(), pos = this.host.positions();
    if (!m || !this.sel) { this.box.hidden = true; this.box.innerHTML = ''; return; }
    this.box.hidden = false;
    const ro = this.host.readOnly() ? 'disabled' : '';
    if (this.sel.kind === 'particle') {
      const i = this.sel.index, id = m.ids[i];
      const x = pos ? [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]] : [NaN, NaN, NaN];
      this.box.innerHTML = `<h3>${esc(t('insp.particle', { id }))}</h3><table>
        ${this.field(t('insp.mass'), 'm', m.mass[i])}
        <tr><td>${t('insp.pinned')}</td><td><input type="checkbox" data-f="pinned" aria-label="${t('insp.pinned')}" ${m.pinned[i] ? 'checked' : ''} ${ro}></td></tr>
        ${this.field(t('insp.x'), 'x0', x[0])}${this.field(t('insp.y'), 'x1', x[1])}${this.field(t('insp.z'), 'x2', x[2])}
        </table><div class="row"><button data-a="connect" ${ro}>${t('insp.connect')}</button><button data-a="close">${t('insp.close')}</button></div>
        <p class="muted" data-a="hint" ${this.connectFrom >= 0 ? '' : 'hidden'}>${t('insp.hint')}</p>`;
    } else {
      const s = this.sel.index, [a, b] = m.springs[s];
      const strain = this.host.strains()?.[s];
      this.box.innerHTML = `<h3>${esc(t('insp.spring', { id: m.spring_ids[s], a: m.ids[a], b: m.ids[b] }))}</h3><table>
        ${this.field(t('insp.k'), 'k', m.k[s])}${this.field(t('insp.c'), 'c', m.c[s])}${this.field(t('insp.rest'), 'rest', m.rest[s])}
        <tr><td>${t('insp.strain')}</td><td data-a="strain">${strain !== undefined ? localDecimal(strain.toExponential(3)) : '–'}</td></tr>
        </table><div class="row"><button data-a="delete" ${ro}>${t('insp.delete')}</button><button data-a="close">${t('insp.close')}</button></div>`;
    }
    this.box.querySelectorAll<HTMLInputElement>('input').forEach((el) => el.addEventListener('change', () => this.apply(el)));
    this.box.querySelectorAll<HTMLButtonElement>('button').forEach((el) => el.addEventListener('click', () => this.action(el.dataset.a!)));
  }

  /// Live numbers (strain) without re-rendering the inputs being typed in.
  tick(): void {
    if (this.sel?.kind !== 'spring') return;
    const cell = this.box.querySelector('[data-a=strain]');
    const v = this.host.strains()?.[this.sel.index];
    if (cell && v !== undefined) cell.textContent = localDecimal(v.toExponential(3));
  }

  private action(a: string): void {
    const m = this.host.model();
    if (!m || !this.sel) return;
    if (a === 'close') { this.show(null); return; }
    if (a === 'connect' && this.sel.kind === 'particle') {
      this.connectFrom = this.sel.index;
      this.box.querySelector<HTMLElement>('[data-a=hint]')!.hidden = false;
    }
    if (a === 'delete' && this.sel.kind === 'spring') {
      const s = this.sel.index, [ia, ib] = m.springs[s], id = m.spring_ids[s];
      // undo puts the same spring back at the same place with the same id
      this.host.edit([{ op: 'remove_spring', id }], [{ op: 'add_spring', id, index: s, a: m.ids[ia], b: m.ids[ib], k: m.k[s], c: m.c[s], rest: m.rest[s] }]);
      this.show(null);
    }
  }

  private apply(el: HTMLInputElement): void {
    const m = this.host.model(), pos = this.host.positions();
    if (!m || !this.sel) return;
    const f = el.dataset.f!;
    if (this.sel.kind === 'particle') {
      const i = this.sel.index, id = m.ids[i];
      if (f === 'pinned') {
        this.host.edit([{ op: 'set_particle', id, pinned: el.checked }], [{ op: 'set_particle', id, pinned: m.pinned[i] }]);
        return;
      }
      const v = Number(el.value);
      if (f === 'm' && v === m.mass[i]) return; // a change event on blur with nothing changed
      if (f === 'm') this.host.edit([{ op: 'set_particle', id, m: v }], [{ op: 'set_particle', id, m: m.mass[i] }]);
      else if (pos) {
        const old = [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]];
        const x = old.slice();
        x[Number(f.slice(1))] = v;
        this.host.edit([{ op: 'set_particle', id, x }], [{ op: 'set_particle', id, x: old }]);
      }
    } else {
      const s = this.sel.index, v = Number(el.value);
      const old = f === 'k' ? m.k[s] : f === 'c' ? m.c[s] : m.rest[s];
      if (v === old) return; // a change event on blur with nothing changed
      const id = m.spring_ids[s];
      this.host.edit([{ op: 'set_spring', id, [f]: v }], [{ op: 'set_spring', id, [f]: old }]);
    }
  }
}
