// A small Prolog tokenizer for syntax highlighting (not a parser: it never fails).
//
// Token types: comment, string, quoted (quoted atom), backquoted, number, variable,
// functor (an atom directly followed by "("), atom, operator, punct, space, error.

const SYMBOL_CHARS = "+-*/\\^<>=~:.?@#&$";
const PUNCT = "()[]{},|";
const SOLO = "!;";

const RULES = [
  ["comment", /%[^\n]*/y],
  ["comment", /\/\*[\s\S]*?(?:\*\/|$)/y],
  ["space", /\s+/y],
  ["string", /"(?:[^"\\\n]|\\.|"")*(?:"|$)/y],
  ["quoted", /'(?:[^'\\\n]|\\.|'')*(?:'|$)/y],
  ["backquoted", /`(?:[^`\\\n]|\\.)*(?:`|$)/y],
  ["number", /0'(?:\\.|''|.)|0x[0-9a-fA-F]+|0o[0-7]+|0b[01]+|\d+(?:_\d+)*(?:\.\d+(?:[eE][+-]?\d+)?|[eE][+-]?\d+)?|inf\b|nan\b/y],
  ["variable", /[A-Z_][A-Za-z0-9_]*/y],
  ["atom", /[a-z][A-Za-z0-9_]*/y],
];

/** Split Prolog source into tokens `{type, text}`; concatenating every text gives the source back. */
export function tokenize(source) {
  const tokens = [];
  let i = 0;
  outer: while (i < source.length) {
    for (const [type, re] of RULES) {
      re.lastIndex = i;
      const m = re.exec(source);
      if (m && m[0].length > 0) {
        tokens.push({ type, text: m[0] });
        i += m[0].length;
        continue outer;
      }
    }
    const c = source[i];
    if (SYMBOL_CHARS.includes(c)) {
      let j = i;
      while (j < source.length && SYMBOL_CHARS.includes(source[j])) j++;
      tokens.push({ type: "operator", text: source.slice(i, j) });
      i = j;
    } else if (PUNCT.includes(c)) {
      tokens.push({ type: c === "," || c === "|" ? "operator" : "punct", text: c });
      i++;
    } else {
      tokens.push({ type: SOLO.includes(c) ? "operator" : "error", text: c });
      i++;
    }
  }
  // An atom or quoted atom directly followed by "(" is a functor; word operators stay operators.
  for (let k = 0; k < tokens.length - 1; k++) {
    const t = tokens[k];
    if ((t.type === "atom" || t.type === "quoted") && tokens[k + 1].text === "(") t.type = "functor";
    else if (t.type === "atom" && WORD_OPERATORS.has(t.text)) t.type = "operator";
  }
  const last = tokens[tokens.length - 1];
  if (last && last.type === "atom" && WORD_OPERATORS.has(last.text)) last.type = "operator";
  return tokens;
}

const WORD_OPERATORS = new Set(["is", "mod", "rem", "xor", "div", "rdiv", "divmod"]);

const escapeHtml = (s) => s.replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);

/** The source as HTML with one `<span class="tok-TYPE">` per token (spaces stay plain text). */
export function highlight(source) {
  return tokenize(source)
    .map((t) => (t.type === "space" ? escapeHtml(t.text) : `<span class="tok-${t.type}">${escapeHtml(t.text)}</span>`))
    .join("");
}

/** Quote an atom for Prolog source: `'...'` with quotes and backslashes escaped. */
export function quoteAtom(text) {
  return `'${String(text).replace(/\\/g, "\\\\").replace(/'/g, "\\'")}'`;
}
