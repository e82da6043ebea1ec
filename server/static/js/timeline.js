// The interactive timeline of an episode's events: one row per event type, drawn in SVG beside an
// HTML label column. A row with overlapping events is collapsed to one lane and expands (its label
// is a button) into lanes of stacked bars. The time axis stays above the rows while they scroll;
// the view zooms (wheel over the axis, Ctrl+wheel anywhere, the +/− buttons) and pans (drag,
// Shift+wheel). Hovering a bar shows a tooltip; clicking it picks the event, clicking elsewhere seeks.

const SVG = "http://www.w3.org/2000/svg";
const AXIS_H = 22;
const COLLAPSED_H = 16; // a collapsed row: every event in one lane
const LANE_H = 12; // a lane of an expanded row
const ROW_PAD = 4;
const MIN_SPAN = 0.01; // seconds: the deepest zoom
const PALETTE = ["#3b82c4", "#e07b39", "#4aa564", "#b5509c", "#c9a227", "#5a6acf", "#3aa6a0", "#c0504d"];

function el(name, attrs = {}, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.append(node);
  return node;
}

function html(tag, cls, parent, textContent) {
  const node = document.createElement(tag);
  if (cls) node.className = cls;
  if (textContent !== undefined) node.textContent = textContent;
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

const seconds = (t) => `${+(+t).toFixed(3)} s`;
const local = (iri) => String(iri).replace(/^.*[#/]/, "");

export class Timeline {
  /** A timeline in `container`; `onPick(event)` runs when a bar is clicked, `onSeek(t)` elsewhere on the plot. */
  constructor(container, { onPick, onSeek }) {
    this.container = container;
    this.onPick = onPick;
    this.onSeek = onSeek;
    this.events = [];
    this.span = [0, 1];
    this.view = [0, 1];
    this.expanded = new Set();
    this.empty = "Pick an episode to see its events.";
    this.tooltip = html("div", "tl-tooltip", document.body);
    this.tooltip.hidden = true;
    this.tooltip.setAttribute("role", "tooltip");
    new ResizeObserver(() => this.draw()).observe(container);
  }

  /** Show these events (the JSON of /api/episodes/{id}/events) over [start, end]; `empty` says why there are none. */
  show(events, start, end, empty = "This episode has no events.") {
    this.span = [start, end > start ? end : start + 1];
    this.view = [...this.span];
    this.events = events.map((e) => ({ ...e, end: Number.isFinite(e.end) ? e.end : this.span[1] }));
    this.selected = null;
    this.expanded.clear();
    this.empty = empty;
    this.draw();
  }

  /** The plot's width in pixels (the container minus the label column). */
  plotWidth() {
    return Math.max(50, (this.body ? this.body.clientWidth : this.container.clientWidth) - this.labelWidth() - 4);
  }

  labelWidth() {
    return Math.round(Math.min(240, Math.max(200, this.container.clientWidth * 0.3)));
  }

  x(t) {
    const [a, b] = this.view;
    return ((t - a) / (b - a)) * this.plotWidth();
  }

  t(x) {
    const [a, b] = this.view;
    return a + (x / this.plotWidth()) * (b - a);
  }

  /** Set the visible time range, kept inside the episode and at least MIN_SPAN long. */
  setView(a, b) {
    const [s0, s1] = this.span;
    const width = Math.min(s1 - s0, Math.max(MIN_SPAN, b - a));
    a = Math.min(Math.max(s0, a), s1 - width);
    this.view = [a, a + width];
    this.draw();
  }

  /** Zoom by `factor` (<1 zooms in) around time `t`. */
  zoom(factor, t = (this.view[0] + this.view[1]) / 2) {
    const [a, b] = this.view;
    this.setView(t - (t - a) * factor, t + (b - t) * factor);
  }

  rows() {
    const byType = new Map();
    for (const e of this.events) (byType.get(e.type) || byType.set(e.type, []).get(e.type)).push(e);
    return [...byType.entries()].sort(([a], [b]) => a.localeCompare(b)).map(([type, evs], i) => {
      const lane = lanes(evs);
      const n = Math.max(...lane) + 1;
      const open = n > 1 && this.expanded.has(type);
      const laneH = open ? LANE_H : COLLAPSED_H;
      return { type, evs, lane: open ? lane : lane.map(() => 0), laneH, lanes: n, open,
        height: (open ? n : 1) * laneH + 2 * ROW_PAD, color: PALETTE[i % PALETTE.length] };
    });
  }

  draw() {
    const scrollTop = this.body ? this.body.scrollTop : 0;
    this.container.replaceChildren();
    this.cursors = [];
    this.body = null;
    if (!this.events.length) {
      html("p", "placeholder", this.container, this.empty);
      return;
    }
    this.container.classList.add("tl");
    this.container.style.setProperty("--tl-label", `${this.labelWidth()}px`);
    this.drawToolbar();
    const axisRow = html("div", "tl-axis-row", this.container);
    html("div", "tl-corner", axisRow);
    this.body = html("div", "tl-body", this.container);
    const axis = el("svg", { class: "tl-axis", height: AXIS_H, width: this.plotWidth() }, axisRow);
    this.drawAxis(axis);
    for (const row of this.rows()) this.drawRow(row);
    this.body.scrollTop = scrollTop;
    this.setTime(this.time ?? this.span[0]);
  }

  drawToolbar() {
    const bar = html("div", "tl-toolbar", this.container);
    const button = (label, title, onClick) => {
      const b = html("button", "small", bar, label);
      b.type = "button";
      b.title = title;
      b.addEventListener("click", onClick);
      return b;
    };
    button("−", "Zoom out", () => this.zoom(2)).dataset.zoom = "out";
    button("+", "Zoom in", () => this.zoom(0.5)).dataset.zoom = "in";
    button("whole episode", "Show the whole episode", () => this.setView(...this.span)).dataset.zoom = "reset";
    html("span", "tl-range", bar, `${seconds(this.view[0])} – ${seconds(this.view[1])}`);
    html("span", "tl-hint", bar, "wheel on the axis or Ctrl+wheel zooms · drag pans");
  }

  drawAxis(svg) {
    const [a, b] = this.view;
    const step = niceStep(b - a, Math.max(2, Math.floor(this.plotWidth() / 80)));
    for (let t = Math.ceil(a / step) * step; t <= b + 1e-9; t += step) {
      el("line", { x1: this.x(t), x2: this.x(t), y1: AXIS_H - 5, y2: AXIS_H, class: "tick" }, svg);
      const x = this.x(t);
      const anchor = x < 24 ? "start" : x > this.plotWidth() - 24 ? "end" : "middle"; // labels at the edges stay whole
      const label = el("text", { x, y: AXIS_H - 8, class: "tick-label", "text-anchor": anchor }, svg);
      label.textContent = seconds(t);
    }
    this.ticks = { a, step };
    this.cursors.push(el("line", { y1: 0, y2: AXIS_H, class: "cursor" }, svg));
    this.interact(svg, true);
  }

  drawRow(row) {
    const div = html("div", `tl-row${row.open ? " open" : ""}`, this.body);
    div.dataset.type = row.type;
    const label = html("button", "tl-label", div);
    label.type = "button";
    label.title = `${row.type}: ${row.evs.length} events${row.lanes > 1 ? `, up to ${row.lanes} at once` : ""}`;
    label.textContent = `${row.lanes > 1 ? (row.open ? "▾ " : "▸ ") : "  "}${row.type} · ${row.evs.length}`;
    if (row.lanes > 1) {
      label.setAttribute("aria-expanded", String(row.open));
      label.addEventListener("click", () => {
        if (this.expanded.has(row.type)) this.expanded.delete(row.type);
        else this.expanded.add(row.type);
        this.draw();
      });
    } else label.disabled = true;
    const width = this.plotWidth();
    const svg = el("svg", { class: "tl-bars", width, height: row.height }, div);
    el("rect", { x: 0, y: 0, width, height: row.height, class: "timeline-bg" }, svg);
    const [a, b] = this.view;
    for (let t = Math.ceil(a / this.ticks.step) * this.ticks.step; t <= b + 1e-9; t += this.ticks.step) {
      el("line", { x1: this.x(t), x2: this.x(t), y1: 0, y2: row.height, class: "tick" }, svg);
    }
    row.evs.forEach((e, i) => {
      if (e.end < a || e.start > b) return;
      const x0 = Math.max(-2, this.x(e.start));
      const bar = el("rect", {
        x: x0, y: ROW_PAD + row.lane[i] * row.laneH, rx: 2,
        width: Math.max(3, Math.min(width + 2, this.x(e.end)) - x0), height: row.laneH - 2,
        fill: row.color, class: row.open ? "event" : "event stacked",
        "data-iri": e.iri, "data-start": e.start, "data-type": e.type,
      }, svg);
      if (this.selected === e.iri) bar.classList.add("selected");
      bar.addEventListener("mouseenter", (ev) => this.showTooltip(e, ev));
      bar.addEventListener("mousemove", (ev) => this.moveTooltip(ev));
      bar.addEventListener("mouseleave", () => { this.tooltip.hidden = true; });
      bar.event = e;
    });
    this.cursors.push(el("line", { y1: 0, y2: row.height, class: "cursor" }, svg));
    this.interact(svg, false);
  }

  showTooltip(e, ev) {
    const tip = this.tooltip;
    tip.replaceChildren();
    html("strong", "", tip, e.short || local(e.iri));
    html("div", "", tip, `${e.type} · ${seconds(e.start)} → ${seconds(e.end)} (${seconds(e.end - e.start)})`);
    for (const [role, iris] of Object.entries(e.participants || {})) {
      html("div", "tl-tip-role", tip, `${role}: ${iris.map(local).join(", ")}`);
    }
    tip.hidden = false;
    this.moveTooltip(ev);
  }

  moveTooltip(ev) {
    const tip = this.tooltip;
    const left = Math.min(ev.clientX + 12, window.innerWidth - tip.offsetWidth - 8);
    const top = ev.clientY + 16 + tip.offsetHeight < window.innerHeight ? ev.clientY + 16 : ev.clientY - tip.offsetHeight - 10;
    tip.style.left = `${Math.max(4, left)}px`;
    tip.style.top = `${Math.max(4, top)}px`;
  }

  /** Drag pans, a click picks the bar under it or seeks, the wheel zooms (on the axis or with Ctrl) or pans (Shift). */
  interact(svg, isAxis) {
    svg.addEventListener("wheel", (ev) => {
      const x = ev.clientX - svg.getBoundingClientRect().left;
      if (isAxis || ev.ctrlKey || ev.metaKey) {
        ev.preventDefault();
        this.zoom(ev.deltaY > 0 ? 1.25 : 0.8, this.t(x));
      } else if (ev.shiftKey) {
        ev.preventDefault();
        const [a, b] = this.view;
        const d = ((ev.deltaY || ev.deltaX) / this.plotWidth()) * (b - a);
        this.setView(a + d, b + d);
      }
    }, { passive: false });
    svg.addEventListener("pointerdown", (ev) => {
      if (ev.button !== 0) return;
      const x0 = ev.clientX;
      const view0 = [...this.view];
      let dragged = false;
      const move = (m) => {
        if (Math.abs(m.clientX - x0) < 4 && !dragged) return;
        dragged = true;
        this.tooltip.hidden = true;
        const d = ((x0 - m.clientX) / this.plotWidth()) * (view0[1] - view0[0]);
        this.setView(view0[0] + d, view0[1] + d);
      };
      const up = (u) => {
        window.removeEventListener("pointermove", move);
        window.removeEventListener("pointerup", up);
        if (dragged) return;
        const bar = u.target.closest && u.target.closest(".event");
        if (bar && bar.event) this.pick(bar.event);
        else this.onSeek(Math.min(this.span[1], Math.max(this.span[0], this.t(u.clientX - svg.getBoundingClientRect().left))));
      };
      window.addEventListener("pointermove", move);
      window.addEventListener("pointerup", up);
    });
  }

  /** Select an event as if its bar had been clicked. */
  pick(event) {
    this.selected = event.iri;
    for (const r of this.container.querySelectorAll(".event.selected")) r.classList.remove("selected");
    const bar = [...this.container.querySelectorAll(".event")].find((r) => r.dataset.iri === event.iri);
    if (bar) bar.classList.add("selected");
    this.onPick(event);
  }

  /** Move the time cursor (seconds since the episode's start). */
  setTime(t) {
    this.time = t;
    const x = this.x(t);
    for (const c of this.cursors || []) {
      c.setAttribute("x1", x);
      c.setAttribute("x2", x);
      c.style.display = t < this.view[0] || t > this.view[1] ? "none" : "";
    }
  }
}
