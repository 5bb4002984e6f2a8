// The page's languages: a string table per language (web/src/i18n/en.ts, es.ts, de.ts) and
// `t(key, params)` to format one entry. English is complete and the fallback of every other table.
//
// Choice of language, first that applies: `?lang=xx` in the address, the choice saved by the picker
// (localStorage "hooke-lang"), the browser's languages (navigator.languages, primary subtag), English.
//
// An entry is a string or, for counts, plural forms by Intl.PluralRules category
// ({ one: '...', other: '...' }, chosen by the `count` parameter). Placeholders:
//   {name}       the parameter; a number is formatted for the locale (Intl.NumberFormat, up to 6
//                significant digits)
//   {name:f3}    a number with exactly 3 fraction digits (any digit 0-9)
//   {name:p2}    a number with 2 significant digits (any digit 1-9)
//   {name:e3}    a number in scientific notation with 3 fraction digits
//   {name:pct}   a fraction as a whole percent (0.8 -> 80 %)
//   {name:pc3}   a fraction as a percent with 3 significant digits (0.01234 -> 1.23 %)
//   {name:raw}   the parameter as given (String()), never localised (ids, codes)
import { en, type Key, type Msg } from './i18n/en';
import { es } from './i18n/es';
import { de } from './i18n/de';

export type { Key, Msg };
export type Params = Record<string, string | number | null | undefined>;

/// The languages of the page: code and the language's own name (the picker shows it).
export const LOCALES = [['en', 'English'], ['es', 'Español'], ['de', 'Deutsch']] as const;
export type Locale = (typeof LOCALES)[number][0];

const TABLES: Record<Locale, Partial<Record<Key, Msg>>> = { en, es, de };
const STORE_KEY = 'hooke-lang';

const isLocale = (x: unknown): x is Locale => typeof x === 'string' && LOCALES.some(([c]) => c === x);

/// The language the page starts in (see the head of this file for the order).
export function pickLocale(search: string = globalThis.location?.search ?? '', saved: string | null = readSaved(),
  browser: readonly string[] = globalThis.navigator?.languages ?? [globalThis.navigator?.language ?? '']): Locale {
  const q = new URLSearchParams(search).get('lang')?.toLowerCase().split('-')[0];
  if (isLocale(q)) return q;
  if (isLocale(saved)) return saved;
  for (const tag of browser) {
    const primary = (tag ?? '').toLowerCase().split('-')[0];
    if (isLocale(primary)) return primary;
  }
  return 'en';
}

function readSaved(): string | null {
  try { return globalThis.localStorage?.getItem(STORE_KEY) ?? null; } catch { return null; }
}

let current: Locale = pickLocale();
let numberFormats = new Map<string, Intl.NumberFormat>();
let plurals = new Intl.PluralRules(current);
const listeners = new Set<(l: Locale) => void>();

export function locale(): Locale { return current; }

/// Switch the page's language: saved for the next visit (unless `save` is false), <html lang> set,
/// every listener called (each re-renders its own text).
export function setLocale(l: Locale, save = true): void {
  if (!isLocale(l)) throw new Error(`unknown language "${String(l)}" (known: ${LOCALES.map(([c]) => c).join(', ')})`);
  current = l;
  numberFormats = new Map();
  plurals = new Intl.PluralRules(l);
  if (save) { try { globalThis.localStorage?.setItem(STORE_KEY, l); } catch { /* private mode: not saved */ } }
  if (globalThis.document) document.documentElement.lang = l;
  for (const f of listeners) f(l);
}

/// Call `f` after every change of language; returns the function that unsubscribes it.
export function onLocaleChange(f: (l: Locale) => void): () => void {
  listeners.add(f);
  return () => listeners.delete(f);
}

function numberFormat(spec: string): Intl.NumberFormat {
  let nf = numberFormats.get(spec);
  if (!nf) {
    let o: Intl.NumberFormatOptions = { maximumSignificantDigits: 6 };  // no grouping (below): 1234.5, not 1,234.5
    const m = /^([fpe])(\d)$/.exec(spec);
    if (m && m[1] === 'f') o = { minimumFractionDigits: +m[2], maximumFractionDigits: +m[2] };
    else if (m && m[1] === 'p') o = { maximumSignificantDigits: Math.max(1, +m[2]) };
    else if (m && m[1] === 'e') o = { notation: 'scientific', minimumFractionDigits: +m[2], maximumFractionDigits: +m[2] };
    else if (spec === 'pct') o = { style: 'percent', maximumFractionDigits: 0 };
    else if (/^pc\d$/.test(spec)) o = { style: 'percent', maximumSignificantDigits: Math.max(1, +spec[2]) };
    nf = new Intl.NumberFormat(current, { useGrouping: false, ...o });
    numberFormats.set(spec, nf);
  }
  return nf;
}

/// A number formatted for the page's language (`spec` as in a placeholder: '', 'f3', 'p2', 'e3', 'pct').
export function fmtNumber(x: number, spec = ''): string {
  if (Number.isNaN(x)) return '–';
  if (!Number.isFinite(x)) return x > 0 ? '∞' : '-∞';
  return numberFormat(spec).format(x);
}

function pick(msg: Msg, params: Params | undefined): string {
  if (typeof msg === 'string') return msg;
  const n = Number(params?.count ?? NaN);
  const cat = Number.isFinite(n) ? plurals.select(n) : 'other';
  return (msg as Record<string, string>)[cat] ?? msg.other;
}

/// Fill a message's placeholders (see the head of this file).
export function format(msg: Msg, params?: Params): string {
  return pick(msg, params).replace(/\{(\w+)(?::(\w+))?\}/g, (whole, name: string, spec: string | undefined) => {
    if (!params || !(name in params)) return whole;
    const v = params[name];
    if (v === undefined) return '–';
    if (v === null) return '∞';  // the protocol writes a number that is not finite (unbounded) as null
    if (typeof v === 'number' && spec !== 'raw') return fmtNumber(v, spec ?? '');
    return String(v);
  });
}

/// Has the page's language (or English) an entry `key`?
export function has(key: string): key is Key {
  return key in en;
}

/// The entry `key` in the page's language (English where that table lacks it), formatted with
/// `params`. An unknown key is returned as it is, so a missing entry shows up, not a blank.
export function t(key: Key, params?: Params): string {
  const msg = TABLES[current][key] ?? en[key];
  return msg === undefined ? key : format(msg, params);
}

/// The same entry in another language (tests, and the English `message` fallback).
export function tIn(l: Locale, key: Key, params?: Params): string {
  const saved = current;
  if (l === saved) return t(key, params);
  current = l; const nf = numberFormats, pl = plurals;
  numberFormats = new Map(); plurals = new Intl.PluralRules(l);
  try { return t(key, params); } finally { current = saved; numberFormats = nf; plurals = pl; }
}

/// Translate the static page: every element under `root` with data-i18n="key" gets that text, and
/// data-i18n-title / -aria-label / -placeholder / -alt set those attributes from their keys.
export function applyDom(root: ParentNode = document): void {
  for (const el of root.querySelectorAll<HTMLElement>('[data-i18n]')) el.textContent = t(el.dataset.i18n as Key);
  for (const attr of ['title', 'aria-label', 'placeholder', 'alt'] as const) {
    for (const el of root.querySelectorAll<HTMLElement>(`[data-i18n-${attr}]`)) el.setAttribute(attr, t(el.getAttribute(`data-i18n-${attr}`) as Key));
  }
}

/// Every table (the tests compare the page's text with them).
export const tables = TABLES;

/// A number already written with '.' as its decimal point (toFixed, toExponential, toPrecision) in
/// the page's language: only the decimal separator changes (0.125 -> 0,125 in Spanish), so the
/// digits stay exactly those of the English page.
export function localDecimal(text: string): string {
  const sep = decimalSeparator();
  return sep === '.' ? text : text.replace(/(\d)\.(\d)/g, `$1${sep}$2`);
}

let sepCache: [Locale, string] | null = null;
function decimalSeparator(): string {
  if (!sepCache || sepCache[0] !== current) {
    const part = new Intl.NumberFormat(current).formatToParts(1.5).find((x) => x.type === 'decimal');
    sepCache = [current, part?.value ?? '.'];
  }
  return sepCache[1];
}
