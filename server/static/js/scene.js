// The 3D view of an episode, with three.js: its kitchen, its actors (meshes, boxes, hands,
// heads, robots from their URDF) at any time from the samples fetched once, and overlays
// (answers, motion-parameter candidates) drawn into it by other modules.
//
// Poses come as [x, y, z, qx, qy, qz, qw] (metres, map frame, z up); dimensions as
// [depth, width, height] in metres along the actor's own x, y and z axes.

import * as THREE from "three";
import { OrbitControls } from "three/addons/OrbitControls.js";
import { COLORS, OVERHEAD, actorGroup } from "./scene_shapes.js";
import { Tracks } from "./scene_tracks.js";

const FADED = 0.3; // opacity of an actor before its first sample

function setOpacity(group, faded) {
  group.traverse((o) => {
    if (!o.material || o.isSprite) return;
    if (o.userData.opacity === undefined) {
      o.userData.opacity = o.material.opacity;
      o.userData.transparent = o.material.transparent;
    }
    o.material.transparent = faded || o.userData.transparent;
    o.material.opacity = faded ? Math.min(FADED, o.userData.opacity) : o.userData.opacity;
  });
}

export class SceneView {
  /** A 3D view drawing into `container` (an element with a size). */
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0xf4f6f9);
    container.append(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 200);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(6, -8, 7);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener("change", () => this.requestRender());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(4, -6, 10);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(30, 30, 0xc5ccd4, 0xdde2e8);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid, new THREE.AxesHelper(0.5));
    this.world = new THREE.Group(); // the episode: backdrop and actors
    this.labels = new THREE.Group();
    this.overlays = new Map(); // name -> Group drawn by other modules (answers, parameters)
    this.scene.add(this.world, this.labels);
    this.actors = new Map(); // track name -> Group
    this.backdrop = [];
    this.arms = [];
    this.highlighted = new Set();
    this.episode = null;
    this.tracks = null;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (!w || !h) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  /** Render at the next frame, once however many changes come before it (scrubbing, playing). */
  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.render();
    });
  }

  /** Remove the episode (its actors, its backdrop, the overlays), freeing what the GPU holds for them. */
  clear() {
    const free = (root) => root.traverse((o) => {
      if (o.geometry && !o.geometry.userData.shared) o.geometry.dispose();
      for (const m of [o.material].flat().filter(Boolean)) {
        if (m.map) m.map.dispose();
        m.dispose();
      }
    });
    for (const g of [this.world, this.labels, ...this.overlays.values()]) free(g);
    this.world.clear();
    this.labels.clear();
    for (const g of this.overlays.values()) this.scene.remove(g);
    this.overlays.clear();
    this.actors.clear();
    this.backdrop = [];
    this.arms = [];
    this.episode = null;
    this.tracks = null;
    this.render();
  }

  addLabel(group, at) {
    const label = group.userData.label;
    if (!label) return;
    label.position.copy(at);
    this.labels.add(label);
  }

  /** Draw an episode from its /api/episodes/{id}/trajectories answer; the camera is fitted. */
  async load(data) {
    this.clear();
    this.episode = data.episode;
    this.data = data;
    this.tracks = new Tracks(data.tracks);
    const robot = Object.keys(data.robots || {})[0] || null;
    const backdrop = data.map ? data.map.actors : [];
    const made = await Promise.all([
      ...backdrop.map((a) => actorGroup(a, { z: a.pose[2], robots: data.robots, backdrop: true })),
      ...data.tracks.map((a) => actorGroup(a, { z: a.p[2], robots: data.robots, robot, moving: a.moves })),
    ]);
    if (this.episode !== data.episode) return; // another episode was picked meanwhile
    backdrop.forEach((a, i) => {
      const g = made[i];
      const [x, y, z, qx, qy, qz, qw] = a.pose;
      g.position.set(x, y, z);
      g.quaternion.set(qx, qy, qz, qw);
      g.userData.backdrop = true;
      this.world.add(g);
      this.backdrop.push(g);
      this.addLabel(g, new THREE.Vector3(x, y, z + (a.dimensions ? a.dimensions[2] / 2 : 0)));
    });
    data.tracks.forEach((a, i) => {
      const g = made[backdrop.length + i];
      this.world.add(g);
      this.actors.set(a.name, g);
      if (g.userData.label) this.labels.add(g.userData.label);
    });
    this.makeArms();
    this.show(data.span[0]); // where the actors start, so that the fit frames them
    this.fit();
  }

  /** Dashed lines from each robot shoulder to its gripper: the arm's joints are not logged. */
  makeArms() {
    const base = [...this.actors.values()].find((g) => g.userData.actor.kind === "robot");
    if (!base || !base.userData.shoulders) return;
    for (const g of this.actors.values()) {
      const { kind, arm } = g.userData.actor;
      const shoulder = kind === "gripper" && base.userData.shoulders[arm];
      if (!shoulder) continue;
      const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([shoulder, shoulder]),
        new THREE.LineDashedMaterial({ color: arm === "left" ? 0x3b82c4 : 0xe07b39, dashSize: 0.05, gapSize: 0.035 }));
      this.world.add(line);
      this.arms.push({ line, base, shoulder, gripper: g });
    }
  }

  /**
   * Put every actor at its pose at t ("hold": latest sample at or before t; "interpolate"). Returns
   * counts per state and the actors whose pose is older than `stale` seconds, for the caption.
   */
  show(t, mode = "hold", stale = 0.5) {
    if (!this.tracks) return null;
    const counts = { sample: 0, held: 0, interpolated: 0, before: 0, after: 0 };
    const old = [];
    const exact = [];
    for (const [name, g] of this.actors) {
      const at = this.tracks.poseAt(name, t, mode);
      if (!at) continue;
      const [x, y, z, qx, qy, qz, qw] = at.pose;
      g.position.set(x, y, z);
      g.quaternion.set(qx, qy, qz, qw);
      counts[at.state] += 1;
      const { kind, moves } = g.userData.actor;
      const watched = moves || kind !== "object";
      if (at.state === "sample" && watched) exact.push({ name, kind });
      setOpacity(g, at.state === "before");
      if (watched && (at.state === "held" || at.state === "after") && at.since > stale) {
        old.push({ name, since: at.since, kind });
      }
      const label = g.userData.label;
      if (label) label.position.set(x, y, z + (g.userData.actor.kind === "robot" ? 1.2 : 0));
    }
    for (const arm of this.arms) {
      arm.base.updateMatrixWorld();
      const from = arm.shoulder.clone().applyMatrix4(arm.base.matrixWorld);
      arm.line.geometry.setFromPoints([from, arm.gripper.position]);
      arm.line.computeLineDistances();
    }
    this.time = t;
    this.applyHighlight();
    this.requestRender();
    // people and robots first: they are what a caption is read for
    exact.sort((a, b) => (a.kind === "object") - (b.kind === "object"));
    return { counts, old, exact: exact.map((e) => e.name) };
  }

  /** Frame everything: the kitchen's furniture, the actors and the overlays (walls and ceilings aside). */
  fit() {
    const box = new THREE.Box3();
    const take = (g) => !g.userData.large && !g.userData.window && !g.userData.overhead && g.position.z < OVERHEAD + 1;
    for (const g of [...this.backdrop, ...this.actors.values()]) if (take(g)) box.expandByObject(g);
    for (const g of this.overlays.values()) if (g.visible) box.expandByObject(g);
    if (box.isEmpty()) for (const g of this.world.children) box.expandByObject(g);
    this.frame(box);
  }

  /**
   * Frame these objects (an answer, the parameters' candidates) at least `min` metres across,
   * looking along `from` (a direction towards the camera); `inset` pixels on the right stay free
   * (a panel over the view).
   */
  fitTo(objects, { min = 1.2, from, inset = 0 } = {}) {
    const box = new THREE.Box3();
    for (const o of objects) box.expandByObject(o);
    this.frame(box, { min, from, inset });
  }

  frame(box, { min = 1.5, from = [0.55, -0.75, 0.9], inset = 0 } = {}) {
    if (box.isEmpty()) return;
    const center = box.getCenter(new THREE.Vector3());
    const size = Math.max(min, box.getSize(new THREE.Vector3()).length());
    this.controls.target.copy(center);
    const { clientWidth: w, clientHeight: h } = this.container;
    if (inset > 0 && w > inset * 1.5) this.camera.setViewOffset(w, h, inset / 2, 0, w, h);
    else this.camera.clearViewOffset();
    const fov = (this.camera.fov * Math.PI) / 180;
    const fitAspect = Math.min(1, ((w - (inset > 0 && w > inset * 1.5 ? inset : 0)) / h) || 1);
    const distance = (size / 2 / Math.tan(fov / 2) / fitAspect) * 0.72;
    const dir = new THREE.Vector3(...from).normalize();
    this.camera.position.copy(center).addScaledVector(dir, distance);
    this.camera.far = Math.max(50, distance * 20);
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.render();
  }

  /** An overlay group by name (made on first use); `clearOverlay` empties it. */
  overlay(name) {
    if (!this.overlays.has(name)) {
      const g = new THREE.Group();
      g.name = name;
      this.overlays.set(name, g);
      this.scene.add(g);
    }
    return this.overlays.get(name);
  }

  clearOverlay(name) {
    const g = this.overlays.get(name);
    if (g) g.clear();
    this.render();
  }

  /** Highlight the actors with these IRIs (an event's participants, an answer's individuals). */
  highlight(iris) {
    this.highlighted = new Set(iris);
    this.applyHighlight();
    this.render();
  }

  applyHighlight() {
    for (const group of [...this.actors.values(), ...this.backdrop]) {
      const on = this.highlighted.has(group.userData.actor.iri);
      group.traverse((o) => {
        if (o.isMesh && o.material.emissive) o.material.emissive.setHex(on ? 0x8a6d00 : 0x000000);
      });
      let helper = group.userData.helper;
      if (on && !helper) {
        helper = new THREE.BoxHelper(group, COLORS.highlight);
        helper.material.depthTest = false; // visible through what stands in front
        helper.renderOrder = 5;
        group.userData.helper = helper;
        this.world.add(helper);
      }
      if (helper) {
        helper.visible = on;
        if (on) helper.update();
      }
    }
  }

  /** Names of the shown actors with these IRIs. */
  shown(iris) {
    const wanted = new Set(iris);
    return [...this.actors.values(), ...this.backdrop].filter((g) => wanted.has(g.userData.actor.iri)).map((g) => g.name);
  }

  /** The actor group of an IRI or a track name. */
  find(key) {
    return this.actors.get(key) || [...this.actors.values(), ...this.backdrop].find((g) => g.userData.actor.iri === key
      || g.name === key) || null;
  }
}
