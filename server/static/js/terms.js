// Rendering of query bindings: JSON terms from the API as DOM nodes, written as Prolog writes them.
//
// Numbers and atoms/strings come as JSON scalars, lists as arrays, compounds as
// {functor, args}, unbound variables as null, cut answers as {truncated, bytes, preview}.
// Operator terms are written with their operators (`episode/1`, `0-[a, b]`, `X=1`), with
// brackets only where priorities need them. IRIs become chips showing their short label (full
// IRI in the tooltip) that open follow-ups. Floats are rounded for display; the full value is in
// the tooltip and in `data-full`, which a copy of the results uses.

const MAX_LIST = 8;

export const isIri = (v) => typeof v === "string" && /^https?:\/\//.test(v);

/** The fallback label of an IRI: its fragment or last path segment. */
export const localName = (iri) => iri.replace(/^.*[#/]/, "") || iri;

// SWI-Prolog's standard operators: [priority, type] by name and arity (2: infix, 1: prefix).
const INFIX = new Map(Object.entries({
  ":-": [1200, "xfx"], "-->": [1200, "xfx"], ";": [1100, "xfy"], "|": [1100, "xfy"], "->": [1050, "xfy"],
  "*->": [1050, "xfy"], ",": [1000, "xfy"], ":=": [990, "xfx"], "=": [700, "xfx"], "\\=": [700, "xfx"],
  "==": [700, "xfx"], "\\==": [700, "xfx"], "@<": [700, "xfx"], "@>": [700, "xfx"], "@=<": [700, "xfx"],
  "@>=": [700, "xfx"], "=..": [700, "xfx"], "is": [700, "xfx"], "=:=": [700, "xfx"], "=\\=": [700, "xfx"],
  "<": [700, "xfx"], ">": [700, "xfx"], "=<": [700, "xfx"], ">=": [700, "xfx"], "as": [700, "xfx"],
  ">:<": [700, "xfx"], ":<": [700, "xfx"], ":": [200, "xfy"], "+": [500, "yfx"], "-": [500, "yfx"],
  "/\\": [500, "yfx"], "\\/": [500, "yfx"], "xor": [500, "yfx"], "*": [400, "yfx"], "/": [400, "yfx"],
  "//": [400, "yfx"], "mod": [400, "yfx"], "rem": [400, "yfx"], "<<": [400, "yfx"], ">>": [400, "yfx"],
  "div": [400, "yfx"], "rdiv": [400, "yfx"], "divmod": [400, "yfx"], "**": [200, "xfx"], "^": [200, "xfy"],
}));
const PREFIX = new Map(Object.entries({
  ":-": [1200, "fx"], "?-": [1200, "fx"], "\\+": [900, "fy"], "-": [200, "fy"], "+": [200, "fy"], "\\": [200, "fy"],
  "dynamic": [1150, "fx"], "table": [1150, "fx"],
}));
// Operators written with spaces around them (the others are written tight, as SWI-Prolog does).
const SPACED = new Set([":-", "-->", ";", "|", "->", "*->", ":=", "is", "as", "xor", "mod", "rem", "div", "rdiv", "divmod"]);

function text(s, cls) {
  const span = document.createElement("span");
  span.textContent = s;
  if (cls) span.className = cls;
  return span;
}

/** A number for display: integers as they are, floats to at most 3 decimals (4 significant digits when tiny or huge). */
export function formatNumber(n) {
  if (typeof n !== "number") return String(n);
  if (Number.isInteger(n) || !Number.isFinite(n)) return String(n);
  const a = Math.abs(n);
  if (a >= 1e15 || a < 1e-3) return String(+n.toPrecision(4));
  return String(+n.toFixed(3));
}

function numberNode(n) {
  const shown = formatNumber(n);
  const node = text(shown, "term-number");
  if (shown !== String(n)) {
    node.title = String(n);
    node.dataset.full = String(n);
  }
  return node;
}

function atomNode(value, labels) {
  if (isIri(value)) {
    const chip = document.createElement("button");
    chip.type = "button";
    chip.className = "iri";
    chip.dataset.iri = value;
    chip.title = value;
    // Break opportunities after "_", so that a narrow table column wraps a long name there.
    for (const part of (labels[value] || localName(value)).split(/(?<=_)/)) {
      chip.append(part, document.createElement("wbr"));
    }
    chip.lastChild.remove();
    return chip;
  }
  return text(value, "term-atom");
}

/** The priority a term is written at (0 unless it is an operator term). */
function priorityOf(value) {
  if (!value || typeof value !== "object" || Array.isArray(value) || !("functor" in value)) return 0;
  const args = value.args || [];
  const op = args.length === 2 ? INFIX.get(value.functor) : args.length === 1 ? PREFIX.get(value.functor) : null;
  return op ? op[0] : 0;
}

function operatorTerm(value, labels, op) {
  const [p, type] = op;
  const args = value.args;
  const box = document.createElement("span");
  box.className = "term";
  const f = value.functor;
  if (args.length === 1) {
    const argMax = type === "fy" ? p : p - 1;
    box.append(text(f, "term-functor"));
    const arg = args[0];
    // A prefix minus or plus before a number, or an operator before a bracket, needs a space.
    const needsSpace = typeof arg === "number" || /^[a-z]/i.test(f) || priorityOf(arg) > argMax;
    if (needsSpace) box.append(" ");
    box.append(renderAt(arg, labels, argMax));
    return box;
  }
  const leftMax = type === "yfx" ? p : p - 1;
  const rightMax = type === "xfy" ? p : p - 1;
  const spaced = SPACED.has(f) || /^[a-z]/.test(f);
  const right = args[1];
  // `1- -1`: a negative number after a symbolic operator needs a space to read back.
  const rightSpace = spaced || (typeof right === "number" && right < 0) || (priorityOf(right) > 0 && right.args.length === 1);
  box.append(renderAt(args[0], labels, leftMax));
  box.append(text(f === "," ? ", " : spaced ? ` ${f} ` : f, "term-functor"));
  if (rightSpace && !spaced && f !== ",") box.append(" ");
  box.append(renderAt(right, labels, rightMax));
  return box;
}

function renderAt(value, labels, maxPriority) {
  const node = renderTerm(value, labels);
  if (priorityOf(value) <= maxPriority) return node;
  const box = document.createElement("span");
  box.className = "term";
  box.append("(", node, ")");
  return box;
}

/** A DOM node for one term; `labels` maps IRIs to short labels. */
export function renderTerm(value, labels) {
  if (value === null) return text("_", "term-var");
  if (typeof value === "number") return numberNode(value);
  if (typeof value === "boolean") return text(String(value), "term-atom");
  if (typeof value === "string") return atomNode(value, labels);
  const box = document.createElement("span");
  box.className = "term";
  if (Array.isArray(value)) {
    box.append("[");
    value.slice(0, MAX_LIST).forEach((v, i) => {
      if (i) box.append(", ");
      box.append(renderAt(v, labels, 999));
    });
    if (value.length > MAX_LIST) box.append(text(`, … ${value.length - MAX_LIST} more`, "term-more"));
    box.append("]");
    return box;
  }
  if (value.truncated) {
    box.classList.add("term-cut");
    box.append(text(value.preview, "term-atom"), text(` … cut (${value.bytes.toLocaleString()} bytes)`, "term-more"));
    return box;
  }
  if ("functor" in value) {
    const args = value.args || [];
    if (value.functor === "{}" && args.length === 1) {
      box.append("{", renderTerm(args[0], labels), "}");
      return box;
    }
    const op = args.length === 2 ? INFIX.get(value.functor) : args.length === 1 ? PREFIX.get(value.functor) : null;
    if (op) return operatorTerm(value, labels, op);
    box.append(text(value.functor, "term-functor"), "(");
    args.forEach((v, i) => {
      if (i) box.append(", ");
      box.append(renderAt(v, labels, 999));
    });
    box.append(")");
    return box;
  }
  return text(JSON.stringify(value), "term-atom");
}

/** The text of a copied part of the results: full-precision numbers, cells split by tabs, rows by newlines. */
export function copiedText(fragment) {
  for (const n of fragment.querySelectorAll("[data-full]")) n.textContent = n.dataset.full;
  const rows = fragment.querySelectorAll("tr");
  const cells = (parent) => [...parent.children].filter((c) => c.matches("td, th")).map((c) => c.textContent).join("\t");
  if (rows.length) return [...rows].map(cells).join("\n");
  return fragment.querySelector("td, th") ? cells(fragment) : fragment.textContent;
}
