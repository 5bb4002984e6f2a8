// Launch Debian's Chromium through playwright-core, exactly as DEVELOPERS.md / the brief says.
import { existsSync } from 'node:fs';
import { mkdtemp, rm } from 'node:fs/promises';
import { join } from 'node:path';
import { createRequire } from 'node:module';
import { serveStatic } from './static_server.mjs';

const require = createRequire(join(process.env.HOOKE_WEB_DIR, 'package.json'));
const { chromium } = require('playwright-core');

export const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

/// A fresh persistent context in a temporary profile folder under TMPDIR (set inside the build folder).
export async function launch() {
  const dir = await mkdtemp(join(process.env.TMPDIR ?? '/tmp', 'hooke-chromium-'));
  const context = await chromium.launchPersistentContext(dir, {
    executablePath: process.env.HOOKE_CHROMIUM ?? '/usr/bin/chromium', headless: true, args: CHROMIUM_ARGS,
    viewport: { width: 1400, height: 850 },
  });
  return { context, close: async () => { await context.close(); await rm(dir, { recursive: true, force: true }); } };
}

/// Open a page that records console errors and page errors.
export async function openPage(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  await page.goto(url);
  return { page, errors };
}

/// Pixels of the 3D view that count, and all of them: with `hex` ('#rrggbb') those within 60 of that
/// colour, without it those that differ from the background (the top-left pixel) by more than 60
/// (differences summed over R, G, B).
async function viewPixels(page, hex = null) {
  return page.evaluate((hex) => {
    const src = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const ref = hex ? [1, 3, 5].map((o) => parseInt(hex.slice(o, o + 2), 16)) : [d[0], d[1], d[2]];
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      const diff = Math.abs(d[i] - ref[0]) + Math.abs(d[i + 1] - ref[1]) + Math.abs(d[i + 2] - ref[2]);
      if (hex ? diff <= 60 : diff > 60) n++;
    }
    return { n, total: c.width * c.height };
  }, hex);
}

/// Lit pixels of the 3D canvas: pixels whose colour differs clearly from the background.
export async function litPixels(page) {
  const { n, total } = await viewPixels(page);
  return { lit: n, total };
}

/// Pixels of the 3D view within 60 of the colour `hex` ('#rrggbb'), summed over R, G, B.
export async function colourPixels(page, hex) {
  return (await viewPixels(page, hex)).n;
}

/// What each plot draws: for every series its colour, whether it is drawn, and in how many pixel
/// columns of the plot area its colour appears (a pixel counts when its colour is within 36 of the
/// series' colour, summed over R, G, B, at alpha >= 96: line centres are drawn opaque in that colour).
/// `spanFraction` is the part of the time axis the series has data for.
export async function plotLines(page) {
  return page.evaluate(() => window.hooke.plots.all().map((p) => {
    const a = p.area;
    const w = Math.floor(a.width), h = Math.floor(a.height);
    const d = p.canvas.getContext('2d').getImageData(Math.round(a.left), Math.round(a.top), w, h).data;
    const views = p.views();
    const rgb = views.map((v) => [1, 3, 5].map((o) => parseInt(v.color.slice(o, o + 2), 16)));
    const cols = views.map(() => new Uint8Array(w));
    for (let y = 0; y < h; y++) {
      for (let x = 0; x < w; x++) {
        const i = 4 * (y * w + x);
        if (d[i + 3] < 96) continue;
        rgb.forEach((c, k) => { if (Math.abs(d[i] - c[0]) + Math.abs(d[i + 1] - c[1]) + Math.abs(d[i + 2] - c[2]) <= 36) cols[k][x] = 1; });
      }
    }
    const t = p.spec.table.cols[0];
    const tSpan = t.length > 1 ? t[t.length - 1] - t[0] : 0;
    return {
      title: p.spec.title, width: w, readout: p.readoutText,
      series: views.map((v, k) => {
        const c = p.spec.table.cols[k + 1];
        let first = -1, last = -1;
        // the part of the time axis with drawable samples (a log axis draws positive ones only)
        c.forEach((x, r) => { if (Number.isFinite(x) && (!v.log || x > 0)) { if (first < 0) first = r; last = r; } });
        const spanFraction = first < 0 || tSpan <= 0 ? 0 : (t[last] - t[first]) / tSpan;
        return { ...v, columns: cols[k].reduce((s, x) => s + x, 0), spanFraction };
      }),
    };
  }));
}

/// The visible text of the readout under the plot titled `title` ('' when not shown).
export async function readout(page, title) {
  const loc = page.locator(`.plot[data-plot="${title}"] .readout`);
  if (!(await loc.count()) || !(await loc.isVisible())) return '';
  return loc.innerText();
}

/// Poll `fn(arg)` in the page every `polling` ms until it returns a truthy value; resolves to that
/// value, or fails after `timeout` ms with "timed out waiting for <what>".
export async function until(page, fn, arg, what, timeout = 15000, polling = 100) {
  try {
    return await (await page.waitForFunction(fn, arg, { timeout, polling })).jsonValue();
  } catch {
    throw new Error(`timed out waiting for ${what}`);
  }
}

/// Open `url` in a new page of `context` (as openPage: it records console and page errors, kept as
/// `page.errors`) and wait until `ready` holds in it (by default: the first scene is loaded).
export async function openReady(context, url, { ready = () => window.hooke?.client?.model, what = 'the first scene', timeout = 15000 } = {}) {
  const { page, errors } = await openPage(context, url);
  page.errors = errors;
  await until(page, ready, null, what, timeout);
  return page;
}

/// Console errors other than the api/config probe that a static server answers with 404 (the
/// page then knows it runs without a server).
export const withoutConfig404 = (errors) => errors.filter((e) => !(e.includes('Failed to load resource') && e.includes('404')));

/// The browser tests' start: the built site (HOOKE_SITE) must exist; it is served on 127.0.0.1
/// (unless `serve` is false: the test's hooke-server serves it) and Chromium is launched.
/// Resolves to { web, browser } (web null when not served).
export async function startSite({ serve = true } = {}) {
  const site = process.env.HOOKE_SITE;
  if (!existsSync(join(site, 'index.html'))) throw new Error(`no built site in ${site} (scripts/build-web.sh)`);
  const web = serve ? await serveStatic(site) : null;
  return { web, browser: await launch() };
}
