// What each actor of an episode looks like in the 3D view: the project's meshes where the
// service names one (scaled to the actor's dimensions, as the simulator scales them), boxes
// where there is none, hands, heads, robots from their URDF, and labels.

import * as THREE from "three";
import { OBJLoader } from "three/addons/OBJLoader.js";
import { parseUrdf, robotBase, robotGripper } from "./scene_robot.js";

export const LARGE = 3.0; // metres: walls and rooms are drawn as outlines only, floors as flat slabs
export const OVERHEAD = 2.2; // metres above the floor: fixtures drawn see-through
export const COLORS = { hand: 0xf28c28, head: 0x7b4fd6, highlight: 0xffd400, object: 0x9fb3c8, robot: 0x39424e };

const meshes = new Map(); // url -> Promise<BufferGeometry | null>
const urdfs = new Map(); // url -> Promise<urdf | null>

function hashColor(key) {
  let h = 0;
  for (const c of key) h = (h * 31 + c.charCodeAt(0)) >>> 0;
  return new THREE.Color().setHSL((h % 360) / 360, 0.35, 0.62);
}

/** The mesh at `url` as one geometry (cached), or null when it cannot be loaded. */
export function loadMesh(url) {
  if (!meshes.has(url)) {
    meshes.set(url, fetch(url).then((r) => (r.ok ? r.text() : null)).then((text) => {
      if (!text) return null;
      const geometries = [];
      new OBJLoader().parse(text).traverse((o) => o.isMesh && geometries.push(o.geometry));
      const g = geometries[0] || null;
      if (g && !g.attributes.normal) g.computeVertexNormals();
      if (g) g.userData.shared = true; // one geometry for every actor with this mesh: never disposed
      return g;
    }).catch(() => null));
  }
  return meshes.get(url);
}

/** The URDF at `url`, parsed (cached), or null. */
export function loadUrdf(url) {
  if (!urdfs.has(url)) {
    urdfs.set(url, fetch(url).then((r) => (r.ok ? r.text() : null))
      .then((text) => (text ? parseUrdf(text) : null)).catch(() => null));
  }
  return urdfs.get(url);
}

/** A label that keeps its size on screen and is drawn over everything. */
export function labelSprite(text, color, { small = false } = {}) {
  const canvas = document.createElement("canvas");
  const ctx = canvas.getContext("2d");
  const font = `${small ? 500 : 600} 28px system-ui, sans-serif`;
  ctx.font = font;
  canvas.width = Math.ceil(ctx.measureText(text).width) + 24;
  canvas.height = 44;
  ctx.font = font;
  ctx.fillStyle = small ? "rgba(255,255,255,0.78)" : "rgba(255,255,255,0.92)";
  ctx.strokeStyle = color;
  ctx.lineWidth = small ? 2 : 4;
  ctx.beginPath();
  ctx.roundRect(2, 2, canvas.width - 4, canvas.height - 4, 10);
  ctx.fill();
  ctx.stroke();
  ctx.fillStyle = "#1d2733";
  ctx.textBaseline = "middle";
  ctx.fillText(text, 12, canvas.height / 2 + 1);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false, sizeAttenuation: false }));
  sprite.renderOrder = 10;
  const h = small ? 0.028 : 0.036;
  sprite.scale.set((canvas.width / canvas.height) * h, h, 1);
  sprite.userData.text = text;
  return sprite;
}

export const hasSize = (d) => Array.isArray(d) && d.length === 3 && d.every((v) => v > 0.001);
const shortName = (name) => name.replace(/_[^_]*$/, "");

function boxShape(group, actor, z) {
  const dims = actor.dimensions;
  const geometry = new THREE.BoxGeometry(...dims);
  const large = Math.max(...dims) > LARGE;
  const window_ = /window/i.test(actor.name);
  const overhead = z > OVERHEAD; // ceiling lights would hide the scene from above
  const floor = large && dims[2] < 0.5;
  if (floor) {
    group.add(new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: 0xe6e1d8, roughness: 1 })));
  } else if (!large) {
    group.add(new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
      color: window_ ? 0xbfe3ff : hashColor((actor.types && actor.types[0]) || actor.name),
      transparent: window_ || overhead, opacity: window_ ? 0.25 : overhead ? 0.2 : 1, roughness: 0.8,
    })));
  }
  group.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
    new THREE.LineBasicMaterial({ color: large ? 0xb8c2cc : 0x46525e, transparent: true, opacity: large ? 0.6 : 0.35 })));
  Object.assign(group.userData, { large, window: window_, floor, overhead });
}

async function meshShape(group, actor) {
  const geometry = await loadMesh(actor.mesh);
  if (!geometry) return false;
  const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
    color: hashColor((actor.types && actor.types[0]) || actor.name), roughness: 0.55, side: THREE.DoubleSide }));
  mesh.scale.set(...actor.dimensions);
  group.add(mesh);
  group.userData.meshed = true;
  return true;
}

function handShape(group, actor) {
  const dims = actor.dimensions;
  const size = hasSize(dims) ? dims.map((d) => Math.min(d, 0.25)) : [0.1, 0.1, 0.1];
  group.add(new THREE.Mesh(new THREE.BoxGeometry(...size),
    new THREE.MeshStandardMaterial({ color: COLORS.hand, transparent: true, opacity: 0.85 })));
  group.add(new THREE.Mesh(new THREE.SphereGeometry(0.035, 16, 12), new THREE.MeshStandardMaterial({ color: COLORS.hand })));
}

function headShape(group) {
  const cone = new THREE.Mesh(new THREE.ConeGeometry(0.09, 0.2, 4), new THREE.MeshStandardMaterial({ color: COLORS.head }));
  cone.rotation.z = Math.PI / 2; // looking along the head's x axis
  group.add(cone, new THREE.Mesh(new THREE.SphereGeometry(0.06, 16, 12), new THREE.MeshStandardMaterial({ color: COLORS.head })));
}

/**
 * A group drawing one actor (a track or a map object) at its own origin; `robots` maps a robot
 * name to its body (with its URDF's URL), `robot` is the episode's robot for its grippers.
 * `userData.label` is its label (or none), `userData.shape` says how it is drawn.
 */
export async function actorGroup(actor, { z = 0, robots = {}, robot = null, moving = false, backdrop = false } = {}) {
  const group = new THREE.Group();
  group.name = actor.name;
  group.userData.actor = actor;
  const body = actor.kind === "robot" ? robots[actor.robot] : actor.kind === "gripper" ? robots[robot] : null;
  const urdf = body && body.urdf ? await loadUrdf(body.urdf) : null;
  let label = null;
  if (actor.kind === "robot" && urdf) {
    const base = robotBase(urdf, body.torso_default || 0);
    group.add(base);
    group.userData.shoulders = base.userData.shoulders;
    group.userData.shape = "urdf";
    label = labelSprite(`${shortName(actor.name)} (${actor.robot})`, "#39424e");
    label.center.set(0.5, -1.2);
  } else if (actor.kind === "gripper" && urdf) {
    group.add(robotGripper(urdf, actor.arm));
    group.userData.shape = "urdf";
    label = labelSprite(`${actor.arm} gripper`, actor.arm === "left" ? "#3b82c4" : "#e07b39", { small: true });
    label.center.set(actor.arm === "left" ? 1.1 : -0.1, 0.5);
  } else if (actor.kind === "hand") {
    handShape(group, actor);
    group.userData.shape = "hand";
    label = labelSprite(shortName(actor.name), "#f28c28");
    label.center.set(/left/i.test(actor.name) ? 1.1 : -0.1, 0.5);
  } else if (actor.kind === "head") {
    headShape(group);
    group.userData.shape = "head";
    label = labelSprite(shortName(actor.name), "#7b4fd6");
    label.center.set(0.5, -0.5);
  } else if (hasSize(actor.dimensions)) {
    const meshed = actor.mesh && (await meshShape(group, actor));
    if (!meshed) boxShape(group, actor, z);
    group.userData.shape = meshed ? "mesh" : "box";
    if (moving || (backdrop && !group.userData.large && !group.userData.overhead && !group.userData.window)) {
      label = labelSprite(shortName(actor.name), backdrop ? "#9aa7b4" : "#5b6b7c", { small: true });
      label.center.set(0.5, backdrop ? 0.5 : -0.6);
    }
  } else {
    group.add(new THREE.Mesh(new THREE.OctahedronGeometry(0.04), new THREE.MeshStandardMaterial({ color: 0x5b6b7c })));
    group.userData.shape = "point";
  }
  if (label) group.userData.label = label;
  return group;
}
