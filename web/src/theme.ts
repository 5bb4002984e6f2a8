// The page's two themes: dark (the default on a dark system) and light, the "projector" theme
// (default where the system prefers light). The choice is <html data-theme>, saved in
// localStorage "hooke-theme" once the user toggles it; until then the system preference rules and
// is followed when it changes. Canvas colours (plots, 3D view) follow through these helpers.
export type Theme = 'dark' | 'light';
const STORE = 'hooke-theme';

export const currentTheme = (): Theme => (document.documentElement.dataset.theme === 'light' ? 'light' : 'dark');

/// Plot line colours are written for the dark theme; on the light one each has a darker partner
/// (at least 3:1 against white, and as far from the others as the dark ones are).
const LIGHT: Record<string, string> = {
  '#e6e6e6': '#3a3a3a', '#4fa3ff': '#0b62c4', '#ff7a45': '#c2410c', '#a8e05f': '#4d7c0f', '#c78bff': '#7e3fc4',
  '#ffd23f': '#8a6500', '#45d6c6': '#0f766e', '#ff4f7a': '#be123c', '#ff4fd8': '#a21caf',
};
export const themedColor = (c: string): string => (currentTheme() === 'light' ? LIGHT[c.toLowerCase()] ?? c : c);

/// Axis text and grid colours of the plots in the current theme.
export const axisColors = () => (currentTheme() === 'light'
  ? { text: '#374151', grid: '#d5dae2' } : { text: '#aab0bd', grid: '#2a3140' });

function saved(): Theme | null {
  try { const v = localStorage.getItem(STORE); return v === 'light' || v === 'dark' ? v : null; } catch { return null; }
}

const listeners: ((t: Theme) => void)[] = [];
export function onThemeChange(f: (t: Theme) => void): void { listeners.push(f); }

export function setTheme(t: Theme, save: boolean): void {
  document.documentElement.dataset.theme = t;
  if (save) { try { localStorage.setItem(STORE, t); } catch { /* private mode: not kept */ } }
  for (const f of listeners) f(t);
}

/// The theme at start: ?theme=, the saved choice, else the system's prefers-color-scheme (followed live).
export function initTheme(search = location.search): Theme {
  const q = new URLSearchParams(search).get('theme');
  const media = window.matchMedia?.('(prefers-color-scheme: light)');
  const t: Theme = q === 'light' || q === 'dark' ? q : saved() ?? (media?.matches ? 'light' : 'dark');
  document.documentElement.dataset.theme = t;
  media?.addEventListener?.('change', (e) => { if (!saved() && !(q === 'light' || q === 'dark')) setTheme(e.matches ? 'light' : 'dark', false); });
  return t;
}
