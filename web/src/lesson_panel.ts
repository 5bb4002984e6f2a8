// The lesson picker (grouped by topic in course order) and the lesson text: the student's
// lesson.md, and in teacher mode the lesson's teacher.md (answers, theory, how to run it) below it.
import { marked } from 'marked';
import { TOPICS, lessonMarkdown, lessonTeacher, lessonTitle, type LessonFiles } from './lessons';
import { t } from './i18n';

/// Fills the picker with one <optgroup> per topic, in course order.
export function fillPicker(sel: HTMLSelectElement, lessons: LessonFiles[]): void {
  sel.innerHTML = '';
  let group: HTMLOptGroupElement | null = null;
  for (const l of lessons) {
    const label = TOPICS.some(([id]) => id === l.meta.topic) ? t(`topic.${l.meta.topic}` as never) : l.meta.topic;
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
  let html = marked.parse(lessonMarkdown(l)) as string;
  if (teacher) {
    const notes = lessonTeacher(l);
    html += notes
      ? `<section id="teacher-notes" class="teacher"><p class="teacher-tag">${t('lesson.teacherNotes')}</p>${marked.parse(notes) as string}</section>`
      : `<section id="teacher-notes" class="teacher"><p class="muted">${t('lesson.noTeacherNotes')}</p></section>`;
  }
  box.innerHTML = html;
}
