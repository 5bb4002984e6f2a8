// With a server, the lesson picker lists the server's lessons (GET /api/lessons reads its lessons
// folder on every request), so a lesson folder a teacher adds appears without rebuilding the page.
// Lessons the page does not bundle are fetched (GET /api/lessons/ID) for their texts and run on
// the server, whose Controller has their files.
import type { LessonFiles, LessonMeta } from './lessons';

export interface ServerLesson extends LessonFiles { server: true }

export const isServerOnly = (l: LessonFiles | undefined): boolean => !!l && (l as Partial<ServerLesson>).server === true;

/// Adds the server's lessons that `lessons` lacks (in place, keeping the course order); returns how many.
export async function addServerLessons(lessons: LessonFiles[], topics: string[]): Promise<number> {
  const r = await fetch('api/lessons');
  if (!r.ok) return 0;
  const list = (await r.json()) as (LessonMeta & { id: string })[];
  let added = 0;
  for (const meta of list) {
    if (!meta?.id || lessons.some((l) => l.id === meta.id)) continue;
    const d = await fetch(`api/lessons/${encodeURIComponent(meta.id)}`);
    if (!d.ok) continue;
    const body = (await d.json()) as { scene: unknown; lesson: string; teacher: string; meta: unknown; expected: unknown };
    // A server lesson comes in the language its folder is written in: no translations.
    const lesson: ServerLesson = { id: meta.id, scene: JSON.stringify(body.scene), markdown: body.lesson ?? '', teacher: body.teacher ?? '',
      expected: body.expected ? JSON.stringify(body.expected) : '', json: JSON.stringify(body.meta), meta, translations: {}, server: true };
    lessons.push(lesson);
    added++;
  }
  const rank = (t: string) => { const i = topics.indexOf(t); return i < 0 ? topics.length : i; };
  lessons.sort((a, b) => rank(a.meta.topic) - rank(b.meta.topic) || a.meta.order - b.meta.order || a.id.localeCompare(b.id));
  return added;
}
