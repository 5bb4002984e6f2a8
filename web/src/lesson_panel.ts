// The lesson picker (grouped by topic in course order) and the lesson text: the student's
// lesson.md, and in teacher mode the lesson's teacher.md (answers, theory, how to run it) below it.
import { marked } from 'marked';
import { TOPICS, lessonTitle, type LessonFiles } from './lessons';

/// Fills the picker with one <optgroup> per topic, in course order.
export function fillPicker(sel: HTMLSelectElement, lessons: LessonFiles[]): void {
  sel.innerHTML = '';
  const names = new Map(TOPICS);
  let group: HTMLOptGroupElement | null = null;
  for (const l of lessons) {
    const label = names.get(l.meta.topic) ?? l.meta.topic;
    if (!group || group.label !== label) {
      group = document.createElement('optgroup');
      group.label = label;
      sel.appendChild(group);
    }
    group.appendChild(new Option(lessonTitle(l), l.id));
  }
}

/// Renders a lesson into the text panel; `teacher` adds its teacher's notes.
export function renderLesson(box: HTMLElement, l: LessonFiles | undefined, teacher: boolean): void {
  if (!l) { box.innerHTML = ''; return; }
  let html = marked.parse(l.markdown) as string;
  if (teacher) {
    html += l.teacher
      ? `<section id="teacher-notes" class="teacher"><p class="teacher-tag">Teacher's notes</p>${marked.parse(l.teacher) as string}</section>`
      : '<section id="teacher-notes" class="teacher"><p class="muted">This lesson has no teacher\'s notes.</p></section>';
  }
  box.innerHTML = html;
}
