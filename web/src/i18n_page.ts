// The page's language: the picker in the top bar, the static texts of index.html (data-i18n
// attributes), and the core's coded messages (advisor warnings, blow-ups, the accuracy dial's
// choice, errors: docs/protocol.md, "Message codes") in the page's language.
import { LOCALES, applyDom, has, locale, onLocaleChange, setLocale, t, type Locale, type Params, tables } from './i18n';
import type { AdvisorEvent, BlowupEvent } from './protocol';

/// Fill the language picker, translate the static page, and re-translate it (and call `relabel`
/// for the texts the page writes itself) whenever the language changes.
export function wireLanguage(sel: HTMLSelectElement, relabel: () => void): void {
  sel.replaceChildren(...LOCALES.map(([code, name]) => {
    const o = new Option(name, code);
    o.lang = code;  // each language's name is in that language
    return o;
  }));
  sel.value = locale();
  sel.onchange = () => setLocale(sel.value as Locale);
  document.documentElement.lang = locale();
  applyDom();
  onLocaleChange(() => { sel.value = locale(); applyDom(); relabel(); });
}

/// Has the page's own table (not the English fallback) an entry for `key`?
function translated(key: string): boolean {
  return has(key) && tables[locale()][key] !== undefined;
}

/// A coded message in the page's language: the core's English `message` on an English page, or
/// where the language's table lacks the code (an older table, a newer core).
function coded(prefix: string, code: string | undefined, params: Params | undefined, message: string): string {
  if (locale() === 'en' || !code) return message;
  const key = `${prefix}.${code}`;
  return translated(key) ? t(key as never, params) : message;
}

/// An advisor warning.
export function advisorText(w: { code?: string; params?: Params; message: string }): string {
  return coded('advisor', w.code, w.params, w.message);
}

/// A blow-up: what happened and why (the reason in parentheses, as the core writes it).
export function blowupText(b: BlowupEvent): string {
  if (locale() === 'en' || !b.code || !translated(`blowup.${b.code}`)) return b.message;
  const what = t(`blowup.${b.code}` as never, b.params);
  if (!b.reason_code || b.reason_code === b.code) return what;
  const why = translated(`reason.${b.reason_code}`) ? t(`reason.${b.reason_code}` as never, b.params) : b.reason;
  return t('blowup.withReason', { message: what, reason: why });
}

/// The accuracy dial's choice (the advisor event's `auto`).
export function autoText(a: NonNullable<AdvisorEvent['auto']>): string {
  const p = a.params;
  if (!p || locale() === 'en' || !a.code || !translated(`auto.${a.code}`)) return a.summary;
  const step = p.tol !== undefined ? t('auto.tol', { tol: p.tol }) : t('auto.dt', { dt: p.dt });
  const key = a.measure === 'observable' ? `auto.${a.code}.observable` : `auto.${a.code}`;
  if (!translated(key)) return a.summary;
  return t(key as never, { ...p, step });
}

/// An error event: the sentence for its code, naming where (its JSON pointer); the core's English
/// detail on an English page.
export function errorText(e: { code?: string; pointer?: string; message: string }): string {
  if (locale() === 'en' || !e.code || !translated(`error.${e.code}`)) return e.message;
  return t(`error.${e.code}` as never, { pointer: e.pointer || t('error.wholeMessage') });
}
