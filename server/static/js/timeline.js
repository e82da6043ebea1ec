// The interactive timeline of an episode's events, drawn in SVG: one row per event type,
// overlapping events stacked in lanes, bars from start to end (seconds since the episode's start).

const SVG = "http://www.w3.org/2000/svg";
const LABEL_W = 150;
const AXIS_H = 22;
const ROW_PAD = 6;
const PALETTE = ["#3b82c4", "#e07b39", "#4aa564", "#b5509c", "#c9a227", "#5a6acf", "#3aa6a0", "#c0504d"];

function el(name, attrs = {}, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.append(node);
  return node;
}

/** Assign each event (sorted by start) the first lane whose last event has ended. */
function lanes(events) {
  const ends = [];
  return events.map((e) => {
    let lane = ends.findIndex((end) => end <= e.start);
    if (lane < 0) lane = ends.push(0) - 1;
    ends[lane] = e.end;
    return lane;
  });
}

function niceStep(span, target) {
  const raw = span / target;
  const mag = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
}

export class Timeline {
  /** A timeline in `container`; `onPick(event)` runs when a bar is clicked, `onSeek(t)` on the axis. */
  constructor(container, { onPick, onSeek }) {
    this.container = container;
    this.onPick = onPick;
    this.onSeek = onSeek;
    this.events = [];
    this.span = [0, 1];
    this.empty = "Pick an episode to see its events.";
    new ResizeObserver(() => this.draw()).observe(container);
  }

  /** Show these events (the JSON of /api/episodes/{id}/events) over [start, end]. */
  show(events, start, end) {
    this.span = [start, end > start ? end : start + 1];
    this.events = events.map((e) => ({ ...e, end: Number.isFinite(e.end) ? e.end : this.span[1] }));
    this.selected = null;
    this.empty = "This episode has no events.";
    this.draw();
  }

  x(t) {
    const [a, b] = this.span;
    const w = Math.max(50, this.container.clientWidth - LABEL_W - 16);
    return LABEL_W + ((t - a) / (b - a)) * w;
  }

  t(x) {
    const [a, b] = this.span;
    const w = Math.max(50, this.container.clientWidth - LABEL_W - 16);
    return Math.min(b, Math.max(a, a + ((x - LABEL_W) / w) * (b - a)));
  }

  draw() {
    this.container.replaceChildren();
    if (!this.events.length) {
      const p = document.createElement("p");
      p.className = "placeholder";
      p.textContent = this.empty;
      this.container.append(p);
      this.cursor = null;
      return;
    }
    const byType = new Map();
    for (const e of this.events) (byType.get(e.type) || byType.set(e.type, []).get(e.type)).push(e);
    const rows = [...byType.entries()].sort(([a], [b]) => a.localeCompare(b)).map(([type, evs], i) => {
      const lane = lanes(evs);
      const n = Math.max(...lane) + 1;
      const laneH = Math.max(4, Math.min(14, 160 / n));
      return { type, evs, lane, laneH, height: n * laneH + 2 * ROW_PAD, color: PALETTE[i % PALETTE.length] };
    });
    const width = this.container.clientWidth;
    const height = AXIS_H + rows.reduce((s, r) => s + r.height, 0) + 4;
    const svg = el("svg", { width, height, class: "timeline-svg" }, this.container);

    // Axis with ticks; clicking the axis or empty space seeks.
    const [a, b] = this.span;
    const step = niceStep(b - a, Math.max(2, Math.floor((width - LABEL_W) / 90)));
    el("rect", { x: LABEL_W, y: 0, width: width - LABEL_W, height, class: "timeline-bg" }, svg);
    for (let t = Math.ceil(a / step) * step; t <= b + 1e-9; t += step) {
      el("line", { x1: this.x(t), x2: this.x(t), y1: AXIS_H - 4, y2: height, class: "tick" }, svg);
      el("text", { x: this.x(t), y: AXIS_H - 8, class: "tick-label" }, svg).textContent = `${+t.toFixed(3)} s`;
    }
    svg.addEventListener("click", (ev) => {
      if (ev.target.closest(".event")) return;
      const x = ev.clientX - svg.getBoundingClientRect().left;
      if (x >= LABEL_W) this.onSeek(this.t(x));
    });

    let y = AXIS_H;
    for (const row of rows) {
      const g = el("g", { class: "timeline-row", "data-type": row.type }, svg);
      el("line", { x1: 0, x2: width, y1: y, y2: y, class: "row-sep" }, g);
      const label = el("text", { x: 8, y: y + Math.min(row.height / 2, 14) + 4, class: "row-label" }, g);
      label.textContent = `${row.type} (${row.evs.length})`;
      row.evs.forEach((e, i) => {
        const x0 = this.x(e.start);
        const bar = el("rect", {
          x: x0, y: y + ROW_PAD + row.lane[i] * row.laneH, rx: Math.min(3, row.laneH / 3),
          width: Math.max(3, this.x(e.end) - x0), height: Math.max(2, row.laneH - 1),
          fill: row.color, class: "event", "data-iri": e.iri, "data-start": e.start, "data-type": e.type,
        }, g);
        if (this.selected === e.iri) bar.classList.add("selected");
        const who = Object.entries(e.participants || {})
          .map(([role, iris]) => `${role}: ${iris.map((s) => s.replace(/^.*[#/]/, "")).join(", ")}`).join("\n");
        el("title", {}, bar).textContent = `${e.short || e.iri}\n${e.start} s → ${e.end} s\n${who}`;
        bar.addEventListener("click", () => this.pick(e));
      });
      y += row.height;
    }
    this.cursor = el("line", { y1: 0, y2: height, class: "cursor" }, svg);
    this.setTime(this.time ?? a);
  }

  /** Select an event as if its bar had been clicked. */
  pick(event) {
    this.selected = event.iri;
    for (const r of this.container.querySelectorAll(".event.selected")) r.classList.remove("selected");
    const bar = [...this.container.querySelectorAll(".event")].find((r) => r.dataset.iri === event.iri);
    if (bar) bar.classList.add("selected");
    this.onPick(event);
  }

  /** Move the time cursor. */
  setTime(t) {
    this.time = t;
    if (this.cursor) {
      this.cursor.setAttribute("x1", this.x(t));
      this.cursor.setAttribute("x2", this.x(t));
    }
  }
}
