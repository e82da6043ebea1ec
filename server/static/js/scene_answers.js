// A query's solution drawn in the 3D view: a pose is a marker, a trajectory (a list of poses
// or of Time-Pose pairs) a path, a time a tick on the time bar; the scene jumps to the
// solution's first time and highlights its individuals (with their path between its first and
// last time). An episode bound in the solution is picked first.

import * as THREE from "three";
import { labelSprite } from "./scene_shapes.js";

const COLOR = 0xd6336c; // answers: magenta, apart from the actors' colours
const PATH = 0xc99a00; // an individual's path over the solution's interval

const isNumber = (v) => typeof v === "number" && Number.isFinite(v);
const isPose = (v) => Array.isArray(v) && v.length === 7 && v.every(isNumber);
const isIri = (v) => typeof v === "string" && /^https?:\/\//.test(v);
const timedPose = (v) => v && v.functor === "-" && v.args && isNumber(v.args[0]) && isPose(v.args[1]);

/** A trajectory: a list of at least two poses or Time-Pose pairs, as {times|null, poses}. */
function trajectory(v) {
  if (!Array.isArray(v) || v.length < 2) return null;
  if (v.every(isPose)) return { times: null, poses: v };
  if (v.every(timedPose)) return { times: v.map((p) => p.args[0]), poses: v.map((p) => p.args[1]) };
  return null;
}

/** What a solution holds for drawing: poses, trajectories, times, IRIs and strings, by variable. */
export function collect(row, vars) {
  const found = { poses: [], paths: [], times: [], iris: new Set(), atoms: new Set() };
  const walk = (v, name) => {
    if (v === null || v === undefined) return;
    if (isPose(v)) found.poses.push({ name, pose: v });
    else if (trajectory(v)) found.paths.push({ name, ...trajectory(v) });
    else if (isNumber(v)) found.times.push({ name, t: v });
    else if (isIri(v)) found.iris.add(v);
    else if (typeof v === "string") found.atoms.add(v);
    else if (Array.isArray(v)) v.forEach((x) => walk(x, name));
    else if (v.functor && Array.isArray(v.args)) v.args.forEach((x) => walk(x, name));
  };
  for (const name of vars) walk(row[name], name);
  return found;
}

function marker(pose, color) {
  const g = new THREE.Group();
  g.add(new THREE.Mesh(new THREE.SphereGeometry(0.03, 16, 12), new THREE.MeshStandardMaterial({ color, emissive: color, emissiveIntensity: 0.3 })));
  const axes = new THREE.AxesHelper(0.18);
  axes.material.depthTest = false;
  axes.renderOrder = 6;
  g.add(axes);
  g.position.set(pose[0], pose[1], pose[2]);
  g.quaternion.set(pose[3], pose[4], pose[5], pose[6]);
  return g;
}

function line(points, color, dashed = false) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(...p)));
  const material = dashed ? new THREE.LineDashedMaterial({ color, dashSize: 0.04, gapSize: 0.03, depthTest: false })
    : new THREE.LineBasicMaterial({ color, depthTest: false });
  const l = new THREE.Line(geometry, material);
  l.renderOrder = 6;
  if (dashed) l.computeLineDistances();
  return l;
}

export class AnswerView {
  /** Draws into `view` (a SceneView) with `player` (an EpisodePlayer); `onTime(t)` moves the time,
   * `onEpisode(id)` picks an episode (a promise), `episodes()` lists the known ones. */
  constructor(view, player, { onTime, onEpisode, episodes, current }) {
    Object.assign(this, { view, player, onTime, onEpisode, episodes, current });
    this.shown = null;
  }

  /** Draw the solution `row` (variable -> JSON term) of a query over `vars`. */
  async show(row, vars) {
    const found = collect(row, vars);
    const list = this.episodes();
    const ep = list.find((e) => found.atoms.has(e.id) || found.iris.has(e.iri));
    if (ep && ep.id !== this.current()) await this.onEpisode(ep.id);
    if (!this.view.tracks) return found;
    const span = this.view.data.span;
    const within = (t) => t >= span[0] - 1e-6 && t <= span[1] + 1e-6;
    const group = this.view.overlay("answer");
    group.clear();
    for (const { name, pose } of found.poses) {
      group.add(marker(pose, COLOR));
      const label = labelSprite(name, "#d6336c", { small: true });
      label.position.set(pose[0], pose[1], pose[2]);
      label.center.set(-0.15, -0.3);
      group.add(label);
    }
    const marks = found.times.filter((m) => within(m.t)).map((m) => ({ t: m.t, label: m.name }));
    for (const { name, times, poses } of found.paths) {
      group.add(line(poses.map((p) => p.slice(0, 3)), COLOR));
      poses.forEach((p, i) => {
        const dot = new THREE.Mesh(new THREE.SphereGeometry(i === 0 ? 0.03 : 0.018, 12, 8),
          new THREE.MeshBasicMaterial({ color: COLOR, depthTest: false }));
        dot.renderOrder = 7;
        dot.position.set(p[0], p[1], p[2]);
        group.add(dot);
      });
      const label = labelSprite(`${name} (${poses.length} poses)`, "#d6336c", { small: true });
      label.position.set(...poses[0].slice(0, 3));
      label.center.set(-0.1, -0.3);
      group.add(label);
      if (times) times.filter(within).forEach((t, i) => marks.push({ t, label: `${name}[${i + 1}]` }));
    }
    const iris = [...found.iris];
    this.view.highlight(iris);
    const times = marks.map((m) => m.t).sort((a, b) => a - b);
    if (times.length >= 2) {
      for (const iri of iris) {
        const g = this.view.find(iri);
        if (!g || !this.view.tracks.tracks.has(g.name)) continue;
        const pts = this.view.tracks.path(g.name, times[0], times[times.length - 1]);
        if (pts.length >= 2) group.add(line(pts, PATH, true));
      }
    }
    this.player.setMarks(marks);
    this.shown = { found, marks, iris, drawn: group.children.length };
    if (times.length) this.onTime(times[0]);
    const framed = [group, ...iris.map((iri) => this.view.find(iri)).filter(Boolean)];
    // with the robot in the frame, seen from higher up so that its body does not hide the rest
    const robot = [...this.view.actors.values()].find((g) => g.userData.actor.kind === "robot");
    if (group.children.length || framed.length > 1) {
      this.view.fitTo(robot ? [...framed, robot] : framed, { min: 2.5, from: [0.45, -0.65, 1.25] });
    }
    this.view.render();
    return found;
  }

  clear() {
    this.view.clearOverlay("answer");
    this.player.setMarks([]);
    this.shown = null;
  }
}
