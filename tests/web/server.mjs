// A test hooke-server for the browser tests: started on 127.0.0.1 with HTTP and WebSocket ports
// chosen by the operating system (port 0), a fresh data folder under TMPDIR, stopped by the test.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { join } from 'node:path';

/// The hooke-server binary of this build (HOOKE_SERVER), when it was built.
export const haveServer = !!process.env.HOOKE_SERVER && existsSync(process.env.HOOKE_SERVER);

/// Start hooke-server serving the built site (HOOKE_SITE) and the lessons in `lessonsDir` with
/// `teacherKey`; resolves once it prints its address, to { url, log(), stop() }. `log()` is what it
/// wrote to stderr so far; `stop()` ends it (SIGTERM), waits for it and removes its data folder.
/// Rejects with the server's log when it exits or has not started within `timeout` ms.
export async function startServer({ teacherKey, lessonsDir = process.env.HOOKE_LESSONS_DIR ?? join(process.env.HOOKE_SOURCE_DIR, 'lessons'),
  site = process.env.HOOKE_SITE, tag = 'web', timeout = 10000 }) {
  const data = mkdtempSync(join(process.env.TMPDIR ?? '/tmp', `hooke-${tag}-srv-`));
  const proc = spawn(process.env.HOOKE_SERVER, ['--host', '127.0.0.1', '--port', '0', '--ws-port', '0', '--web-root', site,
    '--data-dir', data, '--lessons-dir', lessonsDir, '--teacher-key', teacherKey], { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  proc.stderr.on('data', (d) => { log += d; });
  const exited = new Promise((r) => proc.once('exit', r));
  const stop = async () => {
    if (proc.exitCode === null && proc.signalCode === null) proc.kill('SIGTERM');
    await exited;
    rmSync(data, { recursive: true, force: true });
  };
  try {
    const url = await new Promise((ok, fail) => {
      let out = '';
      proc.stdout.on('data', (d) => { out += d; const m = /hooke-server: (http:\/\/[^/\s]+\/)/.exec(out); if (m) ok(m[1]); });
      proc.on('exit', (c) => fail(new Error(`hooke-server exited (${c}): ${log}`)));
      setTimeout(() => fail(new Error(`hooke-server did not start: ${log}`)), timeout);
    });
    return { url, log: () => log, stop };
  } catch (e) {
    await stop();
    throw e;
  }
}
