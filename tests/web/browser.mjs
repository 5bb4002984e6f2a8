// Launch Debian's Chromium through playwright-core, exactly as DEVELOPERS.md / the brief says.
import { mkdtemp, rm } from 'node:fs/promises';
import { join } from 'node:path';
import { createRequire } from 'node:module';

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

/// Lit pixels of the 3D canvas: pixels whose colour differs clearly from the background.
export async function litPixels(page) {
  return page.evaluate(() => {
    const src = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const bg = [d[0], d[1], d[2]];
    let lit = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 60) lit++;
    return { lit, total: c.width * c.height };
  });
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
