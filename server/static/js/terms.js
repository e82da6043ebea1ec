// Rendering of query bindings: JSON terms from the API as compact HTML-free DOM nodes.
//
// Numbers and atoms/strings come as JSON scalars, lists as arrays, compounds as
// {functor, args}, unbound variables as null, cut answers as {truncated, bytes, preview}.
// IRIs become chips showing their short label (full IRI in the tooltip) that open follow-ups.

const MAX_LIST = 8;

export const isIri = (v) => typeof v === "string" && /^https?:\/\//.test(v);

/** The fallback label of an IRI: its fragment or last path segment. */
export const localName = (iri) => iri.replace(/^.*[#/]/, "") || iri;

function text(s, cls) {
  const span = document.createElement("span");
  span.textContent = s;
  if (cls) span.className = cls;
  return span;
}

const formatNumber = (n, nested) =>
  typeof n !== "number" ? String(n) : nested && !Number.isInteger(n) ? String(+n.toFixed(3)) : String(n);

/** A DOM node for one term; `labels` maps IRIs to short labels. */
export function renderTerm(value, labels, nested = false) {
  if (value === null) return text("_", "term-var");
  if (typeof value === "number") return text(formatNumber(value, nested), "term-number");
  if (typeof value === "boolean") return text(String(value), "term-atom");
  if (isIri(value)) {
    const chip = document.createElement("button");
    chip.type = "button";
    chip.className = "iri";
    chip.dataset.iri = value;
    chip.title = value;
    chip.textContent = labels[value] || localName(value);
    return chip;
  }
  if (typeof value === "string") return text(value, "term-atom");
  const box = document.createElement("span");
  box.className = "term";
  if (Array.isArray(value)) {
    box.append("[");
    value.slice(0, MAX_LIST).forEach((v, i) => {
      if (i) box.append(", ");
      box.append(renderTerm(v, labels, true));
    });
    if (value.length > MAX_LIST) box.append(text(`, … ${value.length - MAX_LIST} more`, "term-more"));
    box.append("]");
    return box;
  }
  if (value.truncated) {
    box.append(text(value.preview, "term-atom"), text(` … (${value.bytes.toLocaleString()} bytes, cut)`, "term-more"));
    return box;
  }
  if ("functor" in value) {
    box.append(text(value.functor, "term-functor"), "(");
    (value.args || []).forEach((v, i) => {
      if (i) box.append(", ");
      box.append(renderTerm(v, labels, true));
    });
    box.append(")");
    return box;
  }
  return text(JSON.stringify(value), "term-atom");
}
