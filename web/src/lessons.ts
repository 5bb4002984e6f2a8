// The lessons (lessons/*/scene.json, lesson.md, expected.json), bundled into the page at build time
// so local mode needs no server.

export interface LessonFiles { id: string; scene: string; markdown: string; expected: string }

const scenes = import.meta.glob('@lessons/*/scene.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const texts = import.meta.glob('@lessons/*/lesson.md', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
const expected = import.meta.glob('@lessons/*/expected.json', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;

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

/// Every lesson, sorted by id ("01-cube-pendulum", "02-top", ...).
export function lessonFiles(): LessonFiles[] {
  if (cache) return cache;
  const md = byFolder(texts), ex = byFolder(expected);
  cache = [...byFolder(scenes).entries()]
    .map(([id, scene]) => ({ id, scene, markdown: md.get(id) ?? '', expected: ex.get(id) ?? '' }))
    .sort((a, b) => a.id.localeCompare(b.id));
  return cache;
}

/// Title of a lesson: the first markdown heading, else the scene's name, else the id.
export function lessonTitle(l: LessonFiles): string {
  const h = /^#\s+(.+)$/m.exec(l.markdown);
  if (h) return h[1].trim();
  try {
    const name = (JSON.parse(l.scene) as { name?: string }).name;
    if (name) return name;
  } catch { /* fall through */ }
  return l.id;
}
