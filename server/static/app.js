// The episodic-kb query console: editor, question library, paged results with follow-ups,
// and an episode's 3D scene and event timeline. Plain ES modules; three.js is vendored.

import { api, ApiError } from "./js/api.js";
import { History } from "./js/history.js";
import { PlotsDialog } from "./js/plots.js";
import { highlight, quoteAtom } from "./js/prolog.js";
import { SceneView } from "./js/scene.js";
import { copyResults, renderTable, showCutNotice } from "./js/results.js";
import { mountScene } from "./js/scene_mount.js";
import { isIri, localName, renderTerm } from "./js/terms.js";
import { Timeline } from "./js/timeline.js";

const $ = (sel) => document.querySelector(sel);
const ui = {
  editor: $("#editor"), highlighted: $("#editor-highlight"), run: $("#run"), next: $("#next"), stop: $("#stop"),
  limit: $("#limit"), status: $("#status"), error: $("#error"), results: $("#results"), library: $("#library"),
  history: $("#history"), picker: $("#episode-picker"), episodeInfo: $("#episode-info"), time: $("#time"),
  timeLabel: $("#time-label"), sceneMessage: $("#scene-message"), selection: $("#selection"),
  followups: $("#followups"), health: $("#health"), limitNote: $("#limit-note"), notice: $("#notice"),
};

const history = new History();
// The open query: its id while more solutions remain, its variables, rows and labels; while a page
// is awaited, `busy` and the AbortController that stops waiting; `seq` numbers the requests so
// that the answer of a stopped one is dropped; `cut` counts the values cut to a marker.
const query = { id: null, vars: [], rows: [], labels: {}, more: false, busy: false, seq: 0, controller: null, cut: 0 };
const MAX_LIMIT = 1000; // solutions a page, the service's maximum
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
    setEditor(history.step(ev.key === "ArrowUp" ? 1 : -1, ui.editor.value));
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
      const notes = [q.note, q.needs && `needs ${q.needs}`].filter(Boolean);
      if (notes.length) li.firstChild.dataset.needs = notes.join(" · ");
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

/** The page size: the limit typed, at most MAX_LIMIT (and the note beside it says so). */
function limit() {
  const n = Math.round(Number(ui.limit.value));
  const asked = Number.isFinite(n) && n >= 1 ? n : 10;
  ui.limitNote.hidden = asked <= MAX_LIMIT;
  ui.limitNote.textContent = `${asked} is more than the ${MAX_LIMIT} a page the service sends: pages of ${MAX_LIMIT}`;
  return Math.min(asked, MAX_LIMIT);
}
ui.limit.addEventListener("input", limit);

function updateControls() {
  ui.run.disabled = query.busy;
  ui.next.disabled = query.busy || !query.more;
  ui.stop.disabled = !query.busy && !query.more;
  ui.stop.title = query.busy ? "Interrupt the running query" : "Close the open query";
  const n = query.rows.length;
  const count = `${n} solution${n === 1 ? "" : "s"}`;
  ui.status.textContent = query.busy ? (n ? `${count}, running…` : "running…")
    : query.ran === undefined ? ""
    : query.stopped ? (n ? `${count}, stopped` : "stopped before the first solution")
    : n === 0 ? "no solutions (false)"
    : `${count}${query.more ? ", more available" : ""}`;
  showCutNotice(ui.notice, query.cut, ui.results);
}

function renderResults() {
  renderTable(ui.results, query.ran === undefined ? null : query,
    (tr, row, vars) => scenery && scenery.selectRow(tr, row, vars));
}

function takePage(page) {
  query.id = page.more ? page.id : null;
  query.cursor = page.more ? page.cursor : null; // lets any process of the service go on (kb serve --workers)
  query.more = page.more;
  query.vars = page.vars;
  query.rows.push(...page.solutions);
  query.cut += page.truncated ? page.truncated.values : 0;
  Object.assign(query.labels, page.labels);
}

/** Await one page from `call(signal)`; a Stop meanwhile aborts it and drops its answer. */
async function awaitPage(call, onError) {
  const seq = ++query.seq;
  const controller = new AbortController();
  Object.assign(query, { busy: true, controller });
  updateControls();
  try {
    const page = await call(controller.signal);
    if (seq === query.seq) takePage(page);
  } catch (e) {
    if (seq === query.seq) {
      showError(e);
      query.id = null;
      query.more = false;
      onError && onError();
    }
  } finally {
    if (seq === query.seq) {
      Object.assign(query, { busy: false, controller: null });
      renderResults();
      updateControls();
    }
  }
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
  Object.assign(query, { rows: [], labels: {}, vars: [], ran: goal, stopped: false, cut: 0 });
  renderResults();
  const n = limit();
  const ticket = `q${Date.now().toString(36)}.${Math.random().toString(36).slice(2, 10)}`;
  query.ticket = ticket;
  await awaitPage((signal) => api.openQuery(goal, n, signal, ticket), () => { query.ran = undefined; });
}

async function nextSolutions() {
  if (query.id === null || query.busy) return;
  const { id, cursor } = query;
  const n = limit();
  await awaitPage((signal) => api.next(id, n, signal, cursor));
}

/** Stop: tell the service to stop the query (by its id, or by its ticket before the first page
 *  came back) and abort the awaited page (the service also stops a query whose request is gone). */
function stopQuery() {
  const { id, ticket, busy } = query;
  query.seq++; // drops the answer of the aborted request
  if (id !== null) api.close(id).catch(() => {}); // it may have been closed as idle already
  else if (busy && ticket) api.cancel(ticket).catch(() => {}); // 404 when the abort was noticed first
  if (query.controller) query.controller.abort();
  Object.assign(query, { busy: false, controller: null, id: null, more: false, stopped: true });
  renderResults();
  updateControls();
}

ui.run.addEventListener("click", () => runQuery());
ui.next.addEventListener("click", nextSolutions);
ui.stop.addEventListener("click", stopQuery);
ui.results.addEventListener("copy", copyResults);
window.addEventListener("pagehide", () => {
  if (query.id !== null) fetch(`/api/query/${query.id}`, { method: "DELETE", keepalive: true });
  else if (query.busy && query.ticket) fetch(`/api/query?ticket=${query.ticket}`, { method: "DELETE", keepalive: true });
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
  if (ev.key !== "Escape") return;
  if (!ui.followups.hidden) closeFollowups();
  else if (query.busy) stopQuery();
});

// -- episodes: picker, scene, timeline ----------------------------------------------------

const fmt = (t) => `${(+t).toFixed(3)} s`;

const plural = (n, word) => `${n} ${word}${n === 1 ? "" : "s"}`;

/** The picker lists episodes and semantic maps (generation "map", environments without events) apart. */
async function loadEpisodes() {
  try {
    const all = await api.episodes();
    episode.list = all;
    const maps = all.filter((e) => e.generation === "map");
    const episodes = all.filter((e) => e.generation !== "map");
    const option = (e, label) => Object.assign(document.createElement("option"), { value: e.id, textContent: label });
    $("#picker-episodes").replaceChildren(...episodes.map((e) =>
      option(e, `${e.id} · ${e.generation} · ${e.duration.toFixed(1)} s · ${plural(e.events, "event")}`)));
    $("#picker-maps").replaceChildren(...maps.map((e) => option(e, `${e.id} · ${plural(e.tracks, "object pose")}`)));
    $("#picker-maps").hidden = !maps.length;
    ui.health.textContent = `${plural(episodes.length, "episode")}${maps.length ? ` and ${plural(maps.length, "map")}` : ""} in memory`;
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
  const isMap = episode.info.generation === "map";
  ui.episodeInfo.textContent = `${isMap ? "semantic map" : episode.info.short} · ${episode.info.tracks} tracks`;
  try {
    const [events, span] = await Promise.all([api.events(id), scenery.load(id)]);
    if (span) ui.time.max = episode.info.end = Math.max(episode.info.end, span[1]); // reach every sample
    episode.events = events;
    timeline.show(episode.events, start, episode.info.end, isMap ? "A semantic map has no events." : undefined);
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
  const plots = new PlotsDialog($("#plots"), () => (episode.info ? episode.info.id : null));
  $("#open-plots").addEventListener("click", () => plots.open());
  syncHighlight();
  renderHistory();
  updateControls();
  Promise.all([loadLibrary(), loadEpisodes()]).then(() => document.body.classList.add("ready"));
}

start();
