// A robot's body from its URDF (the project's sim/models/*.urdf: links with box, cylinder or
// sphere visuals, fixed, revolute and prismatic joints). The episodes log the base and the
// grippers' tool frames, not the joint states, so the view draws what those poses fix: the base
// with its torso (at the robot's working torso lift) and head, and each gripper at its tool frame.

import * as THREE from "three";

const nums = (text, n) => {
  const v = (text || "").trim().split(/\s+/).filter(Boolean).map(Number);
  return v.length === n ? v : new Array(n).fill(0);
};

function originMatrix(el) {
  const o = el && el.querySelector(":scope > origin");
  const [x, y, z] = nums(o && o.getAttribute("xyz"), 3);
  const [r, p, w] = nums(o && o.getAttribute("rpy"), 3);
  const m = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(r, p, w, "ZYX"));
  return m.setPosition(x, y, z);
}

/** The links and joints of a URDF text. */
export function parseUrdf(text) {
  const doc = new DOMParser().parseFromString(text, "application/xml");
  if (doc.querySelector("parsererror")) throw new Error("expected a URDF (XML), got text that does not parse");
  const links = new Map();
  for (const link of doc.querySelectorAll("robot > link")) {
    const visuals = [...link.querySelectorAll(":scope > visual")].map((v) => {
      const g = v.querySelector("geometry > *");
      const rgba = v.querySelector("material > color");
      return {
        origin: originMatrix(v), type: g ? g.tagName : null,
        size: g && g.getAttribute("size") ? nums(g.getAttribute("size"), 3) : null,
        radius: g ? Number(g.getAttribute("radius") || 0) : 0, length: g ? Number(g.getAttribute("length") || 0) : 0,
        color: rgba ? nums(rgba.getAttribute("rgba"), 4) : [0.6, 0.6, 0.65, 1],
      };
    });
    links.set(link.getAttribute("name"), { name: link.getAttribute("name"), visuals, children: [] });
  }
  for (const joint of doc.querySelectorAll("robot > joint")) {
    const parent = joint.querySelector("parent").getAttribute("link");
    const child = joint.querySelector("child").getAttribute("link");
    const axis = nums(joint.querySelector("axis") && joint.querySelector("axis").getAttribute("xyz"), 3);
    const j = { name: joint.getAttribute("name"), type: joint.getAttribute("type"), parent, child,
      origin: originMatrix(joint), axis: axis.some((v) => v) ? axis : [1, 0, 0] };
    if (links.has(parent)) links.get(parent).children.push(j);
  }
  return { links };
}

function jointMatrix(j, value) {
  const m = j.origin.clone();
  if (!value) return m;
  const axis = new THREE.Vector3(...j.axis).normalize();
  const motion = j.type === "prismatic"
    ? new THREE.Matrix4().makeTranslation(axis.x * value, axis.y * value, axis.z * value)
    : new THREE.Matrix4().makeRotationAxis(axis, value);
  return m.multiply(motion);
}

function visualMesh(v, material) {
  let geometry = null;
  if (v.type === "box" && v.size) geometry = new THREE.BoxGeometry(...v.size);
  else if (v.type === "cylinder") {
    geometry = new THREE.CylinderGeometry(v.radius, v.radius, v.length, 20);
    geometry.rotateX(Math.PI / 2); // URDF cylinders stand along z
  } else if (v.type === "sphere") geometry = new THREE.SphereGeometry(v.radius, 16, 12);
  if (!geometry) return null;
  const mesh = new THREE.Mesh(geometry, material(v.color));
  mesh.applyMatrix4(v.origin);
  return mesh;
}

/**
 * A group drawing the subtree of `root`, with the joints at `values` (name -> value, else 0),
 * leaving out the subtrees of the joints for which `skip(joint)` is true. `frames` collects
 * each link's matrix relative to the group.
 */
function subtree(urdf, root, { values = {}, skip = () => false, frames = new Map(), tint } = {}) {
  const group = new THREE.Group();
  const material = (rgba) => new THREE.MeshStandardMaterial({
    color: new THREE.Color(rgba[0], rgba[1], rgba[2]).lerp(new THREE.Color(tint || 0xffffff), tint ? 0.25 : 0),
    roughness: 0.7, metalness: 0.1 });
  const walk = (name, matrix) => {
    const link = urdf.links.get(name);
    if (!link) return;
    frames.set(name, matrix);
    for (const v of link.visuals) {
      const mesh = visualMesh(v, material);
      if (mesh) {
        mesh.applyMatrix4(matrix);
        group.add(mesh);
      }
    }
    for (const j of link.children) {
      if (!skip(j)) walk(j.child, matrix.clone().multiply(jointMatrix(j, values[j.name])));
    }
  };
  walk(root, new THREE.Matrix4());
  return { group, frames };
}

/** Matrix of link `to` relative to link `from` along fixed or zero joints (null if not below it). */
function chain(urdf, from, to) {
  const { frames } = subtree(urdf, from);
  return frames.get(to) || null;
}

/**
 * The robot's base group: every link but the arms (joints named *shoulder_pan*), the torso's
 * prismatic joint at `torso` metres. Its `userData.shoulders` are the arms' shoulder points
 * relative to the base.
 */
export function robotBase(urdf, torso = 0) {
  const values = {};
  for (const link of urdf.links.values()) {
    for (const j of link.children) if (j.type === "prismatic" && /torso/.test(j.name)) values[j.name] = torso;
  }
  const frames = new Map();
  const { group } = subtree(urdf, "base_link", { values, skip: (j) => /shoulder_pan/.test(j.name), frames });
  const shoulders = {};
  for (const link of urdf.links.values()) {
    for (const j of link.children) {
      const m = /^([lr])_shoulder_pan_joint$/.exec(j.name);
      if (m && frames.has(link.name)) {
        const at = frames.get(link.name).clone().multiply(j.origin);
        shoulders[m[1] === "l" ? "left" : "right"] = new THREE.Vector3().setFromMatrixPosition(at);
      }
    }
  }
  group.userData.shoulders = shoulders;
  return group;
}

/** A gripper (palm and fingers, fingers closed) placed so that the group's origin is its tool frame. */
export function robotGripper(urdf, arm) {
  const s = arm === "left" ? "l" : "r";
  const palm = `${s}_palm_link`;
  const tool = [...urdf.links.keys()].find((n) => n.startsWith(`${s}_tool`));
  const { group: parts } = subtree(urdf, palm, { tint: arm === "left" ? 0x3b82c4 : 0xe07b39 });
  const palmInTool = tool ? chain(urdf, palm, tool).clone().invert() : new THREE.Matrix4();
  parts.applyMatrix4(palmInTool);
  const group = new THREE.Group();
  group.add(parts);
  return group;
}
