// hitab trainer front end: plain JavaScript, no build step, no external resources.
// The server is the source of truth; this page sends validated commands over one WebSocket and
// draws what it is sent. window.hitabStats exposes drawing and latency figures for the tests.
"use strict";

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
if (params.has("token")) {
  // The server answered this address with a cookie holding the token: take the token out of the
  // address bar and the history, so that a copied link or a screenshot does not carry it.
  params.delete("token");
  const query = params.toString();
  history.replaceState(null, "", location.pathname + (query ? "?" + query : "") + location.hash);
}
const stats = { framesDrawn: 0, fps: 0, latencies: [], lastFrame: null, session: null, errors: [] };
window.hitabStats = stats;

let ws = null;
let session = null;      // last "session" message
let frame = null;        // last "frame" message
let dirty = false;
let pendingSelect = null; // {state, at}
let drag = null;

const PALETTE = ["#888", "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
  "#e377c2", "#17becf", "#bcbd22", "#393b79", "#637939"];

function connect() {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  ws = new WebSocket(`${proto}://${location.host}/ws`);  // the token travels in the cookie
  ws.onmessage = (ev) => handle(JSON.parse(ev.data));
  ws.onclose = (ev) => {
    status(`disconnected${ev.reason ? ": " + ev.reason : ""}, retrying...`, true);
    setTimeout(connect, 1000);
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

function handle(msg) {
  switch (msg.type) {
    case "hello":
      fillWorlds(msg.worlds);
      if (msg.session) showSession(msg.session);
      if (msg.library) showLibrary(msg.library);
      if (msg.notices && msg.notices.length) status("note: " + msg.notices.join(" "), true);
      break;
    case "session": showSession(msg.session); break;
    case "frame": onFrame(msg); break;
    case "library": showLibrary(msg.items); break;
    case "exported": showExport(msg); break;
    case "error": status("error: " + msg.message, true); break;
    case "info": status(msg.message); break;
  }
}

function fillWorlds(worlds) {
  const sel = $("nworld");
  sel.innerHTML = "";
  for (const w of worlds) {
    const o = document.createElement("option");
    o.value = w.name; o.textContent = w.name;
    o.dataset.behaviors = w.behaviors.join(", ");
    o.dataset.features = w.features.join(", ");
    sel.appendChild(o);
  }
  sel.onchange = () => {
    const o = sel.selectedOptions[0];
    if (!o) return;
    $("behaviors").textContent = "behaviors: " + o.dataset.behaviors;
    $("featurehelp").textContent = "features: " + o.dataset.features;
  };
  sel.onchange();
  window.hitabWorlds = worlds;
}

function stateKey(i) { return i < 9 ? String(i + 1) : ""; }

function showSession(s) {
  session = s;
  stats.session = s;
  $("title").textContent = `${s.world} / ${s.name}` + (s.level ? ` (level ${s.level})` : "");
  $("mode").textContent = s.mode;
  $("bootstrap").checked = !!s.bootstrap;
  const box = $("states");
  box.innerHTML = "";
  s.states.forEach((st, i) => {
    if (st.name === "start") return;
    const b = document.createElement("button");
    b.dataset.state = st.name;
    b.innerHTML = `${st.name}<span class="key">${stateKey(s.states.indexOf(st) - 1)}</span>`;
    b.title = st.run || st.kind;
    b.onclick = () => selectState(st.name);
    box.appendChild(b);
  });
  const ol = $("examples");
  ol.innerHTML = "";
  for (const e of s.examples) {
    const li = document.createElement("li");
    li.className = e.provided ? "" : "default";
    const vals = Object.entries(e.values).filter(([k]) => s.features.includes(k))
      .map(([k, v]) => `${k}=${fmt(v)}`).join(" ");
    li.textContent = `${e.from} -> ${e.to}  ${vals}`;
    const del = document.createElement("button");
    del.textContent = "delete";
    del.onclick = () => send({ type: "delete_example", id: e.id });
    li.appendChild(del);
    ol.appendChild(li);
  }
  ol.scrollTop = ol.scrollHeight;
  $("excount").textContent = `(${s.counts.total} total, ${s.counts.provided} provided)`;
  $("rules").textContent = s.rules || "(switch to testing to learn the transitions)";
  drawGraph();
  highlightState(frame ? frame.state : null);
}

function fmt(v) { return Math.abs(v) >= 100 ? v.toFixed(0) : (+v).toFixed(2); }

function showLibrary(items) {
  const t = $("library");
  t.innerHTML = "<tr><th>name</th><th>v</th><th>examples</th><th>provided</th><th></th></tr>";
  for (const it of items) {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${it.name}</td><td>${it.version}</td><td>${it.total}</td><td>${it.provided}</td>`;
    const td = document.createElement("td");
    const cont = document.createElement("button");
    cont.textContent = "continue";
    cont.onclick = () => send({ type: "continue", name: it.name, agents: +$("nagents").value || 1 });
    const exp = document.createElement("button");
    exp.textContent = "export";
    exp.onclick = () => send({ type: "export", name: it.name });
    td.append(cont, exp);
    tr.appendChild(td);
    t.appendChild(tr);
  }
}

function showExport(msg) {
  const pre = $("exported");
  pre.hidden = false;
  pre.textContent = JSON.stringify(msg.document, null, 2);
  const blob = new Blob([pre.textContent], { type: "application/json" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = `${msg.name}.json`;
  a.textContent = `download ${msg.name}.json`;
  pre.before(a);
}

function selectState(name) {
  pendingSelect = { state: name, at: performance.now() };
  send({ type: "select_state", state: name });
}

function highlightState(current) {
  for (const b of $("states").children) b.classList.toggle("current", b.dataset.state === current);
  for (const g of $("graph").querySelectorAll(".node")) g.classList.toggle("current", g.dataset.state === current);
}

function onFrame(msg) {
  frame = msg;
  dirty = true;
  stats.lastFrame = {
    t: msg.t, state: msg.state, mode: msg.mode, paused: msg.paused, features: msg.features,
    stack: msg.stack, agent: msg.world && msg.world.agents
      ? [msg.world.agents.x[msg.trainee], msg.world.agents.y[msg.trainee]] : null,
  };
  if (pendingSelect && msg.state === pendingSelect.state) {
    stats.latencies.push(performance.now() - pendingSelect.at);
    pendingSelect = null;
  }
  $("pause").textContent = msg.paused ? "resume" : "pause";
  $("stack").textContent = (msg.stack || []).join("  >  ") || "(idle)";
  const ft = $("features");
  const rows = Object.entries(msg.features || {});
  if (ft.rows.length !== rows.length) {
    ft.innerHTML = "";
    for (const [k] of rows) {
      const tr = ft.insertRow();
      tr.insertCell().textContent = k;
      tr.insertCell();
    }
  }
  rows.forEach(([k, v], i) => {
    const row = ft.rows[i];
    row.cells[0].textContent = k;
    row.cells[1].textContent = typeof v === "number" ? fmt(v) : String(v);
    row.style.fontWeight = session && session.features.includes(k) ? "bold" : "normal";
  });
  highlightState(msg.state);
}

// ---- drawing -------------------------------------------------------------------------------

const canvas = $("world");
const ctx = canvas.getContext("2d");

function bounds(snap) {
  return snap.bounds || [0, 0, 1, 1];
}

function scale(snap) {
  const [x0, y0, x1, y1] = bounds(snap);
  return Math.min(canvas.width / (x1 - x0), canvas.height / (y1 - y0));
}

function toCanvas(snap, x, y) {
  const [x0, y0] = bounds(snap);
  const k = scale(snap);
  return [(x - x0) * k, canvas.height - (y - y0) * k, k];
}

function toWorld(snap, cx, cy) {
  const [x0, y0] = bounds(snap);
  const k = scale(snap);
  return [x0 + cx / k, y0 + (canvas.height - cy) / k];
}

function draw() {
  if (!frame || !frame.world) return;
  const snap = frame.world;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const [bx0, by0, bx1, by1] = bounds(snap);
  const [cx0, cy0, k] = toCanvas(snap, bx0, by0);
  const [cx1, cy1] = toCanvas(snap, bx1, by1);
  ctx.strokeStyle = "#ddd";
  ctx.strokeRect(cx0, cy1, cx1 - cx0, cy0 - cy1);
  for (const o of snap.objects || []) {
    const [x, y] = toCanvas(snap, o.x, o.y);
    ctx.beginPath();
    ctx.arc(x, y, Math.max(2, (o.r || 0.5) * k), 0, 2 * Math.PI);
    ctx.fillStyle = o.color || "rgba(120,120,120,0.35)";
    ctx.fill();
    if (o.label !== undefined) { ctx.fillStyle = "#333"; ctx.fillText(String(o.label), x + 3, y - 3); }
  }
  for (const [name, p] of Object.entries(snap.targets || {})) {
    if (!Array.isArray(p)) continue;
    const [x, y] = toCanvas(snap, p[0], p[1]);
    ctx.strokeStyle = "#c00";
    ctx.beginPath(); ctx.moveTo(x - 5, y - 5); ctx.lineTo(x + 5, y + 5); ctx.moveTo(x + 5, y - 5); ctx.lineTo(x - 5, y + 5); ctx.stroke();
    ctx.fillStyle = "#c00"; ctx.fillText(name, x + 6, y + 4);
  }
  const a = snap.agents || {};
  const xs = a.x || [], ys = a.y || [], hs = a.heading || [];
  const top = frame.top || [];
  const r = Math.max(2, Math.min(6, 0.6 * k));
  for (let i = 0; i < xs.length; i++) {
    const [x, y] = toCanvas(snap, xs[i], ys[i]);
    ctx.fillStyle = PALETTE[(top[i] || 0) % PALETTE.length];
    ctx.beginPath();
    if (hs.length) {
      const h = hs[i];
      ctx.moveTo(x + 2 * r * Math.cos(h), y - 2 * r * Math.sin(h));
      ctx.lineTo(x + r * Math.cos(h + 2.5), y - r * Math.sin(h + 2.5));
      ctx.lineTo(x + r * Math.cos(h - 2.5), y - r * Math.sin(h - 2.5));
    } else {
      ctx.arc(x, y, r, 0, 2 * Math.PI);
    }
    ctx.fill();
  }
  const group = frame.group || [];
  ctx.strokeStyle = "#2a7";
  for (const i of group) {
    const [x, y] = toCanvas(snap, xs[i], ys[i]);
    ctx.beginPath(); ctx.arc(x, y, r + 3, 0, 2 * Math.PI); ctx.stroke();
  }
  if (frame.trainee !== undefined && frame.trainee !== null && (frame.level || 0) === 0 && xs.length > frame.trainee) {
    const [x, y] = toCanvas(snap, xs[frame.trainee], ys[frame.trainee]);
    ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(x, y, r + 5, 0, 2 * Math.PI); ctx.stroke();
    ctx.lineWidth = 1;
  }
  ctx.fillStyle = "#333";
  ctx.fillText(`t=${frame.t}` + (snap.caption ? "   " + snap.caption : ""), 6, 12);
}

function loop() {
  if (dirty) {
    draw();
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

function nearest(snap, cx, cy, pts) {
  let best = -1, bd = 1e9;
  for (let i = 0; i < pts.length; i++) {
    const [x, y] = toCanvas(snap, pts[i][0], pts[i][1]);
    const d = Math.hypot(x - cx, y - cy);
    if (d < bd) { bd = d; best = i; }
  }
  return [best, bd];
}

canvas.addEventListener("mousedown", (ev) => {
  if (!frame) return;
  const snap = frame.world;
  const rect = canvas.getBoundingClientRect();
  const cx = ev.clientX - rect.left, cy = ev.clientY - rect.top;
  const a = snap.agents || {};
  const agents = (a.x || []).map((x, i) => [x, a.y[i]]);
  const objects = (snap.objects || []).map((o) => [o.x, o.y]);
  const [ai, ad] = nearest(snap, cx, cy, agents);
  const [oi, od] = nearest(snap, cx, cy, objects);
  if (ai >= 0 && ad < 12 && (ad <= od || oi < 0)) drag = { kind: "agent", index: ai, moved: false };
  else if (oi >= 0 && od < 25) drag = { kind: "object", index: oi, moved: false };
  else drag = null;
});

canvas.addEventListener("mousemove", () => { if (drag) drag.moved = true; });

canvas.addEventListener("mouseup", (ev) => {
  if (!drag || !frame) return;
  const rect = canvas.getBoundingClientRect();
  const [x, y] = toWorld(frame.world, ev.clientX - rect.left, ev.clientY - rect.top);
  if (drag.moved) send({ type: "drag", kind: drag.kind, index: drag.index, x, y });
  else if (drag.kind === "agent") send({ type: "select_agent", index: drag.index, level: 0 });
  drag = null;
});

// ---- the automaton as a graph ----------------------------------------------------------------

function drawGraph() {
  const svg = $("graph");
  const s = session;
  svg.innerHTML = '<defs><marker id="arrow" viewBox="0 0 10 10" refX="22" refY="5" markerWidth="6" markerHeight="6" orient="auto"><path d="M0,0L10,5L0,10z" fill="#999"/></marker></defs>';
  if (!s) return;
  const names = s.states.map((st) => st.name);
  const W = +svg.getAttribute("width"), H = +svg.getAttribute("height");
  const pos = {};
  names.forEach((n, i) => {
    const a = (2 * Math.PI * i) / names.length - Math.PI / 2;
    pos[n] = [W / 2 + (W / 2 - 40) * Math.cos(a), H / 2 + (H / 2 - 25) * Math.sin(a)];
  });
  for (const [f, t] of s.graph.edges) {
    if (f === t || !pos[f] || !pos[t]) continue;
    const l = document.createElementNS("http://www.w3.org/2000/svg", "line");
    l.setAttribute("x1", pos[f][0]); l.setAttribute("y1", pos[f][1]);
    l.setAttribute("x2", pos[t][0]); l.setAttribute("y2", pos[t][1]);
    svg.appendChild(l);
  }
  for (const n of names) {
    const g = document.createElementNS("http://www.w3.org/2000/svg", "g");
    g.setAttribute("class", "node");
    g.dataset.state = n;
    const c = document.createElementNS("http://www.w3.org/2000/svg", "circle");
    c.setAttribute("cx", pos[n][0]); c.setAttribute("cy", pos[n][1]); c.setAttribute("r", 16);
    const tx = document.createElementNS("http://www.w3.org/2000/svg", "text");
    tx.setAttribute("x", pos[n][0]); tx.setAttribute("y", pos[n][1] + 4);
    tx.setAttribute("text-anchor", "middle");
    tx.textContent = n.length > 10 ? n.slice(0, 9) + "…" : n;
    const title = document.createElementNS("http://www.w3.org/2000/svg", "title");
    title.textContent = n;
    g.append(c, tx, title);
    svg.appendChild(g);
  }
}

// ---- controls --------------------------------------------------------------------------------

$("mode").onclick = () => send({ type: "set_mode", mode: session && session.mode === "training" ? "testing" : "training" });
$("pause").onclick = () => send({ type: frame && !frame.paused ? "pause" : "resume" });
$("step").onclick = () => send({ type: "step", n: 1 });
$("speed").oninput = () => { $("speedv").textContent = $("speed").value; send({ type: "speed", steps_per_second: +$("speed").value }); };
$("reset").onclick = () => send({ type: "reset", seed: +$("seed").value || 0 });
$("keep").onclick = () => send({ type: "keep_doing" });
$("undo").onclick = () => send({ type: "undo" });
$("distribute").onclick = () => send({ type: "distribute" });
$("bootstrap").onchange = () => send({ type: "bootstrap", on: $("bootstrap").checked });
$("save").onclick = () => send({ type: "save", name: $("savename").value || null });
$("importfile").onchange = async () => {
  const f = $("importfile").files[0];
  if (!f) return;
  try { send({ type: "import", document: JSON.parse(await f.text()) }); }
  catch (e) { status("error: not a JSON file: " + e.message, true); }
};

$("newform").onsubmit = (ev) => {
  ev.preventDefault();
  const states = [];
  for (const line of $("nstates").value.split("\n")) {
    const m = line.trim().match(/^([^:\s]+)\s*:\s*(.+)$/);
    if (!m) continue;
    const what = m[2].trim();
    if (["flag", "increment-counter", "reset-counter"].includes(what)) states.push({ name: m[1], kind: what });
    else states.push({ name: m[1], run: what });
  }
  const features = $("nfeatures").value.split("\n").map((l) => l.trim()).filter((l) => l);
  send({
    type: "new_session", world: $("nworld").value, name: $("nname").value, states, features,
    agents: +$("nagents").value || 1, structure: $("nstructure").value || "flat",
    level: +$("nlevel").value || 0,
  });
  $("newbox").open = false;
};

document.addEventListener("keydown", (ev) => {
  const tag = (ev.target && ev.target.tagName) || "";
  if (tag === "INPUT" || tag === "TEXTAREA" || tag === "SELECT") return;
  if ((ev.ctrlKey || ev.metaKey) && ev.key === "z") { send({ type: "undo" }); ev.preventDefault(); return; }
  if (ev.key === " ") { $("pause").click(); ev.preventDefault(); return; }
  if (ev.key === ".") { send({ type: "step", n: 1 }); return; }
  if (ev.key === "k" || ev.key === "K") { send({ type: "keep_doing" }); return; }
  if (ev.key === "t" || ev.key === "T") { $("mode").click(); return; }
  if (session && /^[1-9]$/.test(ev.key)) {
    const choices = session.states.filter((st) => st.name !== "start");
    const st = choices[+ev.key - 1];
    if (st) selectState(st.name);
  }
});

connect();
requestAnimationFrame(loop);
