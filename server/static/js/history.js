// Query history in localStorage: newest first, without duplicates, at most MAX entries.

const KEY = "episodic-kb.history";
const MAX = 50;

export class History {
  constructor(storage = window.localStorage) {
    this.storage = storage;
    this.cursor = -1; // -1: editing a new query; 0..n-1: showing entries[cursor]
    this.draft = ""; // what was typed before stepping into the history
  }

  get entries() {
    try {
      const list = JSON.parse(this.storage.getItem(KEY) || "[]");
      return Array.isArray(list) ? list.filter((q) => typeof q === "string") : [];
    } catch {
      return [];
    }
  }

  /** Record a query that was run, moving it to the front. */
  add(query) {
    const list = [query, ...this.entries.filter((q) => q !== query)].slice(0, MAX);
    this.storage.setItem(KEY, JSON.stringify(list));
    this.cursor = -1;
  }

  clear() {
    this.storage.removeItem(KEY);
    this.cursor = -1;
  }

  /** Step through history from the editor's `current` text: +1 is older, -1 is newer.
   *  Returns the text to show: an entry, or past the newest the draft typed before stepping in. */
  step(direction, current = "") {
    const list = this.entries;
    if (this.cursor === -1) this.draft = current;
    if (!list.length) return current;
    this.cursor = Math.max(-1, Math.min(list.length - 1, this.cursor + direction));
    return this.cursor === -1 ? this.draft : list[this.cursor];
  }
}
