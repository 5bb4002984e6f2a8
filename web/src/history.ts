// Undo / redo of live edits. Each entry holds the edits that were sent and the edits that undo them
// (computed from the model as it was before), so undo is just another `edit` message.

export type Edit = Record<string, unknown> & { op: string };
interface Entry { redo: Edit[]; undo: Edit[] }

export class History {
  private done: Entry[] = [];
  private undone: Entry[] = [];
  constructor(private onChange: () => void) {}

  record(redo: Edit[], undo: Edit[]): void {
    this.done.push({ redo, undo });
    if (this.done.length > 200) this.done.shift();
    this.undone = [];
    this.onChange();
  }
  /// The edits to send for an undo (null when nothing to undo).
  undo(): Edit[] | null {
    const e = this.done.pop();
    if (!e) return null;
    this.undone.push(e);
    this.onChange();
    return e.undo;
  }
  redo(): Edit[] | null {
    const e = this.undone.pop();
    if (!e) return null;
    this.done.push(e);
    this.onChange();
    return e.redo;
  }
  clear(): void { this.done = []; this.undone = []; this.onChange(); }
  get canUndo(): boolean { return this.done.length > 0; }
  get canRedo(): boolean { return this.undone.length > 0; }
}
