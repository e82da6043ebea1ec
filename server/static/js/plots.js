// The plots dialog: the picked episode's statistics (drawn by the service on request) and the
// experiment figures committed under results/, as images from /api/plots.

import { api } from "./api.js";

function figure(title, url, caption) {
  const fig = document.createElement("figure");
  const link = document.createElement("a");
  link.href = url;
  link.target = "_blank";
  link.rel = "noopener";
  const img = document.createElement("img");
  img.src = url;
  img.alt = title;
  link.append(img);
  const cap = document.createElement("figcaption");
  cap.textContent = caption || title;
  fig.append(link, cap);
  return fig;
}

function message(text) {
  const p = document.createElement("p");
  p.className = "placeholder";
  p.textContent = text;
  return p;
}

export class PlotsDialog {
  /** The dialog element `dialog`; `episodeId()` gives the picked episode's id or null. */
  constructor(dialog, episodeId) {
    this.dialog = dialog;
    this.episodeId = episodeId;
    this.episodePane = dialog.querySelector("#plots-episode");
    this.resultsPane = dialog.querySelector("#plots-results");
    for (const tab of dialog.querySelectorAll(".tab")) tab.addEventListener("click", () => this.select(tab.dataset.tab));
    dialog.querySelector("#close-plots").addEventListener("click", () => dialog.close());
    dialog.addEventListener("click", (ev) => { if (ev.target === dialog) dialog.close(); });
  }

  async open() {
    this.dialog.showModal();
    this.select(this.episodeId() ? "episode" : "results");
    await Promise.all([this.loadEpisode(), this.loadResults()]);
  }

  select(name) {
    for (const tab of this.dialog.querySelectorAll(".tab")) tab.setAttribute("aria-selected", String(tab.dataset.tab === name));
    this.episodePane.hidden = name !== "episode";
    this.resultsPane.hidden = name !== "results";
  }

  async loadEpisode() {
    const id = this.episodeId();
    if (!id) {
      this.episodePane.replaceChildren(message("Pick an episode to see its statistics."));
      return;
    }
    try {
      const { plots } = await api.plots(id);
      this.episodePane.replaceChildren(...plots.map((p) => (p.available
        ? figure(`${id}: ${p.title}`, p.url)
        : message(`${p.title}: ${id} has no ${p.name === "events" ? "events" : "hand poses"} to plot.`))));
    } catch (e) {
      this.episodePane.replaceChildren(message(`The plots of ${id} are unavailable: ${e.message}`));
    }
  }

  async loadResults() {
    try {
      const figures = await api.results();
      this.resultsPane.replaceChildren(...(figures.length
        ? figures.map((f) => figure(f.title, f.url, `results/${f.path}`))
        : [message("No figures under results/ (they are in a source checkout of the project).")]));
    } catch (e) {
      this.resultsPane.replaceChildren(message(`The experiment figures are unavailable: ${e.message}`));
    }
  }
}
