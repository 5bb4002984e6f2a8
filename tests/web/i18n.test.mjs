// The page's languages in Debian's Chromium (npm playwright-core): one page, opened with ?lang=es.
// - The string tables: Spanish has every key of English with the same placeholders; German every
//   key of the controls (the page's own texts; the core's messages fall back to its English).
// - The language is chosen by ?lang=, then the saved choice, then navigator.languages, then English;
//   numbers and plurals follow the language (Intl).
// - With ?lang=es no English text is left on the page for the four translated lessons, in student
//   and in teacher mode: every text node and every aria-label / title / placeholder / alt is
//   compared with the English table (each entry a pattern, its placeholders matching anything) and
//   searched for English words no Spanish text has (a control added without a table entry), and
//   the page's text for the lines of the lesson's English lesson.md and teacher.md. The same walk
//   on the English page must find them (the check is not blind).
// - The core's coded messages in Spanish: an advisor warning (a scene strained at rest) and a
//   blow-up (the stability lesson), formatted from their codes and params.
// - The picker switches the language in place and saves the choice.
// Run: node --test tests/web/i18n.test.mjs (env as web_browser: HOOKE_SITE, HOOKE_WEB_DIR, ...)
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { openPage, startSite, until as untilIn, withoutConfig404 } from './browser.mjs';

const src = process.env.HOOKE_SOURCE_DIR;
const site = process.env.HOOKE_SITE;
const lessonsDir = join(src, 'lessons');
const shots = process.env.HOOKE_SHOTS ?? join(site, '..', 'screenshots');
mkdirSync(shots, { recursive: true });
/// The four lessons translated into Spanish.
const TRANSLATED = ['01-cube-pendulum', '02-top', '04-unbalanced-top', '05-irregular-object'];

let web, browser, page, errors;
before(async () => {
  ({ web, browser } = await startSite());
  ({ page, errors } = await openPage(browser.context, `${web.url}?lang=es&lesson=${TRANSLATED[0]}`));
  await until(() => window.hooke?.client?.model, null, 'the first scene', 90000);
});
after(async () => { await page?.close(); await browser?.close(); await web?.close(); });

/// (this file's one page)
const until = (fn, arg, what, timeout = 45000) => untilIn(page, fn, arg, what, timeout);
const realErrors = () => withoutConfig404(errors);

/// The English lines of a lesson's markdown files worth looking for on the page: markdown syntax
/// removed, only lines with at least four words of letters (formulas and numbers read the same in
/// both languages).
function englishLines(id) {
  const out = [];
  for (const f of ['lesson.md', 'teacher.md']) {
    for (const raw of readFileSync(join(lessonsDir, id, f), 'utf8').split('\n')) {
      if (raw.startsWith('|') || raw.startsWith('<!--')) continue;  // the observables table: numbers and ids
      const line = raw.replace(/^#+\s*|^\s*[-*]\s+|^\s*\d+\.\s+/g, '').replace(/\*\*|`|\[|\]\([^)]*\)/g, '').replace(/\s+/g, ' ').trim();
      if ((line.match(/\b[A-Za-z]{3,}\b/g) ?? []).length >= 4) out.push(line);
    }
  }
  return out;
}

/// Everything the page shows a user or a screen reader (text nodes, and aria-label, title,
/// placeholder, alt), compared with the English table's entries (where the Spanish entry differs)
/// and with English lesson lines; returns what is still English, with where it is.
async function englishLeft(lines) {
  // the picker lists every lesson: the ones not translated keep their own (English) title
  const untranslated = readdirSync(lessonsDir).filter((d) => existsSync(join(lessonsDir, d, 'lesson.json')) && !existsSync(join(lessonsDir, d, 'lesson.es.json')));
  return page.evaluate(([lines, untranslated]) => {
    const { tables } = window.hooke.i18n;
    const esc = (s) => s.replace(/[.*+?^$()|[\]\\]/g, '\\$&');
    const patterns = [];
    for (const [key, en] of Object.entries(tables.en)) {
      const es = tables.es[key];
      for (const form of typeof en === 'string' ? [en] : Object.values(en)) {
        const other = typeof es === 'string' ? es : es?.[Object.keys(en).find((k) => en[k] === form)];
        if (other === form) continue;  // the same in both languages ("dt", "E + W", "CSV")
        // the whole text of a node is the entry, its placeholders standing for anything
        if (!/[A-Za-z]{3,}/.test(form.replace(/\{\w+(?::\w+)?\}/g, ''))) continue;  // units and symbols
        const body = form.trim().split(/\{\w+(?::\w+)?\}/).map(esc).join('.+?').replace(/\s+/g, '\\s+');
        patterns.push({ key, re: new RegExp(`^\\s*${body}\\s*$`) });
      }
    }
    const found = [];
    const where = (el) => `${el.tagName.toLowerCase()}${el.id ? `#${el.id}` : ''}${el.className && typeof el.className === 'string' ? `.${el.className.split(' ')[0]}` : ''}`;
    // English words no Spanish text has: they find English that never went through the table
    // (controls added without an entry). The lesson text is left to the line check (its Spanish
    // cites the paper's English title).
    const words = /\b(the|and|with|from|this|that|your|you|of|is|are|for|to|click|press|play|pause|reset|step|run|save|share|join|host|lesson|spring|springs|mass|energy|class|teacher|stable|rate|integrator|none|off)\b/i;
    const check = (text, el, what) => {
      const s = text.replace(/\s+/g, ' ').trim();
      if (!s) return;
      for (const p of patterns) if (p.re.test(s)) { found.push(`${where(el)} ${what} "${s}" is the English "${p.key}"`); return; }
      const w = el.closest('#lesson-text') ? null : words.exec(s);
      if (w) found.push(`${where(el)} ${what} "${s.slice(0, 80)}" has the English word "${w[1]}"`);
    };
    const walker = document.createTreeWalker(document.documentElement, NodeFilter.SHOW_TEXT);
    for (let n = walker.nextNode(); n; n = walker.nextNode()) {
      const el = n.parentElement;
      if (!el || el.closest('script, style')) continue;
      if (el.matches('#lesson option') && untranslated.includes(el.value)) continue;
      check(n.textContent, el, 'text');
    }
    for (const el of document.querySelectorAll('[aria-label], [title], [placeholder], [alt]')) {
      for (const a of ['aria-label', 'title', 'placeholder', 'alt']) if (el.hasAttribute(a)) check(el.getAttribute(a), el, a);
    }
    check(document.title, document.documentElement, 'document.title');
    // the lesson's English lines in what the page shows (markdown splits a line into several text
    // nodes: bold, code; the rendered text joins them again)
    const shown = document.body.innerText.replace(/\s+/g, ' ');
    for (const l of lines) if (shown.includes(l)) found.push(`the page shows the English lesson line "${l.slice(0, 70)}"`);
    return { found, patterns: patterns.length, lesson: document.getElementById('lesson-text').innerText.length };
  }, [lines, untranslated]);
}

test('the string tables: Spanish complete, German for the controls, the same placeholders', async () => {
  const r = await page.evaluate(() => {
    const { tables } = window.hooke.i18n;
    const holes = (m) => [...new Set((typeof m === 'string' ? [m] : Object.values(m)).join(' ').match(/\{\w+/g) ?? [])].sort().join(',');
    const out = { en: Object.keys(tables.en).length, bad: [] };
    for (const lang of ['es', 'de']) {
      for (const [key, m] of Object.entries(tables[lang])) {
        if (!(key in tables.en)) out.bad.push(`${lang}: ${key} is not an English key`);
        else if (holes(m) !== holes(tables.en[key])) out.bad.push(`${lang}: ${key} has {${holes(m)}}, English {${holes(tables.en[key])}}`);
      }
      const core = /^(advisor|blowup|reason|auto|error)\./;  // the core's messages: German falls back to the core's English
      for (const key of Object.keys(tables.en)) {
        if (!(key in tables[lang]) && (lang === 'es' || !core.test(key))) out.bad.push(`${lang}: ${key} missing`);
      }
    }
    return out;
  });
  assert.ok(r.en >= 150, `the English table has ${r.en} entries`);
  assert.deepEqual(r.bad, []);
});

test('language order: ?lang=, the saved choice, navigator.languages, English; numbers and plurals per language', async () => {
  const r = await page.evaluate(() => {
    const i = window.hooke.i18n;
    const saved = i.locale();
    const nums = {};
    for (const l of ['en', 'es', 'de']) {
      nums[l] = [i.tIn(l, 'hud.t', { t: 1.5 }), i.tIn(l, 'class.teacher', { code: 'K7', count: 1 }), i.tIn(l, 'class.teacher', { code: 'K7', count: 3 }),
        i.tIn(l, 'stab.useStableDt', { dt: 0.00023 })];
    }
    return {
      lang: document.documentElement.lang, picker: document.getElementById('lang').value, current: saved,
      q: i.pickLocale('?lang=de', 'es', ['es-ES']), qRegion: i.pickLocale('?lang=ES-mx', null, []), qUnknown: i.pickLocale('?lang=fr', 'de', ['es']),
      saved: i.pickLocale('', 'es', ['de-DE']), browser: i.pickLocale('', null, ['fr-FR', 'de-AT', 'es']), none: i.pickLocale('', null, ['fr-FR', 'ja']),
      nums,
    };
  });
  assert.equal(r.lang, 'es');
  assert.equal(r.picker, 'es');
  assert.equal(r.current, 'es');
  assert.equal(r.q, 'de');
  assert.equal(r.qRegion, 'es');
  assert.equal(r.qUnknown, 'de', 'an unknown ?lang= falls through to the saved choice');
  assert.equal(r.saved, 'es');
  assert.equal(r.browser, 'de', 'the first of navigator.languages the page has');
  assert.equal(r.none, 'en');
  assert.deepEqual(r.nums.en, ['t = 1.500 s', 'class K7: 1 student', 'class K7: 3 students', 'Use stable dt (0.00023 s)']);
  assert.deepEqual(r.nums.es, ['t = 1,500 s', 'clase K7: 1 estudiante', 'clase K7: 3 estudiantes', 'Usar un dt estable (0,00023 s)']);
  assert.deepEqual(r.nums.de, ['t = 1,500 s', 'Klasse K7: 1 Schüler/in', 'Klasse K7: 3 Schüler/innen', 'Stabiles dt verwenden (0,00023 s)']);
});

test('?lang=es: no English string left for the four translated lessons, in student and teacher mode', async () => {
  // the page shows something to check: numbers, the inspector (a spring), plots with data
  await page.evaluate(() => window.hooke.client.send({ type: 'step', n: 20 }));
  await until(() => window.hooke.client.frame?.named.steps >= 20, null, '20 steps');
  for (const id of TRANSLATED) {
    await page.selectOption('#lesson', id);
    await until((id) => window.hooke.client.model?.source?.lesson === id, id, `lesson ${id}`);
    await page.evaluate(() => window.hooke.client.send({ type: 'step', n: 10 }));
    await until(() => window.hooke.client.frame?.named.steps >= 10, null, '10 steps');
    await page.evaluate(() => window.hooke.inspector.show({ kind: 'spring', index: 3 }));
    await page.waitForTimeout(250);  // plots redraw every 100 ms
    const lines = englishLines(id);
    assert.ok(lines.length >= 30, `${id}: only ${lines.length} English lines to look for`);
    for (const teacher of [false, true]) {
      if ((await page.isChecked('#teacher-mode')) !== teacher) await page.click('#teacher-mode');
      const r = await englishLeft(lines);
      const mode = teacher ? 'teacher' : 'student';
      assert.ok(r.patterns >= 100, `${r.patterns} English patterns`);
      assert.ok(r.lesson > 1500, `${id} (${mode}): the lesson text is missing (${r.lesson} characters)`);
      await page.screenshot({ path: join(shots, `i18n-es-${id}-${mode}.png`) });
      assert.deepEqual(r.found, [], `${id} (${mode} mode): English left on the Spanish page`);
      const shown = await page.locator('#lesson-text').innerText();
      assert.match(shown, /Predice/, `${id}: the Spanish lesson text`);
      if (teacher) assert.match(shown, /notas docentes[\s\S]*respuestas/i, `${id}: the Spanish teacher's notes`);
      else assert.doesNotMatch(shown, /notas docentes/i);
    }
    const picker = await page.evaluate(() => document.querySelector('#lesson option:checked').textContent);
    const es = JSON.parse(readFileSync(join(lessonsDir, id, 'lesson.es.json'), 'utf8'));
    assert.equal(picker, es.title, `${id}: the picker shows the Spanish title`);
  }
  await page.click('#teacher-mode');
  assert.deepEqual(realErrors(), []);
});

test('Spanish page: the advisor warning and the blow-up come from their codes, in Spanish', async () => {
  // a cube whose springs are 8 % too long at rest: the advisor's "strain_at_rest" warning
  await page.selectOption('#lesson', TRANSLATED[0]);
  await until((id) => window.hooke.client.model?.source?.lesson === id, TRANSLATED[0], 'the cube');
  const warning = await page.evaluate(async () => {
    const scene = await window.hooke.client.scene(), m = window.hooke.client.model;
    const rest = new Map(m.spring_ids.map((id, i) => [id, m.rest[i]]));
    scene.springs.forEach((s, i) => { s.rest = 1.08 * rest.get(s.id ?? `s${i}`); });
    window.hooke.client.send({ type: 'load', scene });
    return scene.springs.length;
  });
  assert.ok(warning > 0);
  const w = await until(() => {
    const li = document.querySelector('#advisor-warnings li[data-code=strain_at_rest]');
    const ev = window.hooke.client.advisor?.warnings?.find((x) => x.code === 'strain_at_rest');
    return li && !document.getElementById('advisor-warnings').hidden && ev ? { text: li.textContent, message: ev.message, params: ev.params } : null;
  }, null, 'the strain_at_rest warning');
  assert.ok(w.params && w.params.strain > 0.05 && w.params.limit > 0, `params ${JSON.stringify(w.params)}`);
  assert.match(w.text, /^⚠ los muelles están deformados un \d+(,\d+)?\s?% en el estado inicial \(más del \d+(,\d+)?\s?%\)/, w.text);
  assert.ok(!w.text.includes(w.message), 'the Spanish page does not show the English message');
  assert.match(w.message, /^springs are strained by/, 'the core still sends its English message');

  // the stability lesson blows up: its explanation in Spanish, its numbers with a decimal comma
  const stab = (await page.evaluate(() => [...document.querySelectorAll('#lesson option')].map((o) => o.value))).find((v) => /stab/.test(v));
  assert.ok(stab, 'a stability lesson in the picker');
  await page.selectOption('#lesson', stab);
  await until((id) => window.hooke.client.model?.source?.lesson === id, stab, stab);
  await page.click('#play');
  await until(() => !document.getElementById('blowup').hidden, null, 'the blow-up panel', 30000);
  await until(() => /rebobinada|detenida/.test(document.getElementById('rewind-msg').textContent), null, 'the rewind in Spanish');
  const b = await page.evaluate(() => ({
    text: document.getElementById('blowup-msg').textContent, ev: window.hooke.client.lastBlowup,
    button: document.getElementById('use-stable').textContent, rewind: document.getElementById('rewind-msg').textContent,
  }));
  assert.ok(b.ev.code && b.ev.reason_code && b.ev.params, `the blow-up event has code, reason_code and params: ${JSON.stringify(b.ev)}`);
  assert.match(b.ev.code, /^unstable_/);
  assert.match(b.text, /^inestable en t = \d+(,\d+)?: h·omega_step = \d+(,\d+)? /, b.text);
  assert.match(b.text, /\((estado no finito|la energía E \+ W creció .* J \(límite .* J\))\)$/, b.text);
  assert.doesNotMatch(b.text, /unstable|exceeds|stable for/, 'no English in the blow-up text');
  assert.match(b.button, /^Usar un dt estable \(\d+,\d+(E-\d+)? s\)$/, b.button);
  assert.match(b.rewind, /t = \d+,\d{4} s$/, b.rewind);
  await page.screenshot({ path: join(shots, 'i18n-es-blowup.png') });
  // the same event on an English page is the core's own message
  const en = await page.evaluate(() => { window.hooke.i18n.setLocale('en', false); const s = document.getElementById('blowup-msg').textContent; window.hooke.i18n.setLocale('es', false); return s; });
  assert.equal(en, b.ev.message);
});

test('the check finds English: the same walk on the English page', async () => {
  await page.selectOption('#lesson', TRANSLATED[0]);
  await until((id) => window.hooke.client.model?.source?.lesson === id, TRANSLATED[0], 'the cube');
  await page.evaluate(() => window.hooke.i18n.setLocale('en', false));
  if (!(await page.isChecked('#teacher-mode'))) await page.click('#teacher-mode');
  const r = await englishLeft(englishLines(TRANSLATED[0]));
  await page.click('#teacher-mode');
  await page.evaluate(() => window.hooke.i18n.setLocale('es', false));
  const table = r.found.filter((f) => f.includes('is the English')), lines = r.found.filter((f) => f.includes('lesson line'));
  // the controls of the page (play, step, reset, the plots' titles, ...) and most lines of the lesson
  assert.ok(table.length >= 40, `only ${table.length} English table texts found on the English page:\n${table.join('\n')}`);
  assert.ok(lines.length >= 0.8 * englishLines(TRANSLATED[0]).length, `only ${lines.length} of ${englishLines(TRANSLATED[0]).length} English lesson lines found`);
  for (const key of ['ctl.play', 'ctl.reset', 'bar.teacher', 'plot.energy', 'cmp.on', 'lesson.teacherNotes', 'bar.code.label']) {
    assert.ok(table.some((f) => f.includes(`"${key}"`)), `the walk does not find "${key}" on the English page`);
  }
});

test('the picker switches the language in place and saves the choice', async () => {
  const t0 = await page.evaluate(() => window.hooke.client.frame.t);
  await page.selectOption('#lang', 'de');
  const de = await page.evaluate(() => ({
    lang: document.documentElement.lang, lesson: document.querySelector('[data-i18n="bar.lesson"]').textContent,
    play: document.getElementById('play').textContent, saved: localStorage.getItem('hooke-lang'),
    plot: document.querySelector('.plot[data-plot="Energy"] .u-title')?.textContent, t: window.hooke.client.frame.t,
  }));
  assert.deepEqual({ ...de, t: undefined }, { lang: 'de', lesson: 'Lektion', play: 'Start', saved: 'de', plot: 'Energie', t: undefined });
  assert.ok(de.t >= t0, 'the simulation was not reloaded');
  await page.selectOption('#lang', 'en');
  const en = await page.evaluate(() => ({ lesson: document.querySelector('[data-i18n="bar.lesson"]').textContent, saved: localStorage.getItem('hooke-lang'), lang: document.documentElement.lang }));
  assert.deepEqual(en, { lesson: 'Lesson', saved: 'en', lang: 'en' });
  assert.deepEqual(realErrors(), []);
});
