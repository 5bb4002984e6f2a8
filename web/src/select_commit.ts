// A <select> whose choice is costly to act on (the lesson picker loads a scene): a pointer's or a
// script's choice acts at once; a keyboard's (the arrow keys, Home, End, Page Up/Down and typing
// change a closed select's value one option at a time) acts only once the keys rest for `ms`, or at
// once on Enter or when the focus leaves. So arrowing through the list to the lesson one wants does
// not load, and announce, every lesson on the way.
const KEYS = /^(Arrow(Up|Down|Left|Right)|Home|End|Page(Up|Down)|.)$/;

export function actOnSettledChoice(sel: HTMLSelectElement, act: (value: string) => void, ms = 700): void {
  let byKeys = false, timer = 0, pending = false;
  const commit = () => {
    clearTimeout(timer);
    if (!pending) return;
    pending = false;
    act(sel.value);
  };
  sel.addEventListener('keydown', (e) => {
    if (e.key === 'Enter') { commit(); return; }
    if (!e.altKey && !e.ctrlKey && !e.metaKey && KEYS.test(e.key)) byKeys = true;
  });
  sel.addEventListener('pointerdown', () => { byKeys = false; });
  sel.addEventListener('blur', commit);
  sel.addEventListener('change', () => {
    pending = true;
    if (!byKeys) { commit(); return; }
    byKeys = false;
    clearTimeout(timer);
    timer = window.setTimeout(commit, ms);
  });
}
