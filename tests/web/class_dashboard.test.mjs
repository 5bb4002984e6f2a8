// The class dashboard in Debian's Chromium (npm playwright-core) against a test hooke-server:
// what the teacher and two named students see. One server, three pages, one test of many checks
// (it must stay well under 90 s): the roster, explore mode with two different k in the teacher's
// table, showing one student's session, "bring back", a verified and a forged hand-in, the CSV,
// pushing a lesson to every student in one step.
// Run: node --test --test-concurrency=1 tests/web/class_dashboard.test.mjs
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { litPixels, openReady, startSite, until as untilIn } from './browser.mjs';
import { haveServer, startServer } from './server.mjs';

const src = process.env.HOOKE_SOURCE_DIR;
const site = process.env.HOOKE_SITE;
const shots = process.env.HOOKE_SHOTS ?? join(site, '..', 'screenshots');
const lessonsDir = process.env.HOOKE_LESSONS_DIR ?? join(src, 'lessons');
const LESSON = '01-cube-pendulum';
const TEACHER_KEY = 'dashboard-test-teacher-key';
mkdirSync(shots, { recursive: true });

let browser, srv;
before(async () => {
  if (!haveServer) return;
  ({ browser } = await startSite({ serve: false }));
  // Three pages start the wasm core and WebGL in software: on a busy 2-core machine a page's load
  // event can take longer than playwright's default 30 s.
  browser.context.setDefaultNavigationTimeout(120000);
  srv = await startServer({ teacherKey: TEACHER_KEY, lessonsDir, tag: 'dash' });
});
after(async () => { await browser?.close(); await srv?.stop(); });

const until = (page, fn, arg, what, timeout = 45000) => untilIn(page, fn, arg, what, timeout);
const open = (url) => openReady(browser.context, url, { timeout: 90000 });  // wasm start and the advisor's pilot runs: seconds on a busy machine

/// Visible text of a locator ('' when absent or hidden).
async function visibleText(loc) {
  if (!(await loc.count()) || !(await loc.first().isVisible())) return '';
  return loc.first().innerText();
}

test('class dashboard: roster, explore with two k, show, bring back, verified hand-ins, CSV, push a lesson', { skip: !haveServer && 'no hooke-server built' }, async () => {
  const teacher = await open(`${srv.url}?lesson=${LESSON}`);
  teacher.once('dialog', (d) => d.accept(TEACHER_KEY));
  await teacher.click('#host-class');
  const code = await until(teacher, () => window.hooke.classCode, null, 'the class code');
  await teacher.locator('#dashboard').waitFor({ state: 'visible' });
  assert.match(await teacher.locator('#dashboard h3').innerText(), new RegExp(`Class ${code}`, 'i'));  // h3 is upper-cased by the style

  // Two named students; a name with markup shows as text, never as markup.
  const ada = await open(`${srv.url}?join=${code}&name=Ada`);
  const grace = await open(`${srv.url}?join=${code}&name=${encodeURIComponent('Grace H.')}`);
  for (const [p, n] of [[ada, 'Ada'], [grace, 'Grace H.']]) {
    await until(p, () => window.hooke.client.role === 'viewer', null, `${n} joined`);
    await p.locator('#handin-form').waitFor({ state: 'visible' });
  }
  await until(teacher, () => document.querySelectorAll('#dash-roster li.on').length === 2, null, 'two connected students on the roster');
  const roster = await visibleText(teacher.locator('#dash-roster'));
  assert.match(roster, /● Ada/);
  assert.match(roster, /● Grace H\./);
  assert.match(await visibleText(teacher.locator('#dashboard h4')), /2 connected of 2/i);

  // Explore: each student gets a private copy and may edit it; two different k.
  await teacher.click('#dash-explore');
  for (const p of [ada, grace]) {
    await until(p, () => window.hooke.client.role === 'solo' && document.getElementById('class-info').textContent.includes('exploring'), null, 'explore mode at the student');
    assert.equal(await p.evaluate(() => document.getElementById('play').disabled), false, 'an exploring student has the controls');
  }
  const setK = (k) => window.hooke.client.edit(window.hooke.client.model.k.map((_, index) => ({ op: 'set_spring', index, k })));
  await ada.evaluate(setK, 20000);
  await grace.evaluate(setK, 50000);
  await until(teacher, () => {
    const row = (n) => document.querySelector(`#dash-students tr[data-name="${n}"]`)?.children[1]?.textContent;
    return row('Ada') === '20000' && row('Grace H.') === '50000';
  }, null, "the teacher's table showing both students' k");
  const table = await visibleText(teacher.locator('#dash-students'));
  assert.match(table, /Ada\s+20000/);
  assert.match(table, /Grace H\.\s+50000/);
  await teacher.screenshot({ path: join(shots, 'dashboard-explore.png') });
  assert.equal(await teacher.evaluate(() => window.hooke.client.model.k[0]), 100000, "the teacher's own session keeps k = 1e5");

  // Show Ada's session to the class: Grace sees it (k = 2e4), read-only.
  await teacher.locator('#dash-students tr[data-name="Ada"] button').click();
  await until(grace, () => window.hooke.client.role === 'viewer' && window.hooke.client.model.k[0] === 20000, null, "Ada's session at Grace");
  await until(teacher, () => window.hooke.client.model.k[0] === 20000, null, "Ada's session at the teacher");
  assert.match(await visibleText(grace.locator('#dashboard h3')), /watching Ada/i);

  // Bring back: both students follow the teacher's session again (k = 1e5), read-only.
  await teacher.click('#dash-follow');
  for (const p of [ada, grace]) {
    await until(p, () => window.hooke.client.role === 'viewer' && window.hooke.client.model.k[0] === 100000, null, "back on the teacher's session");
    assert.equal(await p.evaluate(() => document.getElementById('play').disabled), true, 'read-only again');
  }
  await until(teacher, () => window.hooke.client.model.k[0] === 100000, null, 'the teacher back on its session');

  // The teacher runs 400 steps; each student reads E + W off the frame and hands it in: Ada the
  // true value, Grace a forged one. The server re-runs the run and marks them.
  await teacher.evaluate(() => window.hooke.client.send({ type: 'step', n: 400 }));
  for (const p of [ada, grace]) await until(p, () => window.hooke.client.frame?.named.steps === 400, null, 'frame after 400 steps');
  const total = await ada.evaluate(() => window.hooke.client.frame.named.total);
  assert.ok(Number.isFinite(total));
  const handIn = async (p, answer, value) => {
    await p.fill('#handin-answer', answer);
    await p.selectOption('#handin-quantity', 'total');
    await p.fill('#handin-value', String(value));
    await p.click('#handin-submit');
    await until(p, () => document.querySelector('#dash-handin-list tr[data-status="verified"], #dash-handin-list tr[data-status="not_verified"]'), null, 'the hand-in answer', 60000);
  };
  await handIn(ada, `E + W = ${total} J after 400 steps`, total);
  await handIn(grace, 'E + W = 1 J', total + 1);
  assert.match(await visibleText(ada.locator('#dash-handin-list')), /✓ verified/);
  assert.match(await visibleText(grace.locator('#dash-handin-list')), /✗ not verified/);
  await until(teacher, () => document.querySelectorAll('#dash-handin-list tr[data-status="verified"], #dash-handin-list tr[data-status="not_verified"]').length === 2, null, 'both hand-ins at the teacher');
  const list = await visibleText(teacher.locator('#dash-handin-list'));
  assert.match(list, /Ada[\s\S]*✓ verified/);
  assert.match(list, /Grace H\.[\s\S]*✗ not verified/);
  await teacher.screenshot({ path: join(shots, 'dashboard-handins.png') });

  // The teacher downloads the hand-ins CSV: both rows, yes and no.
  const [download] = await Promise.all([teacher.waitForEvent('download'), teacher.click('#dash-handins-csv')]);
  const csv = readFileSync(await download.path(), 'utf8');
  const rows = csv.trim().split('\n');
  assert.equal(rows.length, 3, csv);
  assert.match(rows[1], /,Ada,.*,total,.*,yes,/);
  assert.match(rows[2], /,Grace H\.,.*,total,.*,no,/);
  const readCsv = async (button) => {
    const [dl] = await Promise.all([teacher.waitForEvent('download'), teacher.click(button)]);
    return readFileSync(await dl.path(), 'utf8');
  };
  const activity = await readCsv('#dash-activity-csv');
  assert.match(activity, /,join,Ada,/);
  assert.match(activity, /,mode,,explore/);
  assert.match(activity, /,handin,Grace H\.,E \+ W = 1 J/);

  // The body is drawn at every page.
  for (const p of [teacher, ada, grace]) {
    const px = await litPixels(p);
    assert.ok(px.lit > px.total * 0.005, 'canvas not blank');
  }
  // Push a lesson in one step: in explore mode the teacher picks the top and pushes it; the
  // teacher's session loads it and both students' copies start again from it.
  await teacher.click('#dash-explore');
  for (const p of [ada, grace]) await until(p, () => window.hooke.client.role === 'solo', null, 'explore mode again');
  const cubeParticles = await ada.evaluate(() => window.hooke.client.model.ids.length);
  await teacher.selectOption('#dash-lesson', '02-top');
  await teacher.click('#dash-push-lesson');
  const topParticles = await until(teacher, () => window.hooke.client.model?.source?.lesson === '02-top' && window.hooke.client.model.ids.length, null, 'the top in the teacher\'s session');
  assert.notEqual(topParticles, cubeParticles);
  for (const p of [ada, grace])
    await until(p, (n) => window.hooke.client.role === 'solo' && window.hooke.client.model?.ids.length === n, topParticles, 'the pushed lesson at the student');
  assert.match(await visibleText(teacher.locator('#lesson-text')), /top/i);
  const pushed = await readCsv('#dash-activity-csv');
  assert.match(pushed, /,load,,02-top/);
  assert.match(pushed, /,push,,/);
  for (const p of [teacher, ada, grace]) assert.deepEqual(p.errors.filter((e) => !e.includes('Failed to load resource')), []);
  for (const p of [teacher, ada, grace]) await p.close();
});
