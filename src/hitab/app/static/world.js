// The world canvas: what the world's scene() says, in the drawing vocabulary every world shares
// (agents, circles, named points, a caption) with the static facts of its Drawing (agent size,
// camera, what a drag moves, what success means). No world is named here: a domain registered
// by another package is drawn the same way.
"use strict";

import { h, Colours, IDLE } from "./util.js";

const MAX_CONES = 40;      // past this many agents only the trainee's cones are drawn
const PICK_PX = 12;        // a click this close to an agent picks it
const BIN_PX = 4;          // agents whose positions round to the same 4-px cell overlap
const BIG_TEAM = 100;      // past this many agents: no outlines, and only piles of 4 get a count

export class WorldView {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {HTMLElement} legend where the legend is written
   * @param {{select: (i: number) => void, drag: (kind: string, i: number, x: number, y: number) => void}} on
   */
  constructor(canvas, legend, on) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.legend = legend;
    this.on = on;
    this.colours = new Colours();
    this.colourBy = "leaf";
    this.side = canvas.width;
    this.frame = null;
    this.drawing = {};
    this.session = null;
    this.team = null;              // each agent's controller at each level (the "team" message)
    this.pos = { x: [], y: [] };   // canvas positions of the agents as last drawn
    this.drag = null;
    this.lastPick = null;          // {x, y, index}: a second click there picks the next agent
    this.legendKey = "";
    this.countsShown = 0;
    this.stats = {};
    canvas.addEventListener("mousedown", (ev) => this.mousedown(ev));
    canvas.addEventListener("mousemove", () => { if (this.drag) this.drag.moved = true; });
    canvas.addEventListener("mouseup", (ev) => this.mouseup(ev));
  }

  /** A new session: colours start afresh, by the agents' leaf states. */
  setSession(session, drawing) {
    const changed = !this.session || this.session.id !== session.id;
    this.session = session;
    this.drawing = drawing || {};
    if (changed) {
      this.colours = new Colours();
      this.colourBy = "leaf";
      this.legendKey = "";
    }
  }

  /** Size the canvas to `side` CSS pixels, sharp on high-density screens. */
  resize(side) {
    const dpr = window.devicePixelRatio || 1;
    this.side = side;
    this.canvas.style.width = `${side}px`;
    this.canvas.style.height = `${side}px`;
    this.canvas.width = Math.round(side * dpr);
    this.canvas.height = Math.round(side * dpr);
    this.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  }

  // -- coordinates ---------------------------------------------------------------------------

  bounds() { return (this.frame && this.frame.world && this.frame.world.bounds) || [0, 0, 1, 1]; }

  scale() {
    const [x0, y0, x1, y1] = this.bounds();
    return Math.min(this.side / (x1 - x0), this.side / (y1 - y0));
  }

  /** The world's region, centred in the square canvas: [scale, left margin, bottom margin]. */
  fit() {
    const [x0, y0, x1, y1] = this.bounds();
    const k = this.scale();
    return [k, (this.side - (x1 - x0) * k) / 2, (this.side - (y1 - y0) * k) / 2];
  }

  toCanvas(x, y) {
    const [x0, y0] = this.bounds();
    const [k, mx, my] = this.fit();
    return [mx + (x - x0) * k, this.side - my - (y - y0) * k];
  }

  toWorld(cx, cy) {
    const [x0, y0] = this.bounds();
    const [k, mx, my] = this.fit();
    return [x0 + (cx - mx) / k, y0 + (this.side - my - cy) / k];
  }

  // -- what each agent is coloured by ---------------------------------------------------------

  /** The options of the "colour by" menu: the agents' states, and each controller level's. */
  colourOptions() {
    const levels = (this.frame && this.frame.colours && this.frame.colours.levels) || [];
    const out = [["leaf", "agent's leaf state"], ["top", "agent's top state"]];
    levels.forEach((_, k) => out.push([`level${k + 1}`, `level-${k + 1} controller's state`]));
    return out;
  }

  /** Per agent, the label it is coloured by. */
  labels(n) {
    const c = (this.frame && this.frame.colours) || null;
    const out = new Array(n).fill("idle");
    if (!c) return out;
    const m = /^level(\d+)$/.exec(this.colourBy);
    const team = this.team && this.session && this.team.session === this.session.id ? this.team : null;
    const of = m && team ? team.controllers_of[+m[1] - 1] : null;
    if (m && c.levels[+m[1] - 1] && of) {
      const lv = c.levels[+m[1] - 1];
      for (let i = 0; i < n; i++) out[i] = lv.states[lv.current[of[i]]] ?? "idle";
      return out;
    }
    const pick = this.colourBy === "top" ? (p) => p[0] : (p) => p[p.length - 1];
    const names = c.paths.map((p) => (p.length ? pick(p) : "idle"));
    for (let i = 0; i < n; i++) out[i] = names[c.agent[i]] ?? "idle";
    return out;
  }

  // -- drawing --------------------------------------------------------------------------------

  draw(frame) {
    this.frame = frame;
    const ctx = this.ctx;
    ctx.clearRect(0, 0, this.side, this.side);
    if (!frame || !frame.world) return;
    const snap = frame.world;
    const k = this.scale();
    const [bx0, by0, bx1, by1] = this.bounds();
    const [cx0, cy0] = this.toCanvas(bx0, by0);
    const [cx1, cy1] = this.toCanvas(bx1, by1);
    ctx.strokeStyle = "#ccc";
    ctx.lineWidth = 1;
    ctx.strokeRect(cx0, cy1, cx1 - cx0, cy0 - cy1);
    this.drawObjects(snap, k);
    const a = snap.agents || {};
    const n = (a.x || []).length;
    const xs = new Float64Array(n), ys = new Float64Array(n);
    for (let i = 0; i < n; i++) [xs[i], ys[i]] = this.toCanvas(a.x[i], a.y[i]);
    this.pos = { x: xs, y: ys };
    const hs = a.heading || [];
    const size = Math.max(7, Math.min(30, (this.drawing.agent_size || 1) * k));
    const mine = this.traineeAgents(n);
    const cones = this.drawCones(xs, ys, hs, mine, k);
    const halos = this.drawHalos(xs, ys, mine, size);
    const labels = this.labels(n);
    const byLabel = new Map();
    for (let i = 0; i < n; i++) {
      const list = byLabel.get(labels[i]);
      if (list) list.push(i); else byLabel.set(labels[i], [i]);
    }
    // One path and one fill per agent, by colour: on a software-rendered canvas a path of
    // hundreds of darts fills slower than the darts one by one. Outlines, which tell agents on
    // one spot apart, cost as much again: a big team gets counts on its piles instead.
    const outline = n <= BIG_TEAM;
    const counts = new Map();
    ctx.strokeStyle = "rgba(0,0,0,0.7)";
    ctx.lineWidth = 1;
    for (const [label, idx] of byLabel) {
      counts.set(label, idx.length);
      ctx.fillStyle = this.colours.of(label);
      for (const i of idx) {
        ctx.beginPath();
        this.agentPath(ctx, xs[i], ys[i], hs.length ? hs[i] : null, size);
        ctx.fill();
        if (outline) ctx.stroke();
      }
    }
    // The trainee's agents once more, on top: another agent on the same spot must not hide it.
    for (const i of mine) {
      ctx.beginPath();
      this.agentPath(ctx, xs[i], ys[i], hs.length ? hs[i] : null, size);
      ctx.fillStyle = this.colours.of(labels[i]);
      ctx.fill();
      ctx.stroke();
    }
    const success = this.drawSuccess(a.success, xs, ys, size);
    const badges = this.drawOverlaps(xs, ys, size);
    if (!frame.level && frame.trainee != null && frame.trainee < n) {
      ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(xs[frame.trainee], ys[frame.trainee], size * 0.75 + 4, 0, 2 * Math.PI); ctx.stroke();
      ctx.lineWidth = 1;
    }
    ctx.fillStyle = "#333";
    ctx.font = "12px system-ui, sans-serif";
    ctx.fillText(`t=${frame.t}` + (snap.caption ? "   " + snap.caption : ""), 6, 14);
    this.stats = {
      agents: n, shape: hs.length ? "oriented" : "round", cones, halos, success: success.n,
      badges, colourBy: this.colourBy, legend: [...counts.keys()],
    };
    this.writeLegend(counts, { n, mine, cones, success });
  }

  drawObjects(snap, k) {
    const ctx = this.ctx;
    ctx.font = "11px system-ui, sans-serif";
    for (const o of snap.objects || []) {
      const [x, y] = this.toCanvas(o.x, o.y);
      ctx.beginPath();
      ctx.arc(x, y, Math.max(2, (o.r || 0.5) * k), 0, 2 * Math.PI);
      ctx.fillStyle = o.color || "rgba(120,120,120,0.35)";
      ctx.fill();
      if (o.label !== undefined && o.label !== "") {
        ctx.fillStyle = "#333";
        ctx.fillText(String(o.label), x + 3, y - 3);
      }
    }
    for (const [name, p] of Object.entries(snap.targets || {})) {
      if (!Array.isArray(p)) continue;
      const [x, y] = this.toCanvas(p[0], p[1]);
      ctx.strokeStyle = "#c00"; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(x - 5, y - 5); ctx.lineTo(x + 5, y + 5); ctx.moveTo(x + 5, y - 5); ctx.lineTo(x - 5, y + 5); ctx.stroke();
      ctx.fillStyle = "#c00"; ctx.fillText(name, x + 7, y + 4);
      ctx.lineWidth = 1;
    }
  }

  /** The agents the trainee is (an agent) or commands (a controller, when the server sends
   * them: up to 125). */
  traineeAgents(n) {
    const f = this.frame;
    if (f.level) return (f.group || []).filter((i) => i < n);
    return f.trainee != null && f.trainee < n ? [f.trainee] : [];
  }

  drawCones(xs, ys, hs, mine, k) {
    const cam = this.drawing.camera;
    if (!cam || !hs.length) return 0;
    const who = xs.length <= MAX_CONES ? [...xs.keys()] : mine;
    const ctx = this.ctx;
    const r = cam.range * k;
    for (const i of who) {
      // Canvas y grows downwards: a world heading h points at canvas angle -h.
      ctx.beginPath();
      ctx.moveTo(xs[i], ys[i]);
      ctx.arc(xs[i], ys[i], r, -hs[i] - cam.fov / 2, -hs[i] + cam.fov / 2);
      ctx.closePath();
      ctx.fillStyle = mine.includes(i) ? "rgba(255,190,0,0.18)" : "rgba(120,120,200,0.10)";
      ctx.fill();
      ctx.strokeStyle = mine.includes(i) ? "rgba(200,140,0,0.6)" : "rgba(120,120,200,0.35)";
      ctx.stroke();
    }
    return who.length;
  }

  drawHalos(xs, ys, mine, size) {
    const ctx = this.ctx;
    ctx.fillStyle = "rgba(255,205,0,0.45)";
    for (const i of mine) {
      ctx.beginPath(); ctx.arc(xs[i], ys[i], size * 0.75 + 6, 0, 2 * Math.PI); ctx.fill();
    }
    return mine.length;
  }

  /** An agent's outline, added to `path` (a canvas context or a Path2D): a dart pointing along
   * its heading, or a disc when the world gives no heading. */
  agentPath(path, x, y, heading, size) {
    if (heading === null) {
      path.moveTo(x + size / 2, y);
      path.arc(x, y, size / 2, 0, 2 * Math.PI);
      return;
    }
    const c = Math.cos(heading), s = -Math.sin(heading);   // canvas y grows downwards
    const L = size * 0.6, W = size * 0.4;
    path.moveTo(x + L * c, y + L * s);                       // nose
    path.lineTo(x - L * c - W * s, y - L * s + W * c);       // left tail
    path.lineTo(x - 0.45 * L * c, y - 0.45 * L * s);         // notch
    path.lineTo(x - L * c + W * s, y - L * s - W * c);       // right tail
    path.lineTo(x + L * c, y + L * s);                       // back to the nose (closes it)
  }

  drawSuccess(success, xs, ys, size) {
    if (!Array.isArray(success)) return { n: 0, of: 0 };
    const ctx = this.ctx;
    let count = 0;
    ctx.strokeStyle = "#0a0"; ctx.lineWidth = 2.5;
    for (let i = 0; i < success.length && i < xs.length; i++) {
      if (!success[i]) continue;
      count++;
      const x = xs[i] + size * 0.6, y = ys[i] - size * 0.6;   // a tick above the agent
      ctx.beginPath(); ctx.moveTo(x - 5, y); ctx.lineTo(x - 1, y + 4); ctx.lineTo(x + 6, y - 5); ctx.stroke();
    }
    ctx.lineWidth = 1;
    return { n: count, of: success.length };
  }

  /** A badge with the count where several agents stand on one spot. */
  drawOverlaps(xs, ys, size) {
    const key = (i) => Math.round(xs[i] / BIN_PX) * 65536 + Math.round(ys[i] / BIN_PX);
    const bins = new Map();
    for (let i = 0; i < xs.length; i++) {
      const k = key(i);
      const b = bins.get(k);
      if (b) b.n++; else bins.set(k, { n: 1, i });
    }
    const ctx = this.ctx;
    let badges = 0;
    ctx.font = "bold 9px system-ui, sans-serif";
    // In a big team, agents crowd on boxes by the dozen: only the piles are counted there.
    const least = xs.length > BIG_TEAM ? 4 : 2;
    this.leastBadge = least;
    for (const { n, i } of bins.values()) {
      if (n < least) continue;
      badges++;
      const text = `×${n}`;
      const w = ctx.measureText(text).width + 4;
      const x = xs[i] + size * 0.45, y = ys[i] + size * 0.3;
      ctx.fillStyle = "rgba(0,0,0,0.6)";
      ctx.fillRect(x, y, w, 11);
      ctx.fillStyle = "#fff";
      ctx.fillText(text, x + 2, y + 9);
    }
    return badges;
  }

  /** The legend: rebuilt when what it lists changes, else only its counts are rewritten (a
   * big team changes its counts every frame, and rebuilding costs a layout each time). */
  writeLegend(counts, facts) {
    const d = this.drawing;
    // In colour order, so entries keep their places while their counts change.
    const labels = [...counts.keys()].sort((p, q) => this.colours.rank(p) - this.colours.rank(q));
    const extra = [];
    if (facts.mine.length) {
      extra.push(["halo", this.frame.level
        ? `the trainee's ${facts.mine.length} agents (level-${this.frame.level} controller ${this.frame.trainee})`
        : `the trainee (agent ${this.frame.trainee}); click an agent to train it`]);
    } else if (this.frame.level) {
      const under = (this.session && this.session.structure || "").split("x").reduce((p, q) => p * (+q || 1), 1);
      extra.push(["halo", `the trainee: level-${this.frame.level} controller ${this.frame.trainee}, over ${under} agents (too many to ring)`]);
    }
    if (facts.cones) {
      const deg = Math.round((d.camera.fov * 180) / Math.PI);
      extra.push(["cone", `camera view: ${deg}°, ${d.camera.range} units` + (facts.cones < facts.n ? " (the trainee's)" : "")]);
    }
    if (d.success && facts.success.of) extra.push(["tick", `${d.success}: ${facts.success.n} of ${facts.success.of}`]);
    if (this.stats.badges) {
      const what = this.leastBadge > 2 ? `${this.leastBadge} or more agents` : "agents";
      extra.push(["badge", `${what} on one spot (click again to pick the next)`]);
    }
    const key = JSON.stringify([this.colourBy, labels, extra, this.colourOptions()]);
    if (key === this.legendKey) {
      // Counts at most four times a second: each rewrite costs the page a layout.
      const now = performance.now();
      if (now - this.countsShown < 250) return;
      this.countsShown = now;
      for (const el of this.legend.querySelectorAll(".entry[data-label] .count")) {
        const text = String(counts.get(el.parentElement.dataset.label));
        if (el.textContent !== text) el.textContent = text;
      }
      return;
    }
    this.legendKey = key;
    const menu = h("select", { id: "colourby", title: "what the agents' colour shows",
      onchange: (ev) => { this.colourBy = ev.target.value; this.draw(this.frame); } },
    this.colourOptions().map(([v, text]) => h("option", { value: v, selected: v === this.colourBy }, text)));
    const items = labels.map((label) => h("span", { class: "entry", dataset: { label } },
      h("i", { class: "swatch", style: `background:${label === "idle" ? IDLE : this.colours.of(label)}` }),
      `${label} `, h("span", { class: "count" }, String(counts.get(label)))));
    const symbols = extra.map(([kind, text]) => h("span", { class: `entry symbol ${kind}` }, h("i", { class: `mark ${kind}` }), text));
    this.legend.replaceChildren(h("label", {}, "colour: ", menu), ...items, h("br"), ...symbols);
  }

  /** Where agent `i` was last drawn, in CSS pixels of the canvas. */
  agentAt(i) { return [this.pos.x[i], this.pos.y[i]]; }

  // -- picking and dragging ------------------------------------------------------------------

  point(ev) {
    const r = this.canvas.getBoundingClientRect();
    return [ev.clientX - r.left, ev.clientY - r.top];
  }

  /** The agent a click at (cx, cy) picks: the nearest, or, clicking again on a spot where
   * several overlap, the next of them. */
  pick(cx, cy) {
    const { x, y } = this.pos;
    const near = [];
    for (let i = 0; i < x.length; i++) {
      const d = Math.hypot(x[i] - cx, y[i] - cy);
      if (d < PICK_PX) near.push([d, i]);
    }
    if (!near.length) return -1;
    near.sort((p, q) => p[0] - q[0] || p[1] - q[1]);
    const last = this.lastPick;
    let index = near[0][1];
    if (last && Math.hypot(last.x - cx, last.y - cy) < 4) {
      const ids = near.map((p) => p[1]).sort((p, q) => p - q);
      const at = ids.indexOf(last.index);
      if (at >= 0) index = ids[(at + 1) % ids.length];
    }
    this.lastPick = { x: cx, y: cy, index };
    return index;
  }

  mousedown(ev) {
    if (!this.frame || !this.frame.world) return;
    const [cx, cy] = this.point(ev);
    const objects = this.frame.world.objects || [];
    let oi = -1, od = Infinity;
    objects.forEach((o, i) => {
      const [x, y] = this.toCanvas(o.x, o.y);
      const d = Math.hypot(x - cx, y - cy);
      if (d < od) { od = d; oi = i; }
    });
    const movable = !!this.drawing.draggable && oi >= 0 && od < 25;
    const ai = this.pick(cx, cy);
    const ad = ai >= 0 ? Math.hypot(this.pos.x[ai] - cx, this.pos.y[ai] - cy) : Infinity;
    if (ai >= 0 && (!movable || ad <= od)) this.drag = { kind: "agent", index: ai, moved: false };
    else if (movable) this.drag = { kind: "object", index: oi, moved: false };
    else this.drag = null;
  }

  mouseup(ev) {
    const drag = this.drag;
    this.drag = null;
    if (!drag || !this.frame) return;
    const [x, y] = this.toWorld(...this.point(ev));
    if (drag.moved) this.on.drag(drag.kind, drag.index, x, y);
    else if (drag.kind === "agent") this.on.select(drag.index);
  }
}

/** The hint under the canvas, from what the world's drawing says can be dragged. */
export function worldHint(drawing, level) {
  const what = drawing && drawing.draggable ? `agents or a ${drawing.draggable}` : "agents";
  const who = level ? "Click an agent to train its controller" : "Click an agent to train it";
  return `${who}; drag ${what} to set up a situation.`;
}
