// The class dashboard: for the teacher, who is connected (roster), the modes (follow me, explore,
// show one student, bring back, push my scene, push a lesson, pause all), each exploring student's parameters and
// readouts (the server's `students` table, 1 Hz), the hand-ins as they are checked, and the CSV
// downloads (hand-ins, activity log); for a named student, the hand-in form and its answers.
// Every name and answer is shown as text (textContent), never as markup.
import type { SimClient } from './app';
import { localDecimal, onLocaleChange, t } from './i18n';

type Json = Record<string, unknown>;
interface RosterStudent { name: string; connected: boolean; exploring: boolean }
interface StudentRow { name: string; connected: boolean; status?: string; t?: number; k_min?: number; k_max?: number; energy?: number; dt?: number; integrator?: string; hash?: string }
interface Handin { id: number; student: string; answer?: string; quantity?: string; value?: number; status: string; computed?: number | null; reason?: string }

/// The quantities a hand-in can name (their labels: the string table's dash.q.<name>).
const QUANTITIES = ['total', 'kinetic', 't', 'comz', 'Lz', 'max_strain', 'period'] as const;

const fmt = (x: number | undefined | null, digits = 4) => (x === undefined || x === null || !Number.isFinite(x) ? '–' : localDecimal(Number(x.toPrecision(digits)).toString()));

function el<K extends keyof HTMLElementTagNameMap>(tag: K, text?: string, cls?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (cls) e.className = cls;
  return e;
}

export class Dashboard {
  code = '';
  mode = 'follow';
  shown = '';
  roster: RosterStudent[] = [];
  rows: StudentRow[] = [];
  handins = new Map<number, Handin>();
  private token = '';  // the class's teacher token: kept in this page's memory only
  private role: 'none' | 'teacher' | 'student' = 'none';

  constructor(private root: HTMLElement, private client: () => SimClient, private toast: (m: string) => void) {
    // the kept buttons are built again in the new language
    onLocaleChange(() => {
      this.bar = null;
      this.csvRow = null;
      this.showButtons.clear();
      if (this.role !== 'none') this.render();
    });
  }

  /// This page hosts class `code` (the token authorises the downloads).
  hosted(code: string, token: string): void {
    this.code = code;
    this.token = token;
    this.role = 'teacher';
    this.render();
  }

  /// This page joined class `code` as the named student `name`.
  joined(code: string, name: string): void {
    this.code = code;
    this.role = name ? 'student' : 'none';
    this.render();
  }

  left(): void {
    this.role = 'none';
    this.root.hidden = true;
  }

  onEvent(e: Json): void {
    if (e.type === 'loaded' && this.pushLesson && (e.source as Json | undefined)?.lesson === this.pushLesson) {
      // "Push lesson": the lesson is loaded in the teacher's session; exploring students start
      // again from it (following students see it already).
      this.pushLesson = '';
      if (this.mode !== 'follow') this.send({ type: 'class_push' });
      return;
    }
    switch (e.type) {
      case 'roster': this.roster = e.students as RosterStudent[]; this.mode = String(e.mode); break;
      case 'students': this.rows = e.students as StudentRow[]; this.mode = String(e.mode); break;
      case 'handin': {
        const h = e as unknown as Handin;
        this.handins.set(h.id, { ...this.handins.get(h.id), ...h });
        break;
      }
      case 'class':
        if (typeof e.mode === 'string') this.mode = e.mode;
        this.shown = typeof e.shown === 'string' ? e.shown : '';
        if (e.code === null && this.role !== 'none') { this.left(); return; }
        break;
      default: return;
    }
    this.render();
  }

  private send(msg: Json): void { this.client().send(msg as { type: string }); }

  private async download(what: 'handins' | 'activity'): Promise<void> {
    try {
      const r = await fetch(`api/classes/${encodeURIComponent(this.code)}/${what}`, {
        method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ token: this.token }),
      });
      if (!r.ok) throw new Error(`HTTP ${r.status}`);
      const blob = new Blob([await r.text()], { type: 'text/csv' });
      const a = el('a');
      a.href = URL.createObjectURL(blob);
      a.download = `hooke-${this.code}-${what}.csv`;
      document.body.append(a);
      a.click();
      a.remove();
      // The browser reads the blob when the download starts, which on a busy machine (a class's
      // pages drawing) can be seconds after the click: the URL lives a minute, not a second.
      setTimeout(() => URL.revokeObjectURL(a.href), 60_000);
    } catch (err) { this.toast(t('dash.download', { what: t(what === 'handins' ? 'dash.what.handins' : 'dash.what.activity'), error: String(err) })); }
  }

  /// The hand-in of the student's current run: the session's scene, the steps taken so far, dt,
  /// integrator and the frame's state hash; the server re-runs exactly that.
  async handIn(answer: string, quantity: string, value: number): Promise<void> {
    const c = this.client();
    const f = c.frame, m = c.model;
    if (!f || !m) { this.toast(t('dash.nothing')); return; }
    const steps = Math.round(f.named.steps ?? 0);
    if (steps < 1) { this.toast(t('dash.runFirst')); return; }
    const scene = await c.scene();
    const run: Json = { scene, steps, dt: m.dt, integrator: m.integrator, hash: f.hash.toString(16).padStart(16, '0') };
    if (quantity === 'period') run.analysis = 'pendulum';
    this.send({ type: 'handin', answer, quantity, value, run });
  }

  private render(): void {
    const r = this.root;
    r.hidden = this.role === 'none';
    r.replaceChildren();
    if (this.role === 'teacher') this.renderTeacher(r);
    else if (this.role === 'student') this.renderStudent(r);
  }

  private renderTeacher(r: HTMLElement): void {
    r.append(el('h3', t('dash.class', { code: this.code, mode: this.mode === 'show' ? t('dash.mode.show', { name: this.shown }) : this.mode === 'follow' || this.mode === 'explore' ? t(`dash.mode.${this.mode}`) : this.mode })));
    r.append(this.bar ??= this.makeBar());
    // the buttons stay the same elements across renders (the table below is redrawn every second)
    this.bar.querySelector('#dash-follow')!.className = this.mode === 'follow' ? 'on' : '';
    this.bar.querySelector('#dash-explore')!.className = this.mode === 'explore' ? 'on' : '';
    (this.bar.querySelector('#dash-unshow') as HTMLElement).hidden = this.mode !== 'show';
    this.fillLessons();

    const connected = this.roster.filter((s) => s.connected).length;
    r.append(el('h4', t('dash.students', { connected, count: this.roster.length })));
    const ul = el('ul');
    ul.id = 'dash-roster';
    for (const s of this.roster) {
      const li = el('li', `${s.connected ? '●' : '○'} ${s.name}${s.exploring ? t('dash.exploring') : ''}`, s.connected ? 'on' : 'off');
      li.dataset.name = s.name;
      ul.append(li);
    }
    r.append(ul);

    if (this.mode !== 'follow') {
      const table = el('table');
      table.id = 'dash-students';
      const head = el('tr');
      for (const h of [t('dash.col.name'), 'k [N/m]', 't [s]', 'E + W [J]', t('dash.col.status'), '']) head.append(el('th', h));
      table.append(head);
      for (const s of this.rows) {
        const tr = el('tr');
        tr.dataset.name = s.name;
        const k = s.k_min === undefined ? '–' : s.k_min === s.k_max ? fmt(s.k_min) : `${fmt(s.k_min)}…${fmt(s.k_max)}`;
        for (const v of [s.name, k, fmt(s.t), fmt(s.energy, 6), s.connected ? s.status ?? '' : t('dash.offline')]) tr.append(el('td', v));
        const td = el('td');
        // The same button element every second, so a click or the keyboard focus on it survives the redraw.
        let show = this.showButtons.get(s.name);
        if (!show) {
          show = el('button', '');
          show.title = t('dash.show.title', { name: s.name });
          const name = s.name;
          show.onclick = () => this.send({ type: 'class_show', name });
          this.showButtons.set(s.name, show);
        }
        show.textContent = this.shown === s.name ? t('dash.shown') : t('dash.show');
        td.append(show);
        tr.append(td);
        table.append(tr);
      }
      r.append(table);
    }
    this.renderHandins(r, true);
    // the same elements across renders, as the bar: a click whose press and release straddle the
    // table's redraw would otherwise land on a button that is gone
    if (!this.csvRow) {
      this.csvRow = el('div', undefined, 'row');
      const b1 = el('button', t('dash.handinsCsv'));
      b1.id = 'dash-handins-csv';
      b1.onclick = () => void this.download('handins');
      const b2 = el('button', t('dash.activityCsv'));
      b2.id = 'dash-activity-csv';
      b2.onclick = () => void this.download('activity');
      this.csvRow.append(b1, b2);
    }
    r.append(this.csvRow);
  }

  private csvRow: HTMLElement | null = null;

  private bar: HTMLElement | null = null;
  private pushLesson = '';  // a lesson being loaded by "Push lesson", pushed once it is loaded

  /// The lesson picker of "Push lesson" offers the page's lessons (the bar's lesson menu).
  private fillLessons(): void {
    const pick = this.bar?.querySelector('#dash-lesson') as HTMLSelectElement | null;
    const page = document.getElementById('lesson') as HTMLSelectElement | null;
    if (!pick || !page || pick.options.length === page.options.length) return;
    const keep = pick.value;
    pick.replaceChildren(...[...page.options].map((o) => { const c = el('option', o.textContent ?? o.value); c.value = o.value; return c; }));
    if (keep) pick.value = keep;
  }
  private showButtons = new Map<string, HTMLButtonElement>();

  private makeBar(): HTMLElement {
    const bar = el('div', undefined, 'row');
    const button = (id: string, text: string, title: string, fn: () => void) => {
      const b = el('button', text);
      b.id = id;
      b.title = title;
      b.onclick = fn;
      bar.append(b);
    };
    button('dash-follow', t('dash.follow'), t('dash.follow.title'), () => this.send({ type: 'class_mode', mode: 'follow' }));
    button('dash-explore', t('dash.explore'), t('dash.explore.title'), () => this.send({ type: 'class_mode', mode: 'explore' }));
    button('dash-push', t('dash.push'), t('dash.push.title'), () => this.send({ type: 'class_push' }));
    const pick = el('select');
    pick.id = 'dash-lesson';
    pick.title = t('dash.lesson.title');
    pick.setAttribute('aria-label', t('dash.lesson.label'));
    bar.append(pick);
    button('dash-push-lesson', t('dash.pushLesson'), t('dash.pushLesson.title'), () => {
      if (!pick.value) { this.toast(t('dash.noLesson')); return; }
      this.pushLesson = pick.value;
      this.send({ type: 'load', lesson: pick.value });
    });
    button('dash-pause', t('dash.pause'), t('dash.pause.title'), () => this.send({ type: 'class_pause' }));
    button('dash-unshow', t('dash.unshow'), t('dash.unshow.title'), () => this.send({ type: 'class_show', name: null }));
    return bar;
  }

  private renderHandins(r: HTMLElement, withStudent: boolean): void {
    if (!this.handins.size) return;
    r.append(el('h4', t('dash.handins')));
    const table = el('table');
    table.id = 'dash-handin-list';
    const head = el('tr');
    for (const h of [...(withStudent ? [t('dash.col.student')] : []), t('dash.col.answer'), t('dash.col.value'), t('dash.col.server'), '']) head.append(el('th', h));
    table.append(head);
    for (const h of this.handins.values()) {
      const tr = el('tr');
      tr.dataset.id = String(h.id);
      tr.dataset.status = h.status;
      if (withStudent) tr.append(el('td', h.student));
      tr.append(el('td', h.answer ?? ''), el('td', fmt(h.value, 6)), el('td', fmt(h.computed, 6)));
      const mark = el('td', h.status === 'verified' ? t('dash.verified') : h.status === 'not_verified' ? t('dash.notVerified') : t('dash.checking'),
        h.status === 'verified' ? 'ok' : h.status === 'not_verified' ? 'bad' : '');
      if (h.reason) mark.title = h.reason;
      tr.append(mark);
      table.append(tr);
    }
    r.append(table);
  }

  private form: HTMLFormElement | null = null;  // kept across renders: what the student typed stays

  private renderStudent(r: HTMLElement): void {
    r.append(el('h3', t('dash.class', { code: this.code, mode: this.mode === 'explore' ? t('dash.student.explore') : this.mode === 'show' ? t('dash.student.show', { name: this.shown }) : t('dash.student.follow') })));
    r.append(this.form ??= this.makeForm());
    this.renderHandins(r, false);
  }

  private makeForm(): HTMLFormElement {
    const form = el('form');
    form.id = 'handin-form';
    const answer = el('input');
    answer.id = 'handin-answer';
    answer.placeholder = t('dash.answer');
    answer.setAttribute('aria-label', t('dash.answer.label'));
    answer.maxLength = 500;
    const quantity = el('select');
    quantity.id = 'handin-quantity';
    quantity.setAttribute('aria-label', t('dash.quantity.label'));
    for (const v of QUANTITIES) { const o = el('option', t(`dash.q.${v}`)); o.value = v; quantity.append(o); }
    const value = el('input');
    value.id = 'handin-value';
    value.type = 'number';
    value.step = 'any';
    value.placeholder = t('dash.value');
    value.setAttribute('aria-label', t('dash.value'));
    const submit = el('button', t('dash.handIn'));
    submit.id = 'handin-submit';
    submit.type = 'submit';
    form.append(answer, quantity, value, submit);
    form.onsubmit = (ev) => {
      ev.preventDefault();
      const v = Number(value.value);
      if (!answer.value.trim() || !Number.isFinite(v)) { this.toast(t('dash.needAnswer')); return; }
      void this.handIn(answer.value.trim(), quantity.value, v);
    };
    return form;
  }
}
