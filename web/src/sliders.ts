// Lesson sliders: one per parameter of the loaded lesson (the `parameters` of the core's `loaded`
// event, from lesson.json), with its unit and range. A change sends `set_param`: the core applies a
// live one (k, c, m, g, dt) as an edit and builds the scene again with the lesson's generator for
// the others (the run restarts). Under the sliders: the lesson's theory values for the current
// scene (the core's `theory`), so a student sees what the new parameters should give.
import './hands_on.css';
import { fmtNum } from './plots';
import type { Control, Loaded } from './protocol';
import { locale, t } from './i18n';
import { lessonFiles, type LessonTranslation } from './lessons';

export interface LessonParam {
  name: string; label: string; unit: string; min: number; max: number; default: number;
  scale: 'linear' | 'log'; live: boolean; value: number;
}
export interface TheoryValue { label: string; unit: string; value: number; tolerance: number | null; tolerance_abs: number | null }
export type LessonTheory = Record<string, TheoryValue>;
/// The lesson fields the core adds to `loaded` (docs/protocol.md).
export type LoadedWithLesson = Loaded & { parameters?: LessonParam[]; theory?: LessonTheory };

const STEPS = 1000;  // positions of a range input

/// Slider position (0..STEPS) of a value, and back: linear or logarithmic between min and max.
export function toPos(p: LessonParam, v: number): number {
  if (p.max === p.min) return 0;
  const f = p.scale === 'log' ? Math.log(v / p.min) / Math.log(p.max / p.min) : (v - p.min) / (p.max - p.min);
  return Math.round(Math.min(1, Math.max(0, f)) * STEPS);
}
export function fromPos(p: LessonParam, pos: number): number {
  const f = pos / STEPS;
  const v = p.scale === 'log' ? p.min * (p.max / p.min) ** f : p.min + f * (p.max - p.min);
  return Number(v.toPrecision(4));
}

/// The loaded lesson's texts in the page's language (lesson.xx.json), if it has them.
function translationOf(id: string | undefined): LessonTranslation | undefined {
  return id ? lessonFiles().find((l) => l.id === id)?.translations[locale()]?.meta : undefined;
}

export class Sliders {
  readonly box: HTMLElement;
  private list: HTMLElement;
  private theoryBox: HTMLElement;
  private params: LessonParam[] = [];
  private tr: LessonTranslation | undefined;

  constructor(before: HTMLElement, private send: (m: Control) => void, private readOnly: () => boolean) {
    this.box = document.createElement('section');
    this.box.id = 'sliders';
    this.box.hidden = true;
    this.box.innerHTML = `<h3>${t('slider.title')}</h3><div class="slider-list"></div><div id="lesson-theory" class="theory-readout"></div>`;
    before.parentElement!.insertBefore(this.box, before);
    this.list = this.box.querySelector('.slider-list')!;
    this.theoryBox = this.box.querySelector('#lesson-theory')!;
  }

  /// The parameters and theory of a `loaded` event (nothing shown for a scene not from a lesson).
  show(m: LoadedWithLesson): void {
    this.params = m.parameters ?? [];
    this.tr = translationOf(m.source?.lesson);
    this.box.hidden = this.params.length === 0;
    this.list.replaceChildren(...this.params.map((p) => this.row(p)));
    this.showTheory(m.theory ?? {});
  }

  /// A `param` event: new values (and theory) without a new model (a live parameter).
  update(values: Record<string, number>, theory: LessonTheory): void {
    for (const p of this.params) if (values[p.name] !== undefined) { p.value = values[p.name]; this.sync(p); }
    this.showTheory(theory);
  }

  setReadOnly(): void {
    for (const el of this.list.querySelectorAll('input')) (el as HTMLInputElement).disabled = this.readOnly();
  }

  private row(p: LessonParam): HTMLElement {
    const div = document.createElement('div');
    div.className = 'slider';
    div.dataset.param = p.name;
    const id = `param-${p.name}`;
    const unit = p.unit && p.unit !== '-' ? ` [${p.unit}]` : '';
    const label = this.tr?.parameters?.[p.name] ?? p.label;
    div.innerHTML = `<label for="${id}">${label} (${p.name})${unit} <span class="kind">${p.live ? t('slider.live') : t('slider.restarts')}</span></label>
      <div class="slider-row"><input id="${id}" type="range" min="0" max="${STEPS}" step="1">
      <input id="${id}-value" type="number" step="any" min="${p.min}" max="${p.max}" aria-label="${t('slider.value', { label, unit })}"></div>
      <div class="range muted">${fmtNum(p.min, 4)} … ${fmtNum(p.max, 4)}${p.unit && p.unit !== '-' ? ` ${p.unit}` : ''}${p.scale === 'log' ? t('slider.log') : ''}</div>`;
    const range = div.querySelector<HTMLInputElement>(`#${id}`)!;
    const num = div.querySelector<HTMLInputElement>(`#${id}-value`)!;
    range.setAttribute('aria-valuetext', `${p.value} ${p.unit}`);
    range.oninput = () => { num.value = String(fromPos(p, Number(range.value))); };
    range.onchange = () => this.set(p, fromPos(p, Number(range.value)));
    num.onchange = () => {
      const v = Number(num.value);
      if (!Number.isFinite(v) || v < p.min || v > p.max) { num.setCustomValidity(t('slider.between', { min: p.min, max: p.max })); num.reportValidity(); return; }
      num.setCustomValidity('');
      this.set(p, v);
    };
    queueMicrotask(() => this.sync(p));
    range.disabled = num.disabled = this.readOnly();
    return div;
  }

  private sync(p: LessonParam): void {
    const range = this.list.querySelector<HTMLInputElement>(`#param-${p.name}`);
    const num = this.list.querySelector<HTMLInputElement>(`#param-${p.name}-value`);
    if (!range || !num) return;
    if (document.activeElement !== range) range.value = String(toPos(p, p.value));
    if (document.activeElement !== num) num.value = String(p.value);
    range.setAttribute('aria-valuetext', `${p.value} ${p.unit}`);
  }

  private set(p: LessonParam, v: number): void {
    if (this.readOnly()) return;
    this.send({ type: 'set_param', name: p.name, value: v });
  }

  private showTheory(theory: LessonTheory): void {
    const rows = Object.entries(theory).map(([name, th]) => {
      const tol = th.tolerance !== null ? ` (± ${fmtNum(th.tolerance * 100, 2)} %)` : th.tolerance_abs !== null ? ` (± ${fmtNum(th.tolerance_abs, 2)} ${th.unit})` : '';
      const label = this.tr?.observables?.[name] ?? th.label;
      return `<div class="theory" data-observable="${name}">${t('slider.theory', { label })} <b>${fmtNum(th.value, 6)}</b> ${th.unit === '-' ? '' : th.unit}${tol}</div>`;
    });
    this.theoryBox.innerHTML = rows.join('');
  }
}
