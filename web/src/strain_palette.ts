// Strain colours of the springs: a diverging map, compression blue, rest neutral, tension orange,
// interpolated in OKLab (perceptually uniform steps); blue against orange stays apart under the
// red-green deficiencies (the browser test checks the separation under simulated deuteranopia).
// The dark theme's map has a light centre (like "vik"), the light theme's a dark centre (like
// "berlin"), so springs at rest stay visible on either background.
// The scale is automatic (a 1-2-5 step at or above the largest |strain| of the frame, shrinking
// only after the strains stayed below half of it for a second) or fixed by the page's control.

import { currentTheme, type Theme } from './theme';

type Rgb = [number, number, number];

/// Anchors per theme: [compression end, rest, tension end] (sRGB, 0..1).
const ANCHORS: Record<'dark' | 'light', [string, string, string]> = {
  dark: ['#3d8fef', '#d4d4d4', '#f0801e'],
  light: ['#1e5fc0', '#4a4a4a', '#b8500a'],
};

const hex = (h: string): Rgb => [1, 3, 5].map((o) => parseInt(h.slice(o, o + 2), 16) / 255) as Rgb;
const toLin = (c: number) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
const toSrgb = (c: number) => (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055);

/// sRGB (0..1) -> OKLab (Björn Ottosson's matrices).
export function oklab([r, g, b]: Rgb): Rgb {
  const R = toLin(r), G = toLin(g), B = toLin(b);
  const l = Math.cbrt(0.4122214708 * R + 0.5363325363 * G + 0.0514459929 * B);
  const m = Math.cbrt(0.2119034982 * R + 0.6806995451 * G + 0.1073969566 * B);
  const s = Math.cbrt(0.0883024619 * R + 0.2817188376 * G + 0.6299787005 * B);
  return [0.2104542553 * l + 0.793617785 * m - 0.0040720468 * s,
    1.9779984951 * l - 2.428592205 * m + 0.4505937099 * s,
    0.0259040371 * l + 0.7827717662 * m - 0.808675766 * s];
}

/// OKLab -> sRGB (0..1, clamped).
export function fromOklab([L, a, b]: Rgb): Rgb {
  const l = (L + 0.3963377774 * a + 0.2158037573 * b) ** 3;
  const m = (L - 0.1055613458 * a - 0.0638541728 * b) ** 3;
  const s = (L - 0.0894841775 * a - 1.291485548 * b) ** 3;
  const rgb = [4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s,
    -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s,
    -0.0041960863 * l - 0.7034186147 * m + 1.707614701 * s];
  return rgb.map((c) => Math.min(1, Math.max(0, toSrgb(c)))) as Rgb;
}


const LUT_N = 257; // entries from e = -1 to +1
const luts = new Map<Theme, Float32Array>();

function lut(theme: Theme): Float32Array {
  let t = luts.get(theme);
  if (t) return t;
  const [neg, mid, pos] = ANCHORS[theme].map((h) => oklab(hex(h)));
  t = new Float32Array(LUT_N * 3);
  for (let i = 0; i < LUT_N; i++) {
    const e = (2 * i) / (LUT_N - 1) - 1, end = e < 0 ? neg : pos, w = Math.abs(e);
    const c = fromOklab([0, 1, 2].map((k) => mid[k] + w * (end[k] - mid[k])) as Rgb);
    t.set(c, 3 * i);
  }
  luts.set(theme, t);
  return t;
}

/// The colour of relative strain e (strain / scale, clamped to [-1, 1]) in the theme, sRGB 0..1.
export function strainRgb(e: number, theme: Theme = currentTheme()): Rgb {
  const t = lut(theme), i = Math.round(((Math.max(-1, Math.min(1, Number.isFinite(e) ? e : 0)) + 1) / 2) * (LUT_N - 1));
  return [t[3 * i], t[3 * i + 1], t[3 * i + 2]];
}

export const cssOf = ([r, g, b]: Rgb) => `rgb(${Math.round(255 * r)}, ${Math.round(255 * g)}, ${Math.round(255 * b)})`;

/// The smallest 1-2-5 step >= x (x > 0).
export function niceCeil(x: number): number {
  const p = 10 ** Math.floor(Math.log10(x));
  for (const f of [1, 2, 5, 10]) if (f * p >= x * (1 - 1e-12)) return f * p;
  return 10 * p;
}

/// The strain scale the colours use: automatic or fixed, and the largest strain of the last frame.
export class StrainScale {
  fixed: number | null = null;  // null: automatic
  private auto = 0;             // 0: no strain seen yet since the model (re)started
  private lowSince = -1;        // when (ms) the strains fell below half of the automatic scale
  maxAbs = 0;                   // largest |strain| of the last frame
  maxIndex = -1;                // its spring (scene order)
  maxSign = 0;
  listeners: (() => void)[] = [];

  get value(): number { return this.fixed ?? (this.auto || 1e-3); }

  /// The frame's strains: update the largest strain and the automatic scale.
  observe(strains: Float32Array, now = performance.now()): void {
    let mx = 0, mi = -1;
    for (let i = 0; i < strains.length; i++) { const a = Math.abs(strains[i]); if (a > mx) { mx = a; mi = i; } }
    this.maxAbs = mx; this.maxIndex = mi; this.maxSign = mi >= 0 ? Math.sign(strains[mi]) : 0;
    if (mx > 0) {
      const want = niceCeil(Math.max(mx, 1e-12));
      if (this.auto === 0 || want > this.auto) { this.auto = want; this.lowSince = -1; }
      else if (want < this.auto / 2) {
        if (this.lowSince < 0) this.lowSince = now;
        else if (now - this.lowSince > 1000) { this.auto = want; this.lowSince = -1; }
      } else this.lowSince = -1;
    }
    for (const f of this.listeners) f();
  }

  /// A new model: start the automatic scale afresh.
  reset(): void { this.auto = 0; this.lowSince = -1; this.maxAbs = 0; this.maxIndex = -1; }
}

export const strainScale = new StrainScale();

/// Fill the springs' line colours (two vertices per spring) from their strains.
export function fillStrainColors(strains: Float32Array, out: Float32Array, springs: number): void {
  strainScale.observe(strains);
  const s = strainScale.value, theme = currentTheme();
  for (let k = 0; k < springs; k++) {
    const c = strainRgb(strains[k] / s, theme);
    out.set(c, 6 * k); out.set(c, 6 * k + 3);
  }
}
