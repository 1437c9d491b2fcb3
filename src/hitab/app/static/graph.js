// The automaton as a directed graph: one node per state (sized to its label), one arrow per
// demonstrated transition with its example count, self-loops for "keep doing this".
"use strict";

import { svg } from "./util.js";

const RY = 14;          // node half-height
const MAX_RX = 90;      // widest node half-width; longer labels are cut (the title has them)
const LOOP = 34;        // how far a self-loop reaches out of its node

function boundary(node, dx, dy) {
  // Where the ray from the node's centre along (dx, dy) leaves its ellipse.
  const t = 1 / Math.sqrt((dx / node.rx) ** 2 + (dy / RY) ** 2 || 1);
  return [node.x + dx * t, node.y + dy * t];
}

let lastCounts = { nodes: 0, edges: 0, loops: 0 };
const measured = new Map();   // label -> {shown, width}: measuring forces a layout

function label(svgEl, text) {
  // Cut a label to fit MAX_RX, measuring it as drawn.
  const known = measured.get(text);
  if (known) return known;
  const probe = svg("text", { class: "label" }, text);
  svgEl.append(probe);
  let shown = text;
  let width = probe.getComputedTextLength();
  while (width > 2 * MAX_RX - 14 && shown.length > 4) {
    shown = shown.slice(0, -2);
    probe.textContent = shown + "…";
    width = probe.getComputedTextLength();
  }
  probe.remove();
  const out = { shown: shown === text ? text : shown + "…", width };
  if (width > 0) measured.set(text, out);   // (0: not laid out yet, measure again next time)
  return out;
}

/**
 * Draw `session`'s state graph into `svgEl`.
 * @returns {{nodes: number, edges: number, loops: number}}
 */
export function drawGraph(svgEl, session) {
  const W = Math.max(300, (svgEl.parentElement && svgEl.parentElement.clientWidth) || 440);
  // Redrawn only when it changes: a session message comes with every choice of state.
  const key = session ? JSON.stringify([W, session.states, session.graph.edges]) : "";
  if (key && key === svgEl.dataset.key) return lastCounts;
  svgEl.dataset.key = key;
  svgEl.replaceChildren(svg("defs", {},
    svg("marker", { id: "arrow", viewBox: "0 0 10 10", refX: 10, refY: 5, markerWidth: 8,
      markerHeight: 8, markerUnits: "userSpaceOnUse", orient: "auto" },
    svg("path", { d: "M0,0L10,5L0,10z", fill: "#666" }))));
  if (!session) return { nodes: 0, edges: 0, loops: 0 };
  const states = session.states;
  // Taller with more states, and with narrower room, so that the nodes keep apart.
  const H = Math.min(480, Math.max(220, 150 + 30 * states.length * Math.max(1, 440 / W)));
  svgEl.setAttribute("viewBox", `0 0 ${W} ${H}`);
  svgEl.setAttribute("width", W);
  svgEl.setAttribute("height", H);
  const labels = states.map((st) => label(svgEl, st.name));
  const nodes = {};
  const maxRx = Math.max(20, ...labels.map((l) => Math.min(MAX_RX, l.width / 2 + 9)));
  const R = [Math.max(10, W / 2 - maxRx - LOOP - 6), Math.max(10, H / 2 - RY - LOOP - 4)];
  states.forEach((st, i) => {
    const a = (2 * Math.PI * i) / states.length - Math.PI / 2;
    const one = states.length === 1;
    nodes[st.name] = {
      x: W / 2 + (one ? 0 : R[0] * Math.cos(a)), y: H / 2 + (one ? 0 : R[1] * Math.sin(a)),
      rx: Math.min(MAX_RX, Math.max(20, labels[i].width / 2 + 9)), label: labels[i].shown, st,
    };
  });
  const edges = session.graph.edges.filter(([f, t]) => nodes[f] && nodes[t]);
  const pairs = new Set(edges.map(([f, t]) => `${f}\u0000${t}`));
  const layer = svg("g", { class: "edges" });
  const counts = svg("g", { class: "counts" });
  let loops = 0;
  for (const [f, t, total, provided] of edges) {
    const a = nodes[f], b = nodes[t];
    const title = svg("title", {}, `${f} → ${t}: ${total} example(s), ${provided} provided, ` +
      `${total - provided} default`);
    let d, lx, ly;
    if (f === t) {
      loops++;
      // Out of the node, away from the graph's centre.
      let ux = a.x - W / 2, uy = a.y - H / 2;
      const len = Math.hypot(ux, uy) || 1;
      [ux, uy] = len > 1 ? [ux / len, uy / len] : [0, -1];
      const th = Math.atan2(uy, ux);
      const s = boundary(a, Math.cos(th - 0.5), Math.sin(th - 0.5));
      const e = boundary(a, Math.cos(th + 0.5), Math.sin(th + 0.5));
      const reach = Math.hypot(s[0] - a.x, s[1] - a.y) + LOOP;
      const c1 = [a.x + reach * Math.cos(th - 0.6), a.y + reach * Math.sin(th - 0.6)];
      const c2 = [a.x + reach * Math.cos(th + 0.6), a.y + reach * Math.sin(th + 0.6)];
      d = `M${s[0]},${s[1]} C${c1[0]},${c1[1]} ${c2[0]},${c2[1]} ${e[0]},${e[1]}`;
      [lx, ly] = [a.x + (reach - 4) * ux, a.y + (reach - 4) * uy];
    } else {
      // Two states joined both ways get two arcs, one on each side.
      const bend = pairs.has(`${t}\u0000${f}`) ? 18 : 0;
      const mx = (a.x + b.x) / 2, my = (a.y + b.y) / 2;
      const dx = b.x - a.x, dy = b.y - a.y, len = Math.hypot(dx, dy) || 1;
      const cx = mx - (dy / len) * bend * 2, cy = my + (dx / len) * bend * 2;
      const s = boundary(a, cx - a.x, cy - a.y);
      const e = boundary(b, cx - b.x, cy - b.y);
      d = `M${s[0]},${s[1]} Q${cx},${cy} ${e[0]},${e[1]}`;
      [lx, ly] = [0.25 * s[0] + 0.5 * cx + 0.25 * e[0], 0.25 * s[1] + 0.5 * cy + 0.25 * e[1]];
    }
    const width = 1.2 + Math.min(2.5, Math.log2(total) / 2);
    layer.append(svg("path", { class: provided ? "edge" : "edge default", d, "marker-end": "url(#arrow)",
      "stroke-width": width.toFixed(2), dataset: { from: f, to: t, count: total } }, title));
    counts.append(svg("text", { class: "count", x: lx, y: ly + 4, "text-anchor": "middle",
      dataset: { from: f, to: t } }, String(total), title.cloneNode(true)));
  }
  svgEl.append(layer);
  for (const n of Object.values(nodes)) {
    const run = n.st.run ? `runs ${n.st.run}` : n.st.kind;
    svgEl.append(svg("g", { class: "node", dataset: { state: n.st.name } },
      svg("ellipse", { cx: n.x, cy: n.y, rx: n.rx, ry: RY }),
      svg("text", { class: "label", x: n.x, y: n.y + 4, "text-anchor": "middle" }, n.label),
      svg("title", {}, `${n.st.name}: ${run}${n.st.one_shot ? " (one-shot)" : ""}`)));
  }
  svgEl.append(counts);
  lastCounts = { nodes: states.length, edges: edges.length, loops };
  return lastCounts;
}
