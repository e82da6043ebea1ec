// The episodic-kb query console: editor, question library, paged results with follow-ups,
// and an episode's 3D scene and event timeline. Plain ES modules; three.js is vendored.

import { api, ApiError } from "./js/api.js";
import { History } from "./js/history.js";
import { highlight, quoteAtom } from "./js/prolog.js";
import { SceneView } from "./js/scene.js";
import { mountScene } from "./js/scene_mount.js";
import { isIri, localName, renderTerm } from "./js/terms.js";
import { Timeline } from "./js/timeline.js";

const $ = (sel) => document.querySelector(sel);
const ui = {
  editor: $("#editor"), highlighted: $("#editor-highlight"), run: $("#run"), next: $("#next"), stop: $("#stop"),
  limit: $("#limit"), status: $("#status"), error: $("#error"), results: $("#results"), library: $("#library"),
  history: $("#history"), picker: $("#episode-picker"), episodeInfo: $("#episode-info"), time: $("#time"),
  timeLabel: $("#time-label"), sceneMessage: $("#scene-message"), selection: $("#selection"),
  followups: $("#followups"), health: $("#health"),
};

const history = new History();
// The open query: its id while more solutions remain, its variables, rows and labels.
const query = { id: null, vars: [], rows: [], labels: {}, more: false, busy: false };
const episode = { info: null, events: [], sceneSeq: 0, pendingT: null, loading: false };
let sceneView = null;
let timeline = null;
let scenery = null; // the 3D view's player, answers and parameters panel (js/scene_mount.js)

// -- editor -------------------------------------------------------------------------------

function syncHighlight() {
  const text = ui.editor.value;
  // A trailing newline needs content after it, or the overlay is one line short.
  ui.highlighted.innerHTML = highlight(text) + (text.endsWith("\n") || !text ? " " : "");
  ui.highlighted.scrollTop = ui.editor.scrollTop;
  ui.highlighted.scrollLeft = ui.editor.scrollLeft;
}

function setEditor(text) {
  ui.editor.value = text;
  syncHighlight();
  ui.editor.focus();
}

ui.editor.addEventListener("input", syncHighlight);
ui.editor.addEventListener("scroll", syncHighlight);
ui.editor.addEventListener("keydown", (ev) => {
  if (ev.key === "Enter" && (ev.ctrlKey || ev.metaKey)) {
    ev.preventDefault();
    runQuery();
  } else if ((ev.key === "ArrowUp" || ev.key === "ArrowDown") && (ev.ctrlKey || ev.metaKey)) {
    ev.preventDefault();
    const q = history.step(ev.key === "ArrowUp" ? 1 : -1);
    setEditor(q ?? "");
  }
});

// -- history and library ------------------------------------------------------------------

function listItem(label, title, onClick) {
  const li = document.createElement("li");
  const button = document.createElement("button");
  button.type = "button";
  button.textContent = label;
  button.title = title;
  button.addEventListener("click", onClick);
  li.append(button);
  return li;
}

function renderHistory() {
  const entries = history.entries;
  ui.history.replaceChildren(...entries.map((q) => listItem(q, q, () => setEditor(q))));
  if (!entries.length) ui.history.innerHTML = '<li class="placeholder">Queries you run appear here.</li>';
}

$("#clear-history").addEventListener("click", () => {
  history.clear();
  renderHistory();
});

async function loadLibrary() {
  try {
    const questions = await api.questions();
    ui.library.replaceChildren(...questions.map((q) => {
      const li = listItem(q.question, q.query, () => setEditor(q.query));
      li.dataset.id = q.id;
      if (q.needs) li.firstChild.dataset.needs = `needs ${q.needs}`;
      li.firstChild.addEventListener("dblclick", () => runQuery());
      return li;
    }));
  } catch (e) {
    ui.library.innerHTML = "";
    ui.library.append(errorLine(e));
  }
}

// -- queries ------------------------------------------------------------------------------

function errorLine(e) {
  const box = document.createElement("div");
  const kind = document.createElement("strong");
  kind.className = "error-kind";
  kind.textContent = e instanceof ApiError ? e.kind : "error";
  const message = document.createElement("pre");
  message.className = "error-message";
  message.textContent = e.message;
  box.append(kind, message);
  return box;
}

function showError(e) {
  ui.error.replaceChildren(errorLine(e));
  ui.error.hidden = false;
}

function clearError() {
  ui.error.hidden = true;
  ui.error.replaceChildren();
}

function limit() {
  const n = Math.round(Number(ui.limit.value));
  return Number.isFinite(n) && n >= 1 ? Math.min(n, 1000) : 10;
}

function updateControls() {
  ui.run.disabled = query.busy;
  ui.next.disabled = query.busy || !query.more;
  ui.stop.disabled = query.busy || !query.more;
  const n = query.rows.length;
  ui.status.textContent = query.busy ? "running…"
    : query.ran === undefined ? ""
    : n === 0 ? "no solutions (false)"
    : `${n} solution${n === 1 ? "" : "s"}${query.more ? ", more available" : query.stopped ? ", stopped" : ""}`;
}

function renderResults() {
  const table = ui.results;
  table.replaceChildren();
  if (query.ran === undefined) return;
  const head = table.createTHead().insertRow();
  for (const name of ["#", ...(query.vars.length ? query.vars : ["result"])]) {
    const th = document.createElement("th");
    th.textContent = name;
    head.append(th);
  }
  const body = table.createTBody();
  query.rows.forEach((row, i) => {
    const tr = body.insertRow();
    tr.insertCell().textContent = String(i + 1);
    tr.cells[0].className = "row-number";
    if (!query.vars.length) tr.insertCell().textContent = "true";
    for (const name of query.vars) tr.insertCell().append(renderTerm(row[name], query.labels));
    tr.addEventListener("click", (ev) => scenery && !ev.target.closest("button") && scenery.selectRow(tr, row, query.vars));
  });
}

function takePage(page) {
  query.id = page.more ? page.id : null;
  query.more = page.more;
  query.vars = page.vars;
  query.rows.push(...page.solutions);
  Object.assign(query.labels, page.labels);
}

async function closeOpenQuery() {
  if (query.id === null) return;
  const id = query.id;
  query.id = null;
  query.more = false;
  await api.close(id).catch(() => {}); // it may have been closed as idle already
}

async function runQuery(text = ui.editor.value) {
  const goal = text.trim().replace(/\.\s*$/, "");
  if (!goal || query.busy) return;
  await closeOpenQuery();
  clearError();
  history.add(goal);
  renderHistory();
  Object.assign(query, { rows: [], labels: {}, vars: [], ran: goal, stopped: false, busy: true });
  updateControls();
  renderResults();
  try {
    takePage(await api.openQuery(goal, limit()));
  } catch (e) {
    showError(e);
    query.ran = undefined;
  } finally {
    query.busy = false;
    renderResults();
    updateControls();
  }
}

async function nextSolutions() {
  if (query.id === null || query.busy) return;
  query.busy = true;
  updateControls();
  try {
    takePage(await api.next(query.id, limit()));
  } catch (e) {
    showError(e);
    query.id = null;
    query.more = false;
  } finally {
    query.busy = false;
    renderResults();
    updateControls();
  }
}

async function stopQuery() {
  await closeOpenQuery();
  query.stopped = true;
  updateControls();
}

ui.run.addEventListener("click", () => runQuery());
ui.next.addEventListener("click", nextSolutions);
ui.stop.addEventListener("click", stopQuery);
window.addEventListener("pagehide", () => {
  if (query.id !== null) fetch(`/api/query/${query.id}`, { method: "DELETE", keepalive: true });
});

// -- follow-up questions about an entity --------------------------------------------------

function followupsFor(iri) {
  const q = quoteAtom(iri);
  const items = [
    ["What type is it?", `type(${q}, Class)`],
    ["Which events involve it?", `property(Event, Role, ${q}), occurs(Episode, Event, Start, End)`],
    ["What did it touch, when?",
      `property(Touch, inContact, ${q}), property(Touch, inContact, Other), Other \\== ${q}, occurs(Episode, Touch, Start, End)`],
    ["How big is it?", `object_dimensions(${q}, [Depth, Width, Height])`],
  ];
  if (episode.info) {
    const t = Number(ui.time.value);
    items.push([`Where was it at t = ${+t.toFixed(3)} s in ${episode.info.id}?`,
      `actor_pose(${quoteAtom(episode.info.id)}, ${q}, ${t}, Pose)`]);
  }
  return items;
}

function openFollowups(chip) {
  const iri = chip.dataset.iri;
  const menu = ui.followups;
  const title = document.createElement("div");
  title.className = "followups-title";
  title.textContent = iri;
  menu.replaceChildren(title, ...followupsFor(iri).map(([label, goal]) => {
    const b = document.createElement("button");
    b.type = "button";
    b.setAttribute("role", "menuitem");
    b.textContent = label;
    b.title = goal;
    b.addEventListener("click", () => {
      closeFollowups();
      setEditor(goal);
      runQuery(goal);
    });
    return b;
  }));
  if (sceneView && sceneView.shown([iri]).length) {
    const b = document.createElement("button");
    b.type = "button";
    b.textContent = "Highlight it in the 3D view";
    b.addEventListener("click", () => {
      closeFollowups();
      sceneView.highlight([iri]);
    });
    menu.append(b);
  }
  menu.hidden = false;
  const r = chip.getBoundingClientRect();
  const left = Math.min(r.left, window.innerWidth - menu.offsetWidth - 8);
  const below = r.bottom + 4 + menu.offsetHeight < window.innerHeight;
  menu.style.left = `${Math.max(8, left)}px`;
  menu.style.top = `${below ? r.bottom + 4 : Math.max(8, r.top - menu.offsetHeight - 4)}px`;
  menu.querySelector("button").focus();
}

function closeFollowups() {
  ui.followups.hidden = true;
}

document.addEventListener("click", (ev) => {
  const chip = ev.target.closest("button.iri");
  if (chip) openFollowups(chip);
  else if (!ev.target.closest("#followups")) closeFollowups();
});
document.addEventListener("keydown", (ev) => {
  if (ev.key === "Escape") closeFollowups();
});

// -- episodes: picker, scene, timeline ----------------------------------------------------

const fmt = (t) => `${(+t).toFixed(3)} s`;

async function loadEpisodes() {
  try {
    const episodes = await api.episodes();
    episode.list = episodes;
    for (const e of episodes) {
      const option = document.createElement("option");
      option.value = e.id;
      option.textContent = `${e.id} · ${e.generation} · ${e.duration.toFixed(1)} s · ${e.events} events`;
      ui.picker.append(option);
    }
    ui.health.textContent = `${episodes.length} episode${episodes.length === 1 ? "" : "s"} in memory`;
  } catch (e) {
    ui.health.textContent = `episodes unavailable: ${e.message}`;
  }
}

async function pickEpisode(id) {
  episode.info = (episode.list || []).find((e) => e.id === id) || null;
  ui.selection.replaceChildren();
  if (!episode.info) {
    sceneView && sceneView.clear();
    timeline.show([], 0, 1);
    ui.time.disabled = true;
    ui.episodeInfo.textContent = "";
    ui.sceneMessage.textContent = "Pick an episode to see its scene.";
    ui.sceneMessage.hidden = false;
    return;
  }
  const { start } = episode.info;
  ui.time.min = start;
  ui.time.max = episode.info.end;
  ui.time.value = start;
  ui.time.disabled = false;
  ui.episodeInfo.textContent = `${episode.info.short} · ${episode.info.tracks} tracks`;
  try {
    const [events, span] = await Promise.all([api.events(id), scenery.load(id)]);
    if (span) ui.time.max = episode.info.end = Math.max(episode.info.end, span[1]); // reach every sample
    episode.events = events;
    timeline.show(episode.events, start, episode.info.end);
  } catch (e) {
    showError(e);
  }
  setTime(start);
}

/** Move the episode's time (seconds since its start): slider, label, timeline cursor, scene. */
function setTime(t) {
  ui.time.value = t;
  ui.timeLabel.textContent = `t = ${fmt(t)} / ${fmt(episode.info ? episode.info.end : 0)}`;
  timeline.setTime(t);
  loadScene(t);
}

function loadScene(t) {
  if (episode.info) scenery.show(t); // drawn from the trajectories fetched once, no request
}

function showSelection(ev) {
  const parts = [];
  const head = document.createElement("span");
  head.className = "selection-head";
  head.textContent = `${ev.type} ${fmt(ev.start)} → ${fmt(ev.end)}`;
  parts.push(head);
  const shown = new Set(sceneView ? sceneView.shown(Object.values(ev.participants || {}).flat()) : []);
  for (const [role, iris] of Object.entries(ev.participants || {})) {
    const group = document.createElement("span");
    group.className = "selection-role";
    group.append(`${role}: `);
    for (const iri of iris) {
      const chip = renderTerm(iri, {});
      if (shown.has(localName(iri))) chip.classList.add("in-scene");
      group.append(chip, " ");
    }
    parts.push(group);
  }
  const event = renderTerm(ev.iri, { [ev.iri]: ev.short });
  parts.splice(1, 0, event);
  ui.selection.replaceChildren(...parts);
}

function pickEvent(ev) {
  const participants = Object.values(ev.participants || {}).flat().filter(isIri);
  sceneView && sceneView.highlight(participants);
  setTime(ev.start);
  showSelection(ev);
}

ui.picker.addEventListener("change", () => pickEpisode(ui.picker.value));
ui.time.addEventListener("input", () => setTime(Number(ui.time.value)));
$("#scene-fit").addEventListener("click", () => {
  if (sceneView) {
    sceneView.fit();
    sceneView.render();
  }
});

// -- start --------------------------------------------------------------------------------

function start() {
  try {
    sceneView = new SceneView($("#scene"));
  } catch (e) {
    ui.sceneMessage.textContent = `The 3D view is unavailable: ${e.message}`;
  }
  scenery = mountScene(sceneView, { ui, setTime, pickEpisode, episode });
  timeline = new Timeline($("#timeline"), { onPick: pickEvent, onSeek: (t) => episode.info && setTime(t) });
  timeline.draw();
  syncHighlight();
  renderHistory();
  updateControls();
  Promise.all([loadLibrary(), loadEpisodes()]).then(() => document.body.classList.add("ready"));
}

start();
