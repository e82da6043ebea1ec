// The 3D view's parts put into the console page: the player on the time bar, the answers drawn
// from a clicked solution row, and the motion-parameters panel. app.js calls mountScene once.

import { AnswerView } from "./scene_answers.js";
import { EpisodePlayer } from "./scene_player.js";
import { ParamsPanel } from "./params_panel.js";

/**
 * `view` is the SceneView (or null without WebGL); `ui` the console's elements, `setTime(t)` its
 * time setter, `pickEpisode(id)` its episode picker, `episode` its episode state ({info, list}).
 */
export function mountScene(view, { ui, setTime, pickEpisode, episode }) {
  const player = new EpisodePlayer(view, {
    bar: ui.time.closest(".time-bar"), slider: ui.time, scene: document.querySelector("#scene"),
    message: ui.sceneMessage, onTime: setTime,
  });
  const pick = async (id) => {
    ui.picker.value = id;
    await pickEpisode(id);
  };
  const answers = view && new AnswerView(view, player, {
    onTime: setTime,
    onEpisode: pick,
    episodes: () => episode.list || [],
    current: () => episode.info && episode.info.id,
  });
  const params = view && new ParamsPanel(view, document.querySelector("#scene"), {
    episodes: () => episode.list || [], current: () => episode.info, pick,
  });
  const scenery = {
    view, player, answers, params,
    load: (id) => player.load(id),
    show: (t) => player.show(t),
    /** A solution row was clicked: mark it and draw it. */
    selectRow(tr, row, vars) {
      for (const r of tr.parentElement.querySelectorAll("tr.selected")) r.classList.remove("selected");
      tr.classList.add("selected");
      if (answers) answers.show(row, vars);
    },
  };
  ui.picker.addEventListener("change", () => ui.picker.value || player.reset());
  window.kbScene = scenery; // for the browser tests and the developer console
  return scenery;
}
