// Reconnect in the browser (Debian's Chromium through playwright-core) against a test hooke-server:
// the page's socket is closed under it (SocketSession.interrupt(), as a network failure would) and
// the page must come back by itself into what it was: the teacher still drives the class, a
// student sees the teacher's frame (same state hash, drawn), a private session the same state,
// also after a reload of the tab. Tokens stay out of the URL and the server's log.
// Run: node --test --test-concurrency=1 tests/web/reconnect.test.mjs
import test, { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { litPixels, openReady, startSite, until } from './browser.mjs';
import { haveServer, startServer } from './server.mjs';

const src = process.env.HOOKE_SOURCE_DIR;
const site = process.env.HOOKE_SITE;
const lessonsDir = process.env.HOOKE_LESSONS_DIR ?? join(src, 'lessons');
const TEACHER_KEY = 'reconnect-test-teacher-key';

let browser, srv;
before(async () => {
  if (!haveServer) return;
  ({ browser } = await startSite({ serve: false }));
  srv = await startServer({ teacherKey: TEACHER_KEY, lessonsDir, tag: 'reconnect' });
});
after(async () => { await browser?.close(); await srv?.stop(); });

const open = (url) => openReady(browser.context, url);

/// The newest frame as the page has it: state hash (hex), time, step count.
const frameOf = (page) => page.evaluate(() => {
  const f = window.hooke.client.frame;
  return { hash: f.hash.toString(16), t: f.t, seq: f.seq };
});
const shownTime = (page) => page.evaluate(() => document.getElementById('hud-t').textContent);
/// Drop the page's socket and wait until it has reconnected (n-th time) and is `role` again.
async function dropAndWait(page, role, n) {
  await page.evaluate(() => window.hooke.client.session.interrupt());
  await until(page, ([r, k]) => {
    const s = window.hooke.client.session;
    return s.reconnects >= k && s.connected && window.hooke.client.role === r;
  }, [role, n], `reconnect #${n} as ${role}`);
}
const stepAndWait = async (page, n) => {
  const before = await page.evaluate(() => window.hooke.client.frame.t);
  await page.evaluate((k) => window.hooke.client.send({ type: 'step', n: k }), n);
  await until(page, (t0) => window.hooke.client.frame.t > t0, before, 'the stepped frame');
};

test('the page reconnects by itself: teacher, student and a private session resume what they were', { skip: !haveServer && 'no hooke-server built' }, async () => {
  const lesson = '01-cube-pendulum';
  // ---- a class: the teacher hosts, a student joins ----
  const teacher = await open(`${srv.url}?lesson=${lesson}`);
  teacher.once('dialog', (d) => d.accept(TEACHER_KEY));
  await teacher.click('#host-class');
  const code = await until(teacher, () => window.hooke.classCode, null, 'the class code');
  await until(teacher, () => window.hooke.client.model && window.hooke.client.role === 'teacher', null, 'hosting');
  const saved = await teacher.evaluate(() => JSON.parse(sessionStorage.getItem('hooke-connection')));
  assert.equal(saved.class, code);
  assert.equal(saved.role, 'teacher');
  assert.match(saved.token, /^[0-9a-f]{64}$/, 'the teacher token is kept in this tab');
  const student = await open(`${srv.url}?join=${code}`);
  await until(student, () => window.hooke.client.role === 'viewer' && window.hooke.client.model, null, 'joining');

  // The teacher's socket is closed: the page reconnects, hosts again, and still drives the class.
  await dropAndWait(teacher, 'teacher', 1);
  await teacher.evaluate(() => window.hooke.client.edit([{ op: 'set_spring', index: 0, k: 43210 }]));
  await until(student, () => window.hooke.client.model.k[0] === 43210, null, "the reconnected teacher's edit at the student");
  await stepAndWait(teacher, 400);
  await until(student, () => window.hooke.client.frame.t > 0, null, 'the stepped frame at the student');

  // The student's socket is closed: it rejoins and shows the teacher's frame (a new frame: the
  // class session's catch-up after the join).
  const seqBefore = (await frameOf(student)).seq;
  await dropAndWait(student, 'viewer', 1);
  const tf = await frameOf(teacher);
  await until(student, ([h, q]) => window.hooke.client.frame.hash.toString(16) === h && window.hooke.client.frame.seq > q,
    [tf.hash, seqBefore], "the teacher's frame at the student");
  assert.equal((await frameOf(student)).t, tf.t);
  // Each page writes its clock when it next draws a frame: wait for both to show the frame's time.
  await until(teacher, ([t]) => document.getElementById('hud-t').textContent.includes(t), [tf.t.toFixed(3)], "the teacher's clock");
  await until(student, ([t]) => document.getElementById('hud-t').textContent.includes(t), [tf.t.toFixed(3)], "the student's clock");
  assert.equal(await shownTime(student), await shownTime(teacher), 'the student sees the teacher\'s time');
  const px = await litPixels(student);
  assert.ok(px.lit > px.total * 0.005, 'the body is drawn at the student after the reconnect');
  assert.equal(await student.evaluate(() => document.getElementById('play').disabled), true, 'still read-only');

  // ---- a private session on the server ----
  const solo = await open(`${srv.url}?lesson=${lesson}&run=server`);
  await stepAndWait(solo, 700);
  const before = await frameOf(solo);
  const shownBefore = await shownTime(solo);
  const resumeToken = await solo.evaluate(() => JSON.parse(sessionStorage.getItem('hooke-connection')).resume);
  assert.match(resumeToken, /^[0-9a-f]{64}$/);
  await dropAndWait(solo, 'solo', 1);
  await until(solo, ([h, q]) => window.hooke.client.events.some((e) => e.type === 'resumed') &&
    window.hooke.client.frame.seq > q && window.hooke.client.frame.hash.toString(16) === h, [before.hash, before.seq],
  'the same state after the reconnect');
  // A reload of the tab resumes it too (sessionStorage outlives the reload), at the same state.
  await solo.reload();
  await until(solo, (h) => window.hooke.client?.frame?.hash.toString(16) === h && window.hooke.client.model, before.hash, 'the same state after a reload');
  await until(solo, (t) => document.getElementById('hud-t').textContent === t, shownBefore, 'the same time shown after the reload');
  const spx = await litPixels(solo);
  assert.ok(spx.lit > spx.total * 0.005, 'the body is drawn after the reload');

  // Secrets stay out of URLs and the server's log.
  const log = srv.log();
  for (const p of [teacher, student, solo]) {
    assert.ok(!p.url().includes(saved.token) && !p.url().includes(resumeToken), 'no token in the URL');
  }
  assert.ok(!log.includes(saved.token), 'the teacher token is not in the server log');
  assert.ok(!log.includes(resumeToken), 'the resume token is not in the server log');
  assert.ok(log.includes('resumed a private session'), 'the server logged the resume');
  for (const p of [teacher, student, solo]) assert.deepEqual(p.errors.filter((e) => !e.includes('WebSocket')), []);
  await teacher.close(); await student.close(); await solo.close();
});
