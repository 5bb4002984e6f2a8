// The lessons (lessons/*/lesson.json, scene.json, lesson.md, teacher.md, expected.json), bundled into
// the page at build time so local mode needs no server. A lesson's title, topic and course order
// come from its lesson.json (the file the CLI and the server read too); only folders with a
// lesson.json are lessons.

export interface LessonMeta {
  id: string; title: string; topic: string; order: number; level: string; minutes: number; goals: string[];
}
export interface LessonFiles {
  id: string; scene: string; markdown: string; teacher: string; expected: string;
  json: string;      // lesson.json text (handed to the simulation core)
  meta: LessonMeta;  // lesson.json parsed
}

const metas = import.meta.glob('@lessons/*/lesson.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const scenes = import.meta.glob('@lessons/*/scene.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const texts = import.meta.glob('@lessons/*/lesson.md', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const teachers = import.meta.glob('@lessons/*/teacher.md', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const expected = import.meta.glob('@lessons/*/expected.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;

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

let cache: LessonFiles[] | null = null;

/// Every lesson in course order: by topic, then lesson.json "order", then id.
export function lessonFiles(): LessonFiles[] {
  if (cache) return cache;
  const sc = byFolder(scenes), md = byFolder(texts), te = byFolder(teachers), ex = byFolder(expected);
  const out: LessonFiles[] = [];
  for (const [id, json] of byFolder(metas)) {
    const scene = sc.get(id);
    if (scene === undefined) continue;
    let meta: LessonMeta;
    try { meta = JSON.parse(json) as LessonMeta; } catch { console.warn(`lessons/${id}/lesson.json is not valid JSON: left out`); continue; }
    out.push({ id, scene, markdown: md.get(id) ?? '', teacher: te.get(id) ?? '', expected: ex.get(id) ?? '', json, meta });
  }
  cache = out.sort((a, b) => rank(a.meta.topic) - rank(b.meta.topic) || a.meta.order - b.meta.order || a.id.localeCompare(b.id));
  return cache;
}

/// Title of a lesson (lesson.json "title").
export function lessonTitle(l: LessonFiles): string {
  return l.meta.title || l.id;
}
