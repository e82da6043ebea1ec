// The solutions table: one row per solution, one column per variable; the notice of cut values;
// copies of the table with numbers at full precision.

import { copiedText, renderTerm } from "./terms.js";

/** Fill `table` with the rows of `query` ({vars, rows, labels}), or empty it for null; a click on a
 * row (not on a button in it) calls `onRow(tr, row, vars)`. */
export function renderTable(table, query, onRow = null) {
  table.replaceChildren();
  if (!query) return;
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
    if (onRow) tr.addEventListener("click", (ev) => !ev.target.closest("button") && onRow(tr, row, query.vars));
  });
}

/** Say in `notice` (above the table, in view) that `count` values were cut, with a link to the first. */
export function showCutNotice(notice, count, table) {
  notice.hidden = !count;
  if (!count) return;
  notice.replaceChildren(`${count} value${count === 1 ? " was" : "s were"} longer than the service sends `
    + "(KB_QUERY_MAX_ANSWER_BYTES) and cut to a preview marked “… cut”. ");
  const show = document.createElement("button");
  show.type = "button";
  show.className = "link";
  show.textContent = "show the first";
  show.addEventListener("click", () => {
    const cell = table.querySelector(".term-cut");
    if (cell) cell.scrollIntoView({ block: "center", inline: "nearest" });
  });
  notice.append(show);
}

/** The copy handler of the table: the selection as tab-separated text with full-precision numbers. */
export function copyResults(ev) {
  const selection = document.getSelection();
  if (!selection.rangeCount) return;
  const box = document.createElement("div");
  box.append(selection.getRangeAt(0).cloneContents());
  ev.clipboardData.setData("text/plain", copiedText(box));
  ev.preventDefault();
}
