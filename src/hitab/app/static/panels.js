// The right-hand panels: the trainee's features, the examples, the library and the sessions.
"use strict";

import { h, fmt } from "./util.js";

/** The trainee's live features (the selected ones in bold): rows reused frame to frame. */
export function showFeatures(table, features, selected) {
  const rows = Object.entries(features || {});
  if (table.rows.length !== rows.length) {
    table.replaceChildren();
    for (let i = 0; i < rows.length; i++) {
      const tr = table.insertRow();
      tr.insertCell();
      tr.insertCell();
    }
  }
  rows.forEach(([k, v], i) => {
    const row = table.rows[i];
    const value = typeof v === "number" ? fmt(v) : String(v);
    if (row.cells[0].textContent !== k) row.cells[0].textContent = k;
    if (row.cells[1].textContent !== value) row.cells[1].textContent = value;
    row.classList.toggle("selected", selected.includes(k));
  });
}

/**
 * The session's examples, numbered. The list stays where the demonstrator scrolled it; it
 * follows new examples only when it was at the bottom already.
 */
export function showExamples(list, s, onDelete) {
  const before = list.childElementCount;
  const atBottom = list.scrollTop + list.clientHeight >= list.scrollHeight - 4;
  const top = list.scrollTop;
  const width = String(s.examples.length).length;   // numbers of any length fit their column
  list.style.setProperty("--num", `${Math.max(2, width) + 0.5}ch`);
  list.replaceChildren(...s.examples.map((e, i) => {
    const vals = Object.entries(e.values).filter(([k]) => s.features.includes(k))
      .map(([k, v]) => `${k}=${fmt(v)}`).join(" ");
    return h("li", { class: e.provided ? "provided" : "default", dataset: { id: e.id },
      title: e.provided ? "your choice" : "default: \"keep doing this\", recorded with the choice above it" },
    h("span", { class: "num" }, String(i + 1)),
    h("span", { class: "text" }, h("span", { class: "what" }, `${e.from} → ${e.to}`), "  ", h("span", { class: "vals" }, vals)),
    h("button", { type: "button", class: "del", title: "delete this example (Ctrl+Z undoes it)", onclick: () => onDelete(e.id) }, "delete"));
  }));
  if (s.examples.length > before && atBottom) list.scrollTop = list.scrollHeight;
  else list.scrollTop = top;
}

/** The library of the trainee's level, with continue and export. */
export function showLibrary(table, items, on) {
  const head = h("tr", {}, ...["name", "v", "examples", "provided", ""].map((t) => h("th", {}, t)));
  table.replaceChildren(head, ...items.map((it) => h("tr", {},
    h("td", {}, it.name), h("td", {}, String(it.version)), h("td", {}, String(it.total)),
    h("td", {}, String(it.provided)),
    h("td", {},
      h("button", { type: "button", title: `train ${it.name} further (a new session starting from its examples)`, onclick: () => on.continue(it.name) }, "continue"),
      h("button", { type: "button", title: `download ${it.name}.json (hitab.automaton/1)`, onclick: () => on.export(it.name) }, "export")))));
  if (!items.length) table.append(h("tr", {}, h("td", { colspan: 5, class: "small" }, "nothing saved at this level yet")));
}

/** The stored sessions, newest first: open returns to one as it was. */
export function showSessions(list, items, onOpen) {
  list.replaceChildren(...items.map((it) => {
    const where = it.level ? `${it.world}, level ${it.level}` : it.world;
    const when = (it.created || "").replace("T", " ").slice(0, 16);
    const open = it.current ? h("span", { class: "small" }, "open now")
      : h("button", { type: "button", disabled: !it.available, title: it.available ? "return to this session" : "its world is not offered here", onclick: () => onOpen(it.id) }, "open");
    return h("li", { class: it.current ? "current" : "", dataset: { id: it.id } },
      h("span", { class: "sname" }, it.name), ` ${where} · ${it.examples} examples · ${when} `, open);
  }));
}

/** Save a library automaton's document as a file, as a browser download. */
export function download(name, document_) {
  const text = JSON.stringify(document_, null, 2) + "\n";
  const url = URL.createObjectURL(new Blob([text], { type: "application/json" }));
  const a = h("a", { href: url, download: `${name}.json` });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

