// The 3D view of an episode's scene at one time, with three.js.
//
// Poses come as [x, y, z, qx, qy, qz, qw] (metres, map frame, z up); dimensions as
// [depth, width, height] in metres along the actor's own x, y and z axes.

import * as THREE from "three";
import { OrbitControls } from "three/addons/OrbitControls.js";

const LARGE = 3.0; // metres: walls and rooms are drawn as outlines only, floors as flat slabs
const OVERHEAD = 2.2; // metres above the floor: fixtures drawn see-through
const REACH = 2.5; // metres around the demonstrator that the camera frames
const COLORS = { hand: 0xf28c28, head: 0x7b4fd6, highlight: 0xffd400, object: 0x9fb3c8 };

function hashColor(key) {
  let h = 0;
  for (const c of key) h = (h * 31 + c.charCodeAt(0)) >>> 0;
  return new THREE.Color().setHSL((h % 360) / 360, 0.35, 0.62);
}

function labelSprite(text, color) {
  const canvas = document.createElement("canvas");
  const ctx = canvas.getContext("2d");
  const font = "600 28px system-ui, sans-serif";
  ctx.font = font;
  canvas.width = Math.ceil(ctx.measureText(text).width) + 24;
  canvas.height = 44;
  ctx.font = font;
  ctx.fillStyle = "rgba(255,255,255,0.92)";
  ctx.strokeStyle = color;
  ctx.lineWidth = 4;
  ctx.beginPath();
  ctx.roundRect(2, 2, canvas.width - 4, canvas.height - 4, 10);
  ctx.fill();
  ctx.stroke();
  ctx.fillStyle = "#1d2733";
  ctx.textBaseline = "middle";
  ctx.fillText(text, 12, canvas.height / 2 + 1);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  // A constant size on screen, drawn over everything.
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false, sizeAttenuation: false }));
  sprite.renderOrder = 10;
  sprite.scale.set((canvas.width / canvas.height) * 0.04, 0.04, 1);
  return sprite;
}

const hasSize = (d) => Array.isArray(d) && d.length === 3 && d.every((v) => v > 0.001);

function actorObject(actor) {
  const group = new THREE.Group();
  group.name = actor.name;
  const dims = actor.dimensions;
  const kind = actor.kind;
  if (kind === "head") {
    // A camera-like cone looking along the head's x axis.
    const cone = new THREE.Mesh(new THREE.ConeGeometry(0.09, 0.2, 4),
      new THREE.MeshStandardMaterial({ color: COLORS.head }));
    cone.rotation.z = Math.PI / 2;
    group.add(cone, new THREE.Mesh(new THREE.SphereGeometry(0.06, 16, 12),
      new THREE.MeshStandardMaterial({ color: COLORS.head })));
  } else if (kind === "hand") {
    const size = hasSize(dims) ? dims.map((d) => Math.min(d, 0.25)) : [0.1, 0.1, 0.1];
    group.add(new THREE.Mesh(new THREE.BoxGeometry(...size),
      new THREE.MeshStandardMaterial({ color: COLORS.hand, transparent: true, opacity: 0.85 })));
    group.add(new THREE.Mesh(new THREE.SphereGeometry(0.035, 16, 12), new THREE.MeshStandardMaterial({ color: COLORS.hand })));
  } else if (!hasSize(dims)) {
    group.add(new THREE.Mesh(new THREE.OctahedronGeometry(0.04), new THREE.MeshStandardMaterial({ color: 0x5b6b7c })));
  } else {
    const geometry = new THREE.BoxGeometry(...dims);
    const large = Math.max(...dims) > LARGE;
    const window_ = /window/i.test(actor.name);
    const overhead = actor.pose[2] > OVERHEAD; // ceiling lights would hide the scene from above
    const floor = large && dims[2] < 0.5;
    if (floor) {
      group.add(new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: 0xe6e1d8, roughness: 1 })));
    } else if (!large) {
      const material = new THREE.MeshStandardMaterial({
        color: window_ ? 0xbfe3ff : hashColor((actor.types && actor.types[0]) || actor.name),
        transparent: window_ || overhead, opacity: window_ ? 0.25 : overhead ? 0.2 : 1, roughness: 0.8,
      });
      group.add(new THREE.Mesh(geometry, material));
    }
    group.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
      new THREE.LineBasicMaterial({ color: large ? 0xb8c2cc : 0x46525e, transparent: true, opacity: large ? 0.6 : 0.35 })));
    group.userData.large = large;
    group.userData.window = window_;
  }
  if (kind === "hand" || kind === "head") {
    const label = labelSprite(actor.name.replace(/_[^_]*$/, ""), kind === "hand" ? "#f28c28" : "#7b4fd6");
    // Beside the hand, away from the other one; above the head.
    if (kind === "hand") label.center.set(/left/i.test(actor.name) ? 1.1 : -0.1, 0.5);
    else label.center.set(0.5, -0.5);
    group.userData.label = label; // positioned in world space, upright, in update()
  }
  group.userData.actor = actor;
  return group;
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
    this.controls.addEventListener("change", () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(4, -6, 10);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(30, 30, 0xc5ccd4, 0xdde2e8);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid, new THREE.AxesHelper(0.5));
    this.actors = new Map(); // name -> Group
    this.labels = new THREE.Group();
    this.scene.add(this.labels);
    this.highlighted = new Set();
    this.episode = null;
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

  /** Remove every actor (a new episode). */
  clear() {
    for (const group of this.actors.values()) {
      this.scene.remove(group);
      if (group.userData.helper) this.scene.remove(group.userData.helper);
    }
    this.labels.clear();
    this.actors.clear();
    this.episode = null;
    this.render();
  }

  /** Show the scene JSON of /api/episodes/{id}/scene; the camera is fitted on a new episode. */
  update(scene) {
    const fresh = this.episode !== scene.episode;
    if (fresh) this.clear();
    this.episode = scene.episode;
    for (const actor of scene.actors) {
      if (!actor.pose) continue;
      let group = this.actors.get(actor.name);
      if (!group) {
        group = actorObject(actor);
        this.actors.set(actor.name, group);
        this.scene.add(group);
        if (group.userData.label) this.labels.add(group.userData.label);
      }
      const [x, y, z, qx, qy, qz, qw] = actor.pose;
      group.position.set(x, y, z);
      group.quaternion.set(qx, qy, qz, qw);
      if (group.userData.label) group.userData.label.position.set(x, y, z);
    }
    this.applyHighlight();
    if (fresh) this.fit();
    this.render();
  }

  /** Frame the demonstrator (hands and head) and what stands within reach; else every object. */
  fit() {
    const groups = [...this.actors.values()];
    const people = groups.filter((g) => ["hand", "head"].includes(g.userData.actor.kind));
    const focus = new THREE.Vector3();
    people.forEach((g) => focus.add(g.position));
    focus.divideScalar(people.length || 1);
    const near = (g) => !people.length || Math.hypot(g.position.x - focus.x, g.position.y - focus.y) < REACH;
    const box = new THREE.Box3();
    for (const g of groups) if (!g.userData.large && !g.userData.window && g.position.z < OVERHEAD && near(g)) box.expandByObject(g);
    if (box.isEmpty()) for (const g of groups) box.expandByObject(g);
    if (box.isEmpty()) return;
    const center = box.getCenter(new THREE.Vector3());
    const size = Math.max(1.5, box.getSize(new THREE.Vector3()).length());
    this.controls.target.copy(center);
    // Look from the room's middle towards the framed part, so walls stay behind the camera.
    const room = new THREE.Box3();
    for (const g of groups) if (!g.userData.large) room.expandByObject(g);
    const away = room.getCenter(new THREE.Vector3()).sub(center).setZ(0);
    if (away.lengthSq() < 0.01) away.set(1, -1, 0);
    away.normalize().applyAxisAngle(new THREE.Vector3(0, 0, 1), Math.PI / 8);
    this.camera.position.copy(center).addScaledVector(away, size * 0.95).add(new THREE.Vector3(0, 0, size * 0.75));
    this.camera.far = size * 40;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  /** Highlight the actors with these IRIs (the participants of an event). */
  highlight(iris) {
    this.highlighted = new Set(iris);
    this.applyHighlight();
    this.render();
  }

  applyHighlight() {
    for (const group of this.actors.values()) {
      const on = this.highlighted.has(group.userData.actor.iri);
      group.traverse((o) => {
        if (o.isMesh && o.material.emissive) o.material.emissive.setHex(on ? 0x8a6d00 : 0x000000);
      });
      let helper = group.userData.helper;
      if (on && !helper) {
        helper = new THREE.BoxHelper(group, COLORS.highlight);
        helper.material.depthTest = false; // visible through what stands in front
        helper.material.linewidth = 2;
        helper.renderOrder = 5;
        group.userData.helper = helper;
        this.scene.add(helper);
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
    return [...this.actors.values()].filter((g) => wanted.has(g.userData.actor.iri)).map((g) => g.name);
  }
}
