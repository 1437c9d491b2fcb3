// Small helpers shared by the trainer's modules: element builders, number formatting, colours.
"use strict";

export const $ = (id) => document.getElementById(id);

const SVG_NS = "http://www.w3.org/2000/svg";

function fill(el, props, children) {
  for (const [k, v] of Object.entries(props || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "text") el.textContent = v;
    else if (k === "class") el.setAttribute("class", v);
    else if (k === "dataset") Object.assign(el.dataset, v);
    else if (k.startsWith("on")) el.addEventListener(k.slice(2), v);
    else el.setAttribute(k, v === true ? "" : String(v));
  }
  for (const c of children.flat()) {
    if (c === undefined || c === null || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

/** An HTML element: h("button", {class: "x", onclick: f}, "text", child, ...). */
export function h(tag, props = {}, ...children) {
  return fill(document.createElement(tag), props, children);
}

/** An SVG element, as h(). */
export function svg(tag, props = {}, ...children) {
  return fill(document.createElementNS(SVG_NS, tag), props, children);
}

/** A feature value for a table cell: whole numbers from 100 up, else two decimals. */
export function fmt(v) {
  if (typeof v !== "number") return String(v);
  return Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(2);
}

// Tableau's 10 colours and a few more: distinct on white, and for most colour-blind readers
// told apart by lightness as well. Grey is kept for "idle" (the start state).
const COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
  "#17becf", "#bcbd22", "#393b79", "#637939", "#843c39", "#7b4173", "#3182bd", "#e6550d"];
export const IDLE = "#9a9a9a";

/** Colours by label, stable for as long as the map lives (one session). */
export class Colours {
  constructor() { this.map = new Map(); }
  of(label) {
    if (label === "start" || label === "idle") return IDLE;
    let c = this.map.get(label);
    if (!c) {
      const i = this.map.size;
      c = i < COLOURS.length ? COLOURS[i] : `hsl(${(i * 137) % 360}, 55%, 45%)`;
      this.map.set(label, c);
    }
    return c;
  }

  /** The order labels were first coloured in (idle first). */
  rank(label) {
    if (label === "start" || label === "idle") return -1;
    const i = [...this.map.keys()].indexOf(label);
    return i < 0 ? this.map.size : i;
  }
}
