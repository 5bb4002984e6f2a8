// The lessons (lessons/*/lesson.json, scene.json, lesson.md, teacher.md, expected.json), bundled into
// the page at build time so local mode needs no server. A lesson's title, topic and course order
// come from its lesson.json (the file the CLI and the server read too); only folders with a
// lesson.json are lessons. A lesson translated into a language xx has lesson.xx.md, teacher.xx.md and
// lesson.xx.json (its title, level, goals and the labels of its observables and parameters); the
// page shows them when its language is xx, and the English files otherwise.
import { locale } from './i18n';

export interface LessonMeta {
  id: string; title: string; topic: string; order: number; level: string; minutes: number; goals: string[];
}
/// lesson.xx.json: the texts of lesson.json in language xx.
export interface LessonTranslation {
  title: string; level: string; goals: string[];
  observables: Record<string, string>; parameters: Record<string, string>;
}
export interface LessonFiles {
  id: string; scene: string; markdown: string; teacher: string; expected: string;
  json: string;      // lesson.json text (handed to the simulation core)
  meta: LessonMeta;  // lesson.json parsed
  /// By language: lesson.xx.md, teacher.xx.md and lesson.xx.json (a language is listed only with all three).
  translations: Record<string, { markdown: string; teacher: string; meta: LessonTranslation }>;
}

const metas = import.meta.glob('@lessons/*/lesson.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const scenes = import.meta.glob('@lessons/*/scene.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const texts = import.meta.glob('@lessons/*/lesson.md', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const teachers = import.meta.glob('@lessons/*/teacher.md', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const expected = import.meta.glob('@lessons/*/expected.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const translatedTexts = import.meta.glob('@lessons/*/lesson.*.md', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const translatedTeachers = import.meta.glob('@lessons/*/teacher.*.md', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const translatedMetas = import.meta.glob('@lessons/*/lesson.*.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;

/// The topics in course order (as hooke::lesson_topics() in the core) and how the picker names them.
export const TOPICS: [string, string][] = [
  ['oscillations', 'Oscillations'], ['numerical-methods', 'Numerical methods'], ['rotation', 'Rotation'], ['contact', 'Contact'],
];
const rank = (topic: string) => { const i = TOPICS.findIndex(([t]) => t === topic); return i < 0 ? TOPICS.length : i; };

function folder(path: string): string {
  const parts = path.split('/');
  return parts[parts.length - 2];
}

function byFolder(files: Record<string, string>): Map<string, string> {
  const m = new Map<string, string>();
  for (const [p, text] of Object.entries(files)) m.set(folder(p), text);
  return m;
}

/// Files named base.xx.ext, by folder and language xx.
function byLanguage(files: Record<string, string>): Map<string, Map<string, string>> {
  const m = new Map<string, Map<string, string>>();
  for (const [p, text] of Object.entries(files)) {
    const lang = /\.([a-z]{2})\.[a-z]+$/.exec(p)?.[1];
    if (!lang) continue;
    const f = folder(p);
    if (!m.has(f)) m.set(f, new Map());
    m.get(f)!.set(lang, text);
  }
  return m;
}

function translationsOf(id: string, md: Map<string, Map<string, string>>, te: Map<string, Map<string, string>>,
  js: Map<string, Map<string, string>>): LessonFiles['translations'] {
  const out: LessonFiles['translations'] = {};
  for (const [lang, json] of js.get(id) ?? []) {
    const markdown = md.get(id)?.get(lang), teacher = te.get(id)?.get(lang);
    if (markdown === undefined || teacher === undefined) { console.warn(`lessons/${id}: lesson.${lang}.json without lesson.${lang}.md and teacher.${lang}.md: left out`); continue; }
    try { out[lang] = { markdown, teacher, meta: JSON.parse(json) as LessonTranslation }; }
    catch { console.warn(`lessons/${id}/lesson.${lang}.json is not valid JSON: left out`); }
  }
  return out;
}

let cache: LessonFiles[] | null = null;

/// Every lesson in course order: by topic, then lesson.json "order", then id.
export function lessonFiles(): LessonFiles[] {
  if (cache) return cache;
  const sc = byFolder(scenes), md = byFolder(texts), te = byFolder(teachers), ex = byFolder(expected);
  const tmd = byLanguage(translatedTexts), tte = byLanguage(translatedTeachers), tjs = byLanguage(translatedMetas);
  const out: LessonFiles[] = [];
  for (const [id, json] of byFolder(metas)) {
    const scene = sc.get(id);
    if (scene === undefined) continue;
    let meta: LessonMeta;
    try { meta = JSON.parse(json) as LessonMeta; } catch { console.warn(`lessons/${id}/lesson.json is not valid JSON: left out`); continue; }
    out.push({ id, scene, markdown: md.get(id) ?? '', teacher: te.get(id) ?? '', expected: ex.get(id) ?? '', json, meta,
      translations: translationsOf(id, tmd, tte, tjs) });
  }
  cache = out.sort((a, b) => rank(a.meta.topic) - rank(b.meta.topic) || a.meta.order - b.meta.order || a.id.localeCompare(b.id));
  return cache;
}

/// Title of a lesson (lesson.json "title", or its translation's in the page's language).
export function lessonTitle(l: LessonFiles): string {
  return l.translations[locale()]?.meta.title || l.meta.title || l.id;
}

/// The student's text in the page's language (lesson.xx.md), else lesson.md.
export function lessonMarkdown(l: LessonFiles): string {
  return l.translations[locale()]?.markdown ?? l.markdown;
}

/// The teacher's notes in the page's language (teacher.xx.md), else teacher.md.
export function lessonTeacher(l: LessonFiles): string {
  return l.translations[locale()]?.teacher ?? l.teacher;
}
