// An episode's pose samples in the browser: fetched once from /api/episodes/{id}/trajectories,
// then asked for any time without a request. Poses are [x, y, z, qx, qy, qz, qw] (metres, map).

import { Quaternion } from "three";

/** Index of the last time <= t in a sorted array, or -1. */
function floorIndex(times, t) {
  let lo = 0;
  let hi = times.length - 1;
  if (hi < 0 || t < times[0]) return -1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

const _qa = new Quaternion();
const MOVED = 0.01; // metres: a track whose samples stay closer than this to its first one stands still

/** Whether a track's position changes by more than MOVED over its samples. */
function moves(tr) {
  for (let k = 7; k < tr.p.length; k += 7) {
    if (Math.hypot(tr.p[k] - tr.p[0], tr.p[k + 1] - tr.p[1], tr.p[k + 2] - tr.p[2]) > MOVED) return true;
  }
  return false;
}

export class Tracks {
  /** The `tracks` of a trajectories answer. */
  constructor(tracks) {
    this.tracks = new Map(tracks.map((tr) => [tr.name, tr]));
    for (const tr of tracks) tr.moves = moves(tr);
    const all = new Set();
    for (const tr of tracks) for (const t of tr.t) all.add(t);
    this.times = [...all].sort((a, b) => a - b); // every sample time of any track
  }

  /**
   * The pose of a track at t. `mode` "hold": the latest sample at or before t (as actor_pose/4);
   * "interpolate": linear in position and spherical in rotation between the samples around t.
   * Returns {pose, state, since}: state "sample" (t is a sample time), "held", "interpolated",
   * "before" (t precedes the first sample: the first pose is given) or "after" (past the last: held);
   * `since` the seconds since the sample the pose comes from.
   */
  poseAt(name, t, mode = "hold") {
    const tr = this.tracks.get(name);
    if (!tr || !tr.t.length) return null;
    const i = floorIndex(tr.t, t);
    const pose = (k) => tr.p.slice(7 * k, 7 * k + 7);
    if (i < 0) return { pose: pose(0), state: "before", since: t - tr.t[0] };
    const since = t - tr.t[i];
    if (since === 0) return { pose: pose(i), state: "sample", since: 0 };
    if (i === tr.t.length - 1) return { pose: pose(i), state: "after", since };
    if (mode !== "interpolate") return { pose: pose(i), state: "held", since };
    const a = pose(i);
    const b = pose(i + 1);
    const u = since / (tr.t[i + 1] - tr.t[i]);
    const out = [0, 1, 2].map((k) => a[k] + (b[k] - a[k]) * u);
    _qa.set(a[3], a[4], a[5], a[6]).slerp(new Quaternion(b[3], b[4], b[5], b[6]), u);
    out.push(_qa.x, _qa.y, _qa.z, _qa.w);
    return { pose: out, state: "interpolated", since };
  }

  /**
   * The sample time within `eps` seconds of t, else t: a range input keeps 15 significant digits,
   * so its value at a sample (5.7426533699035645 s) comes back a little before it (5.74265336990356).
   */
  snap(t, eps = 1e-9) {
    const i = floorIndex(this.times, t + eps);
    return i >= 0 && Math.abs(this.times[i] - t) <= eps ? this.times[i] : t;
  }

  /** The next sample time of any track after t (or null). */
  nextSample(t) {
    const i = floorIndex(this.times, t);
    return i + 1 < this.times.length ? this.times[i + 1] : null;
  }

  /** The latest sample time of any track before t (or null). */
  previousSample(t) {
    let i = floorIndex(this.times, t);
    if (i >= 0 && this.times[i] === t) i -= 1;
    return i >= 0 ? this.times[i] : null;
  }

  /** The track's positions between t0 and t1 (its samples), for drawing a path. */
  path(name, t0 = -Infinity, t1 = Infinity) {
    const tr = this.tracks.get(name);
    if (!tr) return [];
    const out = [];
    tr.t.forEach((t, k) => {
      if (t >= t0 && t <= t1) out.push(tr.p.slice(7 * k, 7 * k + 3));
    });
    return out;
  }
}
