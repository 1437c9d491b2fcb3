// The "New behavior" form: reads every line or says which one it cannot read, starts from the
// chosen world's own draft, and shows the palette of what the trainee may use at its level.
"use strict";

import { $, h } from "./util.js";

export const NAME = /^[A-Za-z][A-Za-z0-9_-]*$/;     // as the protocol's names
const ARG = String.raw`[A-Za-z][A-Za-z0-9_-]*`;
export const REF = new RegExp(String.raw`^[A-Za-z][A-Za-z0-9_-]*(\(\s*${ARG}(\s*,\s*${ARG})*\s*\))?$`);
const KINDS = ["flag", "increment-counter", "reset-counter"];

/** The states of the form's text, one per line, or the lines it cannot read. */
export function parseStates(text) {
  const states = [], errors = [], seen = new Map();
  text.split("\n").forEach((raw, i) => {
    const line = raw.trim();
    const at = `states, line ${i + 1} (${JSON.stringify(line)})`;
    if (!line || line.startsWith("#")) return;
    const colon = line.indexOf(":");
    if (colon < 0) {
      errors.push(`${at}: no ':' — write name: behavior, e.g. left: turn-left`);
      return;
    }
    const name = line.slice(0, colon).trim(), what = line.slice(colon + 1).trim();
    if (!NAME.test(name)) errors.push(`${at}: ${JSON.stringify(name)} is not a state name (a letter, then letters, digits, - or _)`);
    else if (name === "start") errors.push(`${at}: 'start' is every automaton's own start state (it idles there); choose another name`);
    else if (seen.has(name)) errors.push(`${at}: state ${name} is already on line ${seen.get(name)}`);
    else if (!what) errors.push(`${at}: say what ${name} runs after the ':' (a behavior, an automaton, or flag)`);
    else if (!KINDS.includes(what) && !REF.test(what)) errors.push(`${at}: ${JSON.stringify(what)} is not a behavior reference such as goto(home)`);
    else {
      seen.set(name, i + 1);
      states.push(KINDS.includes(what) ? { name, kind: what } : { name, run: what });
    }
  });
  if (!states.length && !errors.length) {
    errors.push("list at least one state, one per line: name: behavior (for example left: turn-left), or name: flag");
  }
  return { states, errors };
}

/** The features of the form's text, one per line, or the lines it cannot read. */
export function parseFeatures(text) {
  const features = [], errors = [];
  text.split("\n").forEach((raw, i) => {
    const line = raw.trim();
    if (!line || line.startsWith("#")) return;
    if (!REF.test(line)) errors.push(`features, line ${i + 1} (${JSON.stringify(line)}): not a feature reference such as ball-x or distance-to(home)`);
    else features.push(line);
  });
  return { features, errors };
}

function factors(structure) {
  const text = structure.trim().toLowerCase();
  if (text === "" || text === "flat") return [];
  if (!/^[0-9]+(x[0-9]+)*$/.test(text)) return null;
  return text.split("x").map(Number);
}

function draftText(world) {
  const d = world.draft || { states: [], features: [] };
  return {
    states: d.states.map((s) => `${s.name}: ${s.run || s.kind}`).join("\n"),
    features: d.features.join("\n"),
  };
}

export class NewBehaviorForm {
  /** @param {(msg: object) => void} send */
  constructor(send) {
    this.send = send;
    this.worlds = [];
    this.filled = null;       // the draft text last filled in (replaced while untouched)
    this.pending = false;     // a new_session was sent and is not answered yet
    this.paletteTimer = null;
    this.lastPalette = null;
    $("nworld").addEventListener("change", () => this.worldChanged());
    $("nstructure").addEventListener("input", () => this.structureChanged());
    $("nlevel").addEventListener("input", () => this.askPalette());
    $("newform").addEventListener("submit", (ev) => { ev.preventDefault(); this.submit(); });
  }

  world() { return this.worlds.find((w) => w.name === $("nworld").value); }

  fillWorlds(worlds, current) {
    this.worlds = worlds;
    const sel = $("nworld");
    const keep = sel.value;
    sel.replaceChildren(...worlds.map((w) => h("option", { value: w.name, title: w.summary }, w.name)));
    sel.value = worlds.some((w) => w.name === keep) ? keep : (current || (worlds[0] && worlds[0].name));
    this.worldChanged();
  }

  /** Another world: its own draft replaces the text unless the demonstrator edited it. */
  worldChanged() {
    const w = this.world();
    if (!w) return;
    const text = draftText(w);
    const untouched = !this.filled || ($("nstates").value === this.filled.states && $("nfeatures").value === this.filled.features);
    if (untouched) {
      $("nstates").value = text.states;
      $("nfeatures").value = text.features;
      this.filled = text;
    }
    const flatOnly = !w.controllers;
    $("nstructure").disabled = flatOnly;
    $("nlevel").disabled = flatOnly;
    if (flatOnly) { $("nstructure").value = "flat"; $("nlevel").value = 0; }
    $("nteamhelp").textContent = flatOnly
      ? `${w.name} offers no controllers: its agents are trained as a flat team.`
      : "structure: agents per controller, level 1 first (5x5: controllers of 5 agents under controllers of 5); level: how many controller levels (the trainee is a top-level controller).";
    this.askPalette();
  }

  structureChanged() {
    const f = factors($("nstructure").value);
    if (f) {
      $("nlevel").value = f.length;
      const group = f.reduce((p, q) => p * q, 1);
      const agents = +$("nagents").value || 1;
      if (agents % group) $("nagents").value = group;
    }
    this.askPalette();
  }

  askPalette() {
    clearTimeout(this.paletteTimer);
    this.paletteTimer = setTimeout(() => {
      const f = factors($("nstructure").value);
      const w = this.world();
      if (!f || !w || +$("nlevel").value !== f.length) return;
      this.send({ type: "palette", world: w.name, structure: f.length ? f.join("x") : "flat", level: f.length });
    }, 200);
  }

  /** Every problem of the form, or the message to send. */
  read() {
    const errors = [];
    const name = $("nname").value.trim();
    if (!NAME.test(name)) errors.push(`name: ${JSON.stringify(name)} is not a name (a letter, then letters, digits, - or _)`);
    const st = parseStates($("nstates").value);
    const ft = parseFeatures($("nfeatures").value);
    errors.push(...st.errors, ...ft.errors);
    const f = factors($("nstructure").value);
    const level = +$("nlevel").value || 0;
    const agents = +$("nagents").value || 0;
    if (!f) errors.push(`structure: ${JSON.stringify($("nstructure").value)} is not a structure such as flat, 5 or 5x5`);
    else {
      if (level !== f.length) errors.push(`level: structure ${$("nstructure").value} has ${f.length} controller level(s), so level must be ${f.length}`);
      const group = f.reduce((p, q) => p * q, 1);
      if (agents < 1 || agents > 5000) errors.push("agents: between 1 and 5000");
      else if (agents % group) errors.push(`agents: structure ${$("nstructure").value} needs a multiple of ${group} agents, got ${agents}`);
    }
    if (errors.length) return { errors };
    return {
      msg: {
        type: "new_session", world: $("nworld").value, name, states: st.states,
        features: ft.features, agents, structure: f.length ? f.join("x") : "flat", level,
      },
    };
  }

  submit() {
    const { errors, msg } = this.read();
    if (errors) { this.showErrors(errors); return; }
    this.showErrors([]);
    this.pending = true;
    $("create").disabled = true;
    this.send(msg);
  }

  showErrors(errors) {
    const box = $("formerror");
    box.replaceChildren(...errors.map((e) => h("div", {}, e)));
    box.hidden = !errors.length;
    if (errors.length) $("newbox").open = true;
  }

  /** The server refused the new session: the form stays open with its message. */
  refused(message) {
    this.pending = false;
    $("create").disabled = false;
    this.showErrors([message]);
  }

  /** The new session started: the form closes. */
  created() {
    if (!this.pending) return;
    this.pending = false;
    $("create").disabled = false;
    this.showErrors([]);
    $("newbox").open = false;
  }

  // -- the palette --------------------------------------------------------------------------

  palette(pal) {
    if (!pal) return;
    const f = factors($("nstructure").value) || [];
    if (pal.world !== $("nworld").value || pal.structure !== (f.length ? f.join("x") : "flat")) return;
    this.lastPalette = pal;
    renderPalette($("palette"), pal, (kind, text) => this.insert(kind, text));
  }

  /** A palette item clicked: a state line or a feature line is added to the form. */
  insert(kind, text) {
    const area = kind === "feature" ? $("nfeatures") : $("nstates");
    const lines = area.value.split("\n").map((l) => l.trim()).filter((l) => l);
    if (kind === "feature") {
      if (!lines.includes(text)) lines.push(text);
    } else {
      const targets = (this.lastPalette && this.lastPalette.targets.map((t) => t.name).sort()) || [];
      const m = /^([^(]+)(?:\((.*)\))?$/.exec(text);
      const params = m[2] ? m[2].split(",").map((p) => p.trim()) : [];
      const args = params.map((_, i) => targets[i % Math.max(1, targets.length)] || "X");
      const ref = params.length ? `${m[1]}(${args.join(", ")})` : m[1];
      const names = new Set(lines.map((l) => l.split(":")[0].trim()));
      const base = kind === "line" ? text.split(":")[0] : params.length ? `${m[1]}-${args[0]}` : m[1];
      let name = base;
      for (let i = 2; names.has(name) || name === "start"; i++) name = `${base}${i}`;
      lines.push(kind === "line" ? `${name}:${text.split(":")[1]}` : `${name}: ${ref}`);
    }
    area.value = lines.join("\n");
  }
}

function chip(kind, text, title, extra) {
  return h("button", { type: "button", class: `chip ${kind}`, title, dataset: { insert: text, kind } },
    text, extra ? h("span", { class: "small" }, ` ${extra}`) : null);
}

function group(title, items, note) {
  if (!items.length && !note) return null;
  return h("div", { class: "pgroup" }, h("span", { class: "ptitle" }, title), ...items, note ? h("div", { class: "small" }, note) : null);
}

/** What the trainee may use, as clickable items: `pick(kind, text)` adds one to the form. */
export function renderPalette(el, pal, pick) {
  const level = pal.level;
  const who = level ? `a level-${level} controller of ${pal.world} (structure ${pal.structure})` : `an agent of ${pal.world}`;
  const below = (j) => (j === 0 ? "agents'" : `level-${j}`);
  const byOrigin = (o) => pal.behaviors.filter((b) => b.origin === o);
  const bchip = (b) => chip("behavior", b.ref, b.doc + (b.one_shot ? " (one-shot)" : ""),
    b.version ? `v${b.version}` : b.one_shot ? "once" : "");
  const parts = [h("div", { class: "small" }, `What ${who} may use; click one to add it.`)];
  if (level) {
    parts.push(group("wrappers of basic behaviors:", byOrigin("basic").map(bchip)));
    parts.push(group("wrappers of built-in automata:", byOrigin("built-in").map((b) =>
      chip("behavior", b.ref, `${b.doc}; built into ${pal.world}'s teams (${below(b.of_level)} level, hand-coded)`, `(${below(b.of_level)})`))));
    parts.push(group("wrappers of your automata:", byOrigin("library").map((b) =>
      chip("behavior", b.ref, `${b.doc}; saved for the ${below(b.of_level)} level`, `v${b.version} (${below(b.of_level)})`))));
  } else {
    parts.push(group("basic behaviors:", pal.behaviors.map(bchip)));
  }
  parts.push(group(level ? `your level-${level} automata:` : "your automata (library):",
    pal.automata.map((a) => chip("automaton", a.ref, `${a.examples} examples, ${a.provided} provided`, `v${a.version}`)),
    pal.automata.length ? null : "none saved yet at this level"));
  parts.push(group("special states:", [
    ["done: flag", "a flag state: raises the flag 'done' and returns to start"],
    ["failed: flag", "a flag state: raises the flag 'failed' and returns to start"],
    ["count: increment-counter", "adds one to this automaton's counter (one-shot)"],
    ["reset: reset-counter", "sets this automaton's counter to zero (one-shot)"],
  ].map(([line, doc]) => chip("line", line, doc))));
  const feats = pal.features.flatMap((f) => f.bound.map((b) => chip("feature", b, f.doc)));
  parts.push(group(level ? "controller features (statistics over subordinates):" : "features:", feats));
  parts.push(group("built-in features:", pal.builtins.filter((b) => !b.includes("(")).map((b) =>
    chip("feature", b, b === "counter" ? "this automaton's counter" : "of the child automaton a state runs")),
  "done, failed, child-counter and flag(name) read the automaton a state runs."));
  parts.push(group("targets:", pal.targets.map((t) => h("span", { class: "target", title: t.doc }, t.name))));
  if (pal.controllers_only && pal.controllers_only.length) {
    parts.push(h("div", { class: "pnote" },
      `Built into ${pal.world}'s teams, usable only by controllers (level 1 and up): ${pal.controllers_only.join(", ")}. ` +
      "An agent's state cannot run them; a controller's wrapper commands its agents to. Start a session with structure 5 and level 1 to use them."));
  }
  el.replaceChildren(...parts.filter(Boolean));
  el.onclick = (ev) => {
    const b = ev.target.closest("button.chip");
    if (b) pick(b.dataset.kind, b.dataset.insert);
  };
}
