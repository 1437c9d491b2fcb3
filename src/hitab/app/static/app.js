// hitab trainer front end: plain JavaScript modules, no build step, no external resources.
// The server is the source of truth (the session, the world, its speed); this page sends
// validated commands over one WebSocket and draws what it is sent. window.hitabStats exposes
// what the page drew and measured, for the tests.
"use strict";

import { $, h } from "./util.js";
import { WorldView, worldHint } from "./world.js";
import { drawGraph } from "./graph.js";
import { NAME, NewBehaviorForm } from "./form.js";
import { download, showExamples, showFeatures, showLibrary, showSessions } from "./panels.js";

const params = new URLSearchParams(location.search);
if (params.has("token")) {
  // The page keeps the token in its session storage, which only this origin (port included)
  // reads, never in a cookie (cookies do not isolate ports: any page served on another port of
  // this machine would receive it). It leaves the address bar and the history at once, so that
  // a copied link or a screenshot does not carry it.
  sessionStorage.setItem("hitab-token", params.get("token"));
  params.delete("token");
  const query = params.toString();
  history.replaceState(null, "", location.pathname + (query ? "?" + query : "") + location.hash);
}
const token = sessionStorage.getItem("hitab-token");
const stats = {
  framesDrawn: 0, fps: 0, latencies: [], lastFrame: null, session: null, errors: [],
  drawn: {}, graph: {}, speed: null, rate: null,
};
window.hitabStats = stats;

let ws = null;
let session = null;       // last "session" message
let frame = null;         // last "frame" message
let worlds = [];
let dirty = false;
let pendingSelect = null; // {state, at}: the latency of a state choice, for the tests
let pending = null;       // {kind, el}: an action whose answer or error is shown beside it
let speedHeld = 0;        // until then the slider is the demonstrator's, not the server's
const rateSamples = [];   // [time, t] of recent frames: the speed the world really runs at

const view = new WorldView($("world"), $("legend"), {
  select: (index) => send({ type: "select_agent", index, level: 0 }),
  drag: (kind, index, x, y) => send({ type: "drag", kind, index, x, y }),
});
const form = new NewBehaviorForm(send);
window.hitabView = view;  // where agents are drawn, for the tests

function connect() {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  // The token travels as a subprotocol: a browser's WebSocket sends no other header, and an
  // address may be logged on the way.
  const protocols = token ? ["hitab", "hitab.token." + token] : ["hitab"];
  try {
    ws = new WebSocket(`${proto}://${location.host}/ws`, protocols);
  } catch (e) {
    status(`the access token in the address is not one (${e.message}): open the page with ?token=... again`, true);
    return;
  }
  ws.onmessage = (ev) => handle(JSON.parse(ev.data));
  ws.onclose = (ev) => {
    // Without the right token, trying again soon only counts as one more wrong guess.
    const refused = ev.code === 4401;
    const hint = refused ? " (open the page with ?token=... as the trainer's banner says)" : "";
    status(`disconnected${ev.reason ? ": " + ev.reason : ""}${hint}, retrying...`, true);
    setTimeout(connect, refused ? 10000 : 1000);
  };
  ws.onopen = () => status("connected");
}

function send(msg) {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(msg));
}

function status(text, error = false) {
  const el = $("status");
  el.textContent = text;
  el.className = error ? "error" : "";
  if (error) stats.errors.push(text);
}

/** A success: an old error no longer describes the page. */
function succeeded(text) {
  if (text) status(text);
  else if ($("status").className === "error") status("");
}

/** The next answer to `kind` (or its error) is also shown in `el`, beside what was clicked. */
function expect(kind, el) {
  pending = { kind, el };
  if (el) { el.textContent = ""; el.className = "msg"; }
}

function answered(kinds, text) {
  if (!pending || !kinds.includes(pending.kind)) return;
  if (pending.el) { pending.el.textContent = text || ""; pending.el.className = "msg ok"; }
  pending = null;
}

function refused(message) {
  if (form.pending) form.refused(message);   // the form stays open with the server's word
  if (!pending) return;
  if (pending.el) { pending.el.textContent = message; pending.el.className = "msg error"; }
  pending = null;
}

function handle(msg) {
  switch (msg.type) {
    case "hello":
      worlds = msg.worlds;
      view.team = msg.team;
      form.fillWorlds(worlds, msg.session && msg.session.world);
      if (msg.session) showSession(msg.session);
      showLibrary($("library"), msg.library || [], libraryActions);
      showSessions($("sessions"), msg.sessions || [], openSession);
      showSpeed(msg.speed, true);
      if (msg.notices && msg.notices.length) status("note: " + msg.notices.join(" "), true);
      layout();
      break;
    case "session":
      showSession(merged(msg.session));
      form.created();
      answered(["new_session", "open_session", "continue"]);
      succeeded();
      break;
    case "frame": onFrame(msg); break;
    case "team": view.team = msg.team; break;
    case "library":
      showLibrary($("library"), msg.items, libraryActions);
      form.askPalette();
      succeeded();
      break;
    case "sessions": showSessions($("sessions"), msg.items, openSession); break;
    case "palette": form.palette(msg.palette); break;
    case "exported":
      download(msg.name, msg.document);
      answered(["export"]);
      succeeded(`downloaded ${msg.name}.json`);
      break;
    case "error":
      status("error: " + msg.message, true);
      refused(msg.message);
      break;
    case "notice": status("note: " + msg.message, true); break;
    case "info":
      answered(["save", "import", "take_over", "train_lesson"], msg.message);
      succeeded(msg.message);
      break;
  }
}

/**
 * The session a "session" message describes. Only the first of a session lists its examples;
 * the next ones carry the changes to the last list (`added` examples, `removed` ids), which
 * are applied here. A list that disagrees with the counts is asked for whole again.
 */
function merged(s) {
  if (s.examples) return s;
  const before = session && session.id === s.id ? session.examples : [];
  const byId = new Map(before.map((e) => [e.id, e]));
  for (const id of s.changes.removed) byId.delete(id);
  for (const e of s.changes.added) byId.set(e.id, e);
  const out = { ...s, examples: [...byId.values()].sort((a, b) => a.id - b.id) };
  delete out.changes;
  if (out.examples.length !== s.counts.total) send({ type: "refresh" });
  return out;
}

function drawingOf(world) {
  const w = worlds.find((x) => x.name === world);
  return (w && w.drawing) || {};
}

function stateKey(i) { return i < 9 ? String(i + 1) : ""; }

function choices() { return session ? session.states.filter((st) => st.name !== "start") : []; }

function showSession(s) {
  const isNew = !session || session.id !== s.id;
  session = s;
  stats.session = s;
  $("title").textContent = `${s.world} / ${s.name}` + (s.level ? ` (level-${s.level} controller, ${s.structure})` : "");
  $("title").title = $("title").textContent;
  const testing = s.mode === "testing";
  $("mode").textContent = s.mode;
  $("mode").className = testing ? "testing" : "training";
  $("bootstrap").checked = !!s.bootstrap;
  $("states").replaceChildren(...choices().map((st, i) => {
    const key = stateKey(i);
    const runs = st.run ? `runs ${st.run}` : st.kind;
    const title = testing
      ? `Testing: the learned automaton chooses the state. Press ${key || "T"} to take over now ` +
        `(${st.name} is recorded as a correction and testing goes on), or T to train.`
      : `${st.name}: ${runs}${st.one_shot ? " (one-shot)" : ""}; press ${key || "the button"} to choose it`;
    return h("button", { type: "button", class: testing ? "off" : "", "aria-disabled": testing ? "true" : "false",
      title, dataset: { state: st.name }, onclick: () => choose(st.name) },
    st.name, h("span", { class: "key" }, key));
  }));
  $("statehint").textContent = testing
    ? "Testing: the automaton chooses. To correct it, press a state's key (1-9): hitab takes over, records that state and goes on testing. T: back to training."
    : "Training: choose the trainee's state (click or key); each change records an example.";
  showExamples($("examples"), s, (id) => send({ type: "delete_example", id }));
  $("excount").textContent = `(${s.counts.total} total, ${s.counts.provided} provided)`;
  $("rules").textContent = s.rules || "(switch to testing (T) to learn the transitions and see their rules)";
  $("warnings").replaceChildren(...(s.warnings || []).map((w) => h("div", {}, `warning: ${w}`)));
  view.setSession(s, drawingOf(s.world));
  if (isNew) showLessons(s.world);
  if (isNew) {
    $("savename").value = s.name;
    $("savemsg").textContent = "";
    $("hint").textContent = worldHint(drawingOf(s.world), s.level);
  }
  stats.graph = drawGraph($("graph"), s);
  highlightState(frame ? frame.state : null);
  dirty = true;
}

function choose(name) {
  if (!session) return;
  if (session.mode === "testing") {
    // A disabled-looking button: it says why on hover, and the hint line says what to do.
    $("statehint").classList.remove("flash");
    void $("statehint").offsetWidth;
    $("statehint").classList.add("flash");
    return;
  }
  pendingSelect = { state: name, at: performance.now() };
  send({ type: "select_state", state: name });
}

function takeOver(name) {
  pendingSelect = { state: name, at: performance.now() };
  expect("take_over", null);
  send({ type: "take_over", state: name });
}

function highlightState(current) {
  for (const b of $("states").children) b.classList.toggle("current", b.dataset.state === current);
  for (const g of $("graph").querySelectorAll(".node")) g.classList.toggle("current", g.dataset.state === current);
}

function showSpeed(speed, force = false) {
  if (typeof speed !== "number") return;
  stats.speed = speed;
  if (!force && performance.now() < speedHeld) return;
  const slider = $("speed");
  if (+slider.value !== speed) slider.value = Math.min(+slider.max, Math.max(+slider.min, speed));
  text($("speedv"), String(+speed.toFixed(1)));
}

function measureRate(msg) {
  const now = performance.now();
  if (msg.paused) { rateSamples.length = 0; $("rate").textContent = ""; stats.rate = null; return; }
  rateSamples.push([now, msg.t]);
  while (rateSamples.length > 2 && now - rateSamples[0][0] > 2000) rateSamples.shift();
  const [t0, s0] = rateSamples[0];
  if (now - t0 < 500) return;
  const rate = ((msg.t - s0) * 1000) / (now - t0);
  stats.rate = rate;
  // Twice a second: text changed in the header every frame costs the page a layout each time.
  if (now - (stats.rateShown || 0) < 500) return;
  stats.rateShown = now;
  $("rate").textContent = `runs ${rate.toFixed(0)}/s`;
}

/** Set an element's text only when it changes (a write costs a layout even when equal). */
function text(el, value) { if (el.textContent !== value) el.textContent = value; }

function onFrame(msg) {
  frame = msg;
  dirty = true;
  stats.framesReceived = (stats.framesReceived || 0) + 1;
  stats.lastFrame = {
    t: msg.t, state: msg.state, mode: msg.mode, paused: msg.paused, features: msg.features,
    stack: msg.stack, speed: msg.speed, agent: msg.world && msg.world.agents
      ? [msg.world.agents.x[msg.trainee], msg.world.agents.y[msg.trainee]] : null,
  };
  if (pendingSelect && msg.state === pendingSelect.state) {
    stats.latencies.push(performance.now() - pendingSelect.at);
    pendingSelect = null;
  }
  showSpeed(msg.speed);
  measureRate(msg);
  text($("pause"), msg.paused ? "resume" : "pause");
  text($("stack"), (msg.stack || []).join("  >  ") || "(idle)");
  showFeatures($("features"), msg.features, session ? session.features : []);
  highlightState(msg.state);
}

function loop() {
  if (dirty) {
    const t0 = performance.now();
    view.draw(frame);
    stats.drawMs = 0.9 * (stats.drawMs || 0) + 0.1 * (performance.now() - t0);
    stats.drawn = view.stats;
    dirty = false;
    stats.framesDrawn++;
  }
  requestAnimationFrame(loop);
}

setInterval(() => {
  stats.fps = stats.framesDrawn - (stats._prev || 0);
  stats._prev = stats.framesDrawn;
  $("fps").textContent = `${stats.fps} fps`;
}, 1000);

// ---- layout: the canvas takes what the right panel leaves, from 1024 x 700 up ---------------

const MAX_SIDE = 720;

function layout() {
  const W = document.documentElement.clientWidth, H = window.innerHeight;
  const right = W >= 1500 ? 560 : W >= 1200 ? 440 : 390;
  const above = $("top").offsetHeight + $("status").offsetHeight;
  const below = $("legend").offsetHeight + $("hint").offsetHeight;
  // At most 720 pixels: a software-rendered canvas costs its pixels every frame (781 agents
  // drew 15 % fewer frames at 760), and a wide window gives the panels two columns instead.
  const side = Math.floor(Math.max(240, Math.min(MAX_SIDE, W - right - 28, H - above - below - 20)));
  if (side !== view.side) {
    view.resize(side);
    $("left").style.width = `${side + 2}px`;   // the legend wraps under the canvas
    dirty = true;
  }
  if (session) stats.graph = drawGraph($("graph"), session);
}
window.addEventListener("resize", layout);

// ---- controls --------------------------------------------------------------------------------

const libraryActions = {
  continue: (name) => { expect("continue", $("savemsg")); send({ type: "continue", name, agents: +$("nagents").value || 1 }); },
  export: (name) => { expect("export", $("savemsg")); send({ type: "export", name }); },
};

/** The lessons of the world's curriculum, to teach one into the library. */
function showLessons(world) {
  const w = worlds.find((x) => x.name === world);
  const lessons = (w && w.lessons) || [];
  $("curriculum").style.display = lessons.length ? "" : "none";   // .row's display wins over hidden
  $("lesson").replaceChildren(...lessons.map((l) => h("option", { value: l.name, title: l.summary }, l.name)));
}

$("teach").onclick = () => {
  if (!session || !$("lesson").value) return;
  expect("train_lesson", $("savemsg"));
  send({ type: "train_lesson", world: session.world, lesson: $("lesson").value });
};

function openSession(id) {
  expect("open_session", $("sessionsmsg"));
  send({ type: "open_session", id });
}

$("mode").onclick = () => send({ type: "set_mode", mode: session && session.mode === "training" ? "testing" : "training" });
$("pause").onclick = () => send({ type: frame && !frame.paused ? "pause" : "resume" });
$("step").onclick = () => send({ type: "step", n: 1 });
$("speed").oninput = () => {
  speedHeld = performance.now() + 1000;
  $("speedv").textContent = $("speed").value;
  send({ type: "speed", steps_per_second: +$("speed").value });
};
$("reset").onclick = () => send({ type: "reset", seed: +$("seed").value || 0 });
$("keep").onclick = () => send({ type: "keep_doing" });
$("undo").onclick = () => send({ type: "undo" });
$("distribute").onclick = () => send({ type: "distribute" });
$("bootstrap").onchange = () => send({ type: "bootstrap", on: $("bootstrap").checked });
$("save").onclick = () => {
  const name = $("savename").value.trim();
  if (name && !NAME.test(name)) {
    $("savemsg").textContent = `${JSON.stringify(name)} is not a name (a letter, then letters, digits, - or _)`;
    $("savemsg").className = "msg error";
    return;
  }
  expect("save", $("savemsg"));
  send({ type: "save", name: name || null });
};
$("importfile").onchange = async () => {
  const f = $("importfile").files[0];
  if (!f) return;
  let doc;
  try { doc = JSON.parse(await f.text()); } catch (e) {
    $("savemsg").textContent = `${f.name} is not a JSON file: ${e.message}`;
    $("savemsg").className = "msg error";
    return;
  } finally { $("importfile").value = ""; }
  expect("import", $("savemsg"));
  send({ type: "import", document: doc });
};
$("newbox").addEventListener("toggle", () => { if ($("newbox").open) form.askPalette(); });
$("sessionsbox").addEventListener("toggle", () => { if ($("sessionsbox").open) send({ type: "sessions" }); });

document.addEventListener("keydown", (ev) => {
  const tag = (ev.target && ev.target.tagName) || "";
  if (tag === "INPUT" || tag === "TEXTAREA" || tag === "SELECT") return;
  if ((ev.ctrlKey || ev.metaKey) && ev.key === "z") { send({ type: "undo" }); ev.preventDefault(); return; }
  if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
  if (ev.key === " ") { $("pause").click(); ev.preventDefault(); return; }
  if (ev.key === ".") { send({ type: "step", n: 1 }); return; }
  if (ev.key === "k" || ev.key === "K") { send({ type: "keep_doing" }); return; }
  if (ev.key === "t" || ev.key === "T") { $("mode").click(); return; }
  if (session && /^[1-9]$/.test(ev.key)) {
    const st = choices()[+ev.key - 1];
    if (!st) return;
    if (session.mode === "testing") takeOver(st.name);
    else choose(st.name);
  }
});

connect();
layout();
requestAnimationFrame(loop);
