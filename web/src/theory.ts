// Rigid-theory reference values for the top plots, read from a lesson's expected.json
// (lessons/*/expected.json, "expected observables"). The keys are searched by name at any depth so
// the page follows the lesson files: a tilt range (theta min / max, degrees) and a mean precession
// rate [rad/s]. Missing values simply draw no reference line.
import type { TopTheory } from './plots';

type Json = unknown;

function walk(o: Json, path: string[], out: Map<string, number>): void {
  if (o && typeof o === 'object') {
    for (const [k, v] of Object.entries(o as Record<string, Json>)) walk(v, [...path, k.toLowerCase()], out);
  } else if (typeof o === 'number' && Number.isFinite(o) && path[path.length - 1] !== 'value') {
    // (an observable's "value" is what the flexible model measured, not theory)
    out.set(path.join('.'), o);
  }
}

function find(values: Map<string, number>, ...patterns: RegExp[]): number | undefined {
  for (const [k, v] of values) if (patterns.every((p) => p.test(k))) return v;
  return undefined;
}

export function theoryOf(expectedText: string): TopTheory | null {
  if (!expectedText.trim()) return null;
  let doc: Json;
  try { doc = JSON.parse(expectedText); } catch { return null; }
  const values = new Map<string, number>();
  walk(doc, [], values);
  const toDeg = (key: string | undefined, v: number | undefined) => (v === undefined ? undefined : key && /rad/.test(key) && !/deg/.test(key) ? (v * 180) / Math.PI : v);
  const keyOf = (...p: RegExp[]) => [...values.keys()].find((k) => p.every((r) => r.test(k)));
  const kMin = keyOf(/(theta|tilt)/, /min/), kMax = keyOf(/(theta|tilt)/, /max/);
  const tMin = toDeg(kMin, kMin ? values.get(kMin) : undefined);
  const tMax = toDeg(kMax, kMax ? values.get(kMax) : undefined);
  const rate = find(values, /precession/, /(rate|mean)/) ?? find(values, /precession/);
  if (tMin === undefined && tMax === undefined && rate === undefined) return null;
  return { tiltMinDeg: tMin ?? NaN, tiltMaxDeg: tMax ?? NaN, precessionRate: rate ?? NaN };
}
