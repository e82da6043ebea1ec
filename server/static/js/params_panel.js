// The motion parameters in the kitchen: a panel asks GET /api/params/{parameter} (object,
// kitchen, robot, source, arm, grasp) and draws the ranked candidates in the 3D view — base
// poses as the robot's footprint with their rank, likely locations and placements as markers,
// names (arms, grasps) in the list — and, for a base location, the distribution of the source
// (1000 samples binned on a 5 cm floor grid, each cell its share of the score, as the
// specialisation figures draw it) beside the heuristics' reach ring around the object.

import * as THREE from "three";
import { api } from "./api.js";
import { labelSprite } from "./scene_shapes.js";

const CELL = 0.05; // metres: the learned source's lattice and the figures' bins
const HEAT_SAMPLES = 1000;
const SHOWN = 10; // candidates drawn
const LABELLED = 3; // of them with their rank on the floor (all are in the list)
const GRASPS = ["", "top", "front", "back", "left-side", "right-side", "handle"];
// viridis at 0, 0.25, 0.5, 0.75, 1 (matplotlib's colormap of the figures)
const VIRIDIS = [[0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551], [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];

function viridis(u) {
  const x = Math.min(1, Math.max(0, u)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(x));
  const f = x - i;
  return new THREE.Color(...VIRIDIS[i].map((c, k) => c + (VIRIDIS[i + 1][k] - c) * f));
}

const yawOf = (p) => 2 * Math.atan2(p[5], p[6]);
const poseText = (p) => p.map(String).join(",");

function el(tag, attrs = {}, text) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== undefined) node.textContent = text;
  return node;
}

function field(label, input) {
  const l = el("label", {}, label);
  l.append(input);
  return l;
}

function select(id, options, value) {
  const s = el("select", { id });
  for (const o of options) s.append(el("option", { value: o }, o || "—"));
  s.value = value;
  return s;
}

/** Score histogram of base candidates on a CELL grid: [{x, y, share}] (shares sum to 1). */
export function binScores(candidates) {
  const cells = new Map();
  let total = 0;
  for (const c of candidates) {
    const i = Math.floor(c.value[0] / CELL);
    const j = Math.floor(c.value[1] / CELL);
    const key = `${i},${j}`;
    cells.set(key, (cells.get(key) || 0) + c.score);
    total += c.score;
  }
  return [...cells.entries()].map(([key, w]) => {
    const [i, j] = key.split(",").map(Number);
    return { x: (i + 0.5) * CELL, y: (j + 0.5) * CELL, share: total > 0 ? w / total : 0 };
  });
}

export class ParamsPanel {
  /** A panel in `host` drawing into `view`; `pick(id)` shows an episode (the kitchen), `episodes()` lists them. */
  constructor(view, host, { episodes, current, pick }) {
    Object.assign(this, { view, episodes, current, pick });
    this.root = el("details", { id: "params-panel", class: "params-panel" });
    this.root.append(el("summary", {}, "Motion parameters"));
    this.form = el("form", { class: "params-form" });
    this.inputs = {
      parameter: select("params-parameter", ["object_likely_location"], "object_likely_location"),
      object: Object.assign(el("input", { id: "params-object", value: "cup", size: 8 }), {}),
      kitchen: select("params-kitchen", [""], ""),
      robot: select("params-robot", ["pr2", "boxy"], "pr2"),
      source: select("params-source", ["vr", "heuristics", "learned", "auto"], "vr"),
      arm: select("params-arm", ["", "left", "right"], ""),
      grasp: select("params-grasp", GRASPS, ""),
      objectPose: el("input", { id: "params-object-pose", placeholder: "x,y,z,qx,qy,qz,qw", size: 14 }),
    };
    this.heat = el("input", { type: "checkbox", id: "params-heatmap", checked: "" });
    const ask = el("button", { type: "submit", class: "small primary", id: "params-ask" }, "Ask");
    const i = this.inputs;
    this.form.append(field("parameter", i.parameter), field("object", i.object), field("kitchen", i.kitchen),
      field("robot", i.robot), field("source", i.source), field("arm", i.arm), field("grasp", i.grasp),
      field("object pose", i.objectPose), field("heatmap", this.heat), ask);
    this.status = el("div", { class: "params-status", id: "params-status", role: "status" });
    this.legend = el("div", { class: "params-legend", id: "params-legend", hidden: "" });
    this.list = el("ol", { class: "params-list", id: "params-list" });
    this.queryBox = el("details", { class: "params-query", open: "" });
    this.queryBox.append(el("summary", {}, "question"), this.form);
    this.root.append(this.queryBox, this.status, this.legend, this.list);
    host.append(this.root);
    this.form.addEventListener("submit", (ev) => {
      ev.preventDefault();
      this.ask().catch((e) => this.say(`${e.kind || "error"}: ${e.message}`, true));
    });
    this.root.addEventListener("toggle", () => this.root.open && this.refresh());
  }

  /** Fill the parameter and kitchen choices from the service and the episode list. */
  async refresh() {
    if (!this.listed) {
      const { parameters } = await api.parameters().catch(() => ({ parameters: [] }));
      if (parameters && parameters.length) {
        this.inputs.parameter.replaceChildren(...parameters.map((p) => el("option", { value: p }, p)));
        this.listed = true;
      }
    }
    const kitchens = this.episodes().filter((e) => e.generation === "map").map((e) => e.id);
    const keep = this.inputs.kitchen.value;
    this.inputs.kitchen.replaceChildren(...kitchens.map((k) => el("option", { value: k }, k)));
    if (kitchens.includes(keep)) this.inputs.kitchen.value = keep;
  }

  say(text, error = false) {
    this.status.textContent = text;
    this.status.classList.toggle("error-text", error);
  }

  query(parameter, extra = {}) {
    const i = this.inputs;
    const q = { object_type: i.object.value.trim(), environment: i.kitchen.value, robot: i.robot.value,
      source: i.source.value, ...extra };
    if (i.arm.value) q.arm = i.arm.value;
    if (i.grasp.value) q.grasp = i.grasp.value;
    return api.params(parameter, q);
  }

  /** The object's pose for a base location: typed in, else the rank-1 likely location (or placement). */
  async objectPose(parameter) {
    const typed = this.inputs.objectPose.value.trim();
    if (typed) return typed.split(",").map(Number);
    const from = parameter === "base_location_for_placing" ? "object_placement_location" : "object_likely_location";
    const source = ["vr", "heuristics"].includes(this.inputs.source.value) ? this.inputs.source.value : "vr";
    const { candidates } = await this.query(from, { source, samples: 1 });
    if (!candidates.length) throw Object.assign(new Error(`expected a ${from} for the object, got none`), { kind: "no answer" });
    return candidates[0].value;
  }

  /** Ask the selected parameter and draw its candidates (and the heatmap) in the kitchen. */
  async ask() {
    const parameter = this.inputs.parameter.value;
    const kitchen = this.inputs.kitchen.value;
    if (!kitchen) throw Object.assign(new Error("expected a kitchen (a semantic map in the memory), got none"), { kind: "input" });
    this.say(`asking ${parameter}…`);
    const shown = this.current();
    if (!shown || shown.id !== kitchen) await this.pick(kitchen);
    const base = parameter.startsWith("base_location");
    const extra = { samples: SHOWN };
    let object = null;
    if (base) {
      object = await this.objectPose(parameter);
      extra[parameter === "base_location_for_placing" ? "target_pose" : "object_pose"] = poseText(object);
      const yaw = yawOf(object); // "where the robot stands now" (learned models): 0.75 m in front of the object
      extra.base_pose = poseText([object[0] - 0.75 * Math.cos(yaw), object[1] - 0.75 * Math.sin(yaw), 0, 0, 0,
        Math.sin(yaw / 2), Math.cos(yaw / 2)]);
    }
    const body = await api.robot(this.inputs.robot.value);
    this.lastQuery = extra;
    const answer = await this.query(parameter, extra);
    const heat = base && this.heat.checked ? await this.query(parameter, { ...extra, samples: HEAT_SAMPLES }) : null;
    this.draw(answer, { body, object, heat });
    this.queryBox.open = false; // the kitchen needs the room now; the question opens again on a click
    this.say(`${answer.candidates.length} candidate${answer.candidates.length === 1 ? "" : "s"} of ${parameter} `
      + `(${answer.source}, ${answer.robot}) in ${kitchen}${heat ? `; heatmap of ${heat.candidates.length} samples` : ""}.`);
    return answer;
  }

  draw(answer, { body, object, heat }) {
    const group = this.view.overlay("params");
    group.clear();
    this.list.replaceChildren();
    answer.candidates.forEach((c, k) => {
      const li = el("li", { "data-rank": c.rank });
      const value = Array.isArray(c.value) ? `[${c.value.slice(0, 3).map((v) => v.toFixed(2)).join(", ")}]` : c.value;
      const evidence = typeof c.evidence === "string" ? c.evidence : JSON.stringify(c.evidence);
      li.textContent = `${value} · score ${(+c.score).toFixed(3)} · ${evidence}`;
      this.list.append(li);
      if (k >= SHOWN || !Array.isArray(c.value)) return;
      group.add(answer.parameter.startsWith("base_location") ? footprint(c, body) : locationMarker(c));
    });
    if (object) group.add(objectMarker(object));
    this.legend.hidden = !heat;
    if (heat) {
      const cells = binScores(heat.candidates);
      group.add(heatmap(cells));
      if (object) group.add(reachRing(object, body));
      const top = Math.max(0, ...cells.map((c) => c.share));
      this.legend.replaceChildren(el("span", {}, "0"), el("i", { class: "params-colorbar" }),
        el("span", {}, `${top.toFixed(3)} share of the score per ${CELL * 100} cm cell (${heat.source})`));
      this.cells = cells;
    }
    // From above, as the figures show the floor; clear of the panel.
    if (group.children.length) this.view.fitTo([group], { min: 2.0, from: [0.15, -0.35, 1], inset: this.root.offsetWidth + 16 });
    else this.view.render();
  }
}

function footprint(c, body) {
  const [len, wid] = (body && body.footprint) || [0.6, 0.6];
  const g = new THREE.Group();
  const pts = [[-len / 2, -wid / 2], [len / 2, -wid / 2], [len / 2, wid / 2], [-len / 2, wid / 2], [-len / 2, -wid / 2]]
    .map(([x, y]) => new THREE.Vector3(x, y, 0.02));
  const color = c.rank === 1 ? 0x2563a8 : 0x9aaec4;
  const faint = c.rank > LABELLED; // the lower ranks as faint outlines, so that the heatmap stays readable
  const lineMaterial = () => new THREE.LineBasicMaterial({ color, transparent: faint, opacity: faint ? 0.45 : 1 });
  g.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), lineMaterial()));
  g.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0, 0, 0.02), new THREE.Vector3(len / 2 + 0.12, 0, 0.02)]),
    lineMaterial())); // the heading
  if (c.rank === 1) {
    g.add(new THREE.Mesh(new THREE.PlaneGeometry(len, wid), new THREE.MeshBasicMaterial({ color, transparent: true, opacity: 0.1, depthWrite: false })));
    g.children[g.children.length - 1].position.z = 0.015;
  }
  g.position.set(c.value[0], c.value[1], 0);
  g.rotation.z = yawOf(c.value);
  if (!faint) {
    const label = labelSprite(`#${c.rank}`, c.rank === 1 ? "#2563a8" : "#6f8aa8", { small: true });
    label.position.set(0, 0, 0.05);
    label.center.set(0.5, c.rank === 1 ? -0.2 : c.rank === 2 ? 0.5 : 1.2); // apart when the bases lie close
    g.add(label);
  }
  g.userData.rank = c.rank;
  return g;
}

function locationMarker(c) {
  const g = new THREE.Group();
  g.add(new THREE.Mesh(new THREE.SphereGeometry(c.rank === 1 ? 0.035 : 0.025, 16, 12),
    new THREE.MeshStandardMaterial({ color: 0x2563a8, emissive: 0x2563a8, emissiveIntensity: 0.3 })));
  g.position.set(c.value[0], c.value[1], c.value[2]);
  const label = labelSprite(`#${c.rank}`, "#2563a8", { small: true });
  label.center.set(0.5, -0.4);
  g.add(label);
  g.userData.rank = c.rank;
  return g;
}

function objectMarker(p) {
  const g = new THREE.Group();
  g.add(new THREE.Mesh(new THREE.SphereGeometry(0.04, 16, 12), new THREE.MeshStandardMaterial({ color: 0xd62728 })));
  g.position.set(p[0], p[1], p[2]);
  const label = labelSprite("object", "#d62728", { small: true });
  label.center.set(0.5, -0.5);
  g.add(label);
  return g;
}

function heatmap(cells) {
  const top = Math.max(1e-12, ...cells.map((c) => c.share));
  const geometry = new THREE.PlaneGeometry(CELL * 0.98, CELL * 0.98);
  const mesh = new THREE.InstancedMesh(geometry, new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.9, depthWrite: false }), cells.length);
  const m = new THREE.Matrix4();
  cells.forEach((c, k) => {
    mesh.setMatrixAt(k, m.makeTranslation(c.x, c.y, 0.018)); // over the rank-1 fill, under the outlines
    mesh.setColorAt(k, viridis(c.share / top));
  });
  mesh.name = "heatmap";
  mesh.userData.cells = cells.length;
  return mesh;
}

function reachRing(object, body) {
  const [r0, r1] = (body && body.reach) || [0.45, 0.85];
  const g = new THREE.Group();
  for (const r of [r0, r1]) {
    const pts = [];
    for (let k = 0; k <= 96; k++) pts.push(new THREE.Vector3(r * Math.cos((k / 96) * 2 * Math.PI), r * Math.sin((k / 96) * 2 * Math.PI), 0.02));
    const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts),
      new THREE.LineDashedMaterial({ color: 0x8a3ffc, dashSize: 0.05, gapSize: 0.04 }));
    line.computeLineDistances();
    g.add(line);
  }
  g.position.set(object[0], object[1], 0);
  const label = labelSprite(`heuristic ring ${r0}–${r1} m`, "#8a3ffc", { small: true });
  label.position.set(r1 * 0.71, -r1 * 0.71, 0.05);
  g.add(label);
  g.name = "ring";
  return g;
}
