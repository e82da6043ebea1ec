// Playing an episode in the 3D view: its trajectories are fetched once, then every time
// (slider, play, step to the next sample) is drawn in the browser without a request. The
// caption says how the poses between samples are shown: held (the latest sample at or before
// t, as actor_pose/4 answers) or interpolated, and which actors have not moved for a while.

import { api } from "./api.js";

const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4];
const fmt = (t) => `${(+t).toFixed(3)} s`;

function el(tag, attrs = {}, text) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== undefined) node.textContent = text;
  return node;
}

export class EpisodePlayer {
  /**
   * Controls in `bar` (the time bar: its range input is `slider`), a caption in `scene`,
   * scene messages in `message`; `onTime(t)` moves the console's time (slider, label, timeline).
   */
  constructor(view, { bar, slider, scene, message, onTime }) {
    Object.assign(this, { view, slider, message, onTime });
    this.mode = "hold";
    this.speed = 1;
    this.data = null;
    this.playing = false;
    this.prev = el("button", { type: "button", class: "small", id: "scene-prev", title: "The previous sample of any actor" }, "|◀");
    this.play = el("button", { type: "button", class: "small", id: "scene-play", title: "Play or pause" }, "▶");
    this.next = el("button", { type: "button", class: "small", id: "scene-next", title: "The next sample of any actor" }, "▶|");
    this.speedPicker = el("select", { id: "scene-speed", title: "Playback speed", "aria-label": "Playback speed" });
    for (const s of SPEEDS) this.speedPicker.append(el("option", { value: s }, `${s}×`));
    this.speedPicker.value = "1";
    this.modePicker = el("select", { id: "scene-mode", title: "Poses between samples", "aria-label": "Poses between samples" });
    this.modePicker.append(el("option", { value: "hold" }, "hold"), el("option", { value: "interpolate" }, "interpolate"));
    this.controls = el("span", { class: "scene-controls" });
    this.controls.append(this.prev, this.play, this.next, this.speedPicker, this.modePicker);
    bar.prepend(this.controls);
    this.marks = el("div", { class: "time-marks", id: "time-marks" });
    slider.before(this.marks);
    this.caption = el("div", { id: "scene-caption", class: "scene-caption" });
    scene.append(this.caption);
    this.prev.addEventListener("click", () => this.step(-1));
    this.next.addEventListener("click", () => this.step(1));
    this.play.addEventListener("click", () => (this.playing ? this.pause() : this.start()));
    this.speedPicker.addEventListener("change", () => (this.speed = Number(this.speedPicker.value)));
    this.modePicker.addEventListener("change", () => {
      this.mode = this.modePicker.value;
      this.show(this.t ?? 0);
    });
    this.setEnabled(false);
  }

  setEnabled(on) {
    for (const c of [this.prev, this.play, this.next, this.speedPicker, this.modePicker]) c.disabled = !on;
  }

  /** No episode: controls off, no caption, no marks. */
  reset() {
    this.pause();
    this.data = null;
    this.setMarks([]);
    this.caption.textContent = "";
    this.setEnabled(false);
  }

  /** Fetch and draw an episode; returns its time span [first, last] (to every sample) or null. */
  async load(id) {
    this.reset();
    if (!this.view) {
      this.message.textContent = "The 3D view needs WebGL, which this browser does not offer.";
      this.message.hidden = false;
      return null;
    }
    this.view.clear();
    this.message.textContent = `Loading the poses of ${id}…`;
    this.message.hidden = false;
    const data = await api.trajectories(id);
    if (!data.tracks.length && !data.map) {
      this.message.textContent = `No poses were logged for ${id} (no RawData), so there is no scene to show.`;
      return null;
    }
    await this.view.load(data);
    this.data = data;
    this.legend(Object.keys(data.robots || {}).length > 0);
    this.message.hidden = true;
    this.setEnabled(data.tracks.length > 0);
    return data.span;
  }

  /** The legend's robot entries, shown for an episode with a robot. */
  legend(robot) {
    const list = document.querySelector("#scene .legend");
    if (!list) return;
    for (const li of list.querySelectorAll(".scene-legend")) li.remove();
    const entries = [["answer", "answer"]];
    if (robot) entries.unshift(["robot", "robot"], ["gripper", "grippers"]);
    for (const [kind, text] of entries) {
      const li = el("li", { class: "scene-legend" });
      li.append(el("i", { class: `swatch ${kind}` }), text);
      list.append(li);
    }
  }

  /** Draw time t (seconds since the episode's start) and say how its poses are shown. */
  show(t) {
    if (!this.data || !this.view) return;
    t = this.view.tracks.snap(t);
    this.t = t;
    const shown = this.view.show(t, this.mode);
    if (shown) this.caption.replaceChildren(...this.describe(t, shown));
  }

  describe(t, { counts, old, exact }) {
    const parts = [];
    const mode = this.mode === "hold"
      ? "held: each actor at its latest sample at or before t (as actor_pose/4)"
      : "interpolated: linear (position) and spherical (rotation) between the samples around t";
    parts.push(el("b", {}, this.mode === "hold" ? "Poses held" : "Poses interpolated"), ` — ${mode.split(": ")[1]}.`);
    const short = (n) => n.replace(/_[^_]*$/, "");
    if (exact.length) {
      parts.push(el("br"), `Sampled at ${fmt(t)}: ${exact.slice(0, 4).map(short).join(", ")}`
        + `${exact.length > 4 ? ` and ${exact.length - 4} more` : ""}.`);
    }
    if (counts.before) {
      parts.push(el("br"), `${counts.before} actor${counts.before === 1 ? " is" : "s are"} before the first sample `
        + `(${+this.data.first_sample.toPrecision(4)} s): drawn faded at it.`);
    }
    if (Object.keys(this.data.robots || {}).length) {
      parts.push(el("br"), "Robot: its URDF at the logged base and tool frames; arm joints not logged (dashed).");
    }
    if (old.length) {
      const names = old.sort((a, b) => (a.kind === "object") - (b.kind === "object") || b.since - a.since).slice(0, 3)
        .map((o) => `${short(o.name)} ${o.since.toFixed(2)} s ago`).join(", ");
      parts.push(el("br"), `Not sampled for a while (${this.mode === "hold" ? "held" : "past its last sample"}): ${names}`
        + `${old.length > 3 ? ` and ${old.length - 3} more` : ""}.`);
    }
    return parts;
  }

  /** Jump to the previous (-1) or next (+1) sample time of any actor. */
  step(dir) {
    if (!this.data) return;
    const t = this.t ?? Number(this.slider.value);
    const to = dir > 0 ? this.view.tracks.nextSample(t) : this.view.tracks.previousSample(t);
    if (to !== null) this.onTime(to);
  }

  start() {
    if (!this.data) return;
    const [a, b] = this.data.span;
    if ((this.t ?? a) >= b) this.onTime(a);
    this.playing = true;
    this.play.textContent = "❚❚";
    let last = performance.now();
    const tick = (now) => {
      if (!this.playing) return;
      const t = Math.min(b, (this.t ?? a) + ((now - last) / 1000) * this.speed);
      last = now;
      this.onTime(t);
      if (t >= b) this.pause();
      else this.frame = requestAnimationFrame(tick);
    };
    this.frame = requestAnimationFrame(tick);
  }

  pause() {
    this.playing = false;
    this.play.textContent = "▶";
    if (this.frame) cancelAnimationFrame(this.frame);
  }

  /** Tick marks over the slider at these times ({t, label}), e.g. an answer's time points. */
  setMarks(marks) {
    this.marks.replaceChildren();
    this.marks.style.left = `${this.slider.offsetLeft}px`;
    this.marks.style.width = `${this.slider.offsetWidth}px`;
    if (!this.data) return;
    const [a, b] = this.data.span;
    for (const m of marks) {
      const tick = el("span", { class: "time-mark", title: `${m.label} = ${fmt(m.t)}` });
      tick.style.left = `${(100 * (m.t - a)) / (b - a || 1)}%`;
      tick.dataset.t = m.t;
      tick.addEventListener("click", () => this.onTime(m.t));
      this.marks.append(tick);
    }
  }
}
