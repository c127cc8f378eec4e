/* blocksim serve: the page. One websocket to the server (engine/serve/app.py); the diagram
   drawn as SVG from the scene the server sends, the recorded signals plotted with uPlot
   (static/vendor/uplot, MIT), x-y figures and a study's plots on a canvas of our own.
   Everything the page holds is in window.bsk (the tests read it there). */
"use strict";

const bsk = window.bsk = {
  kind: null, client: null, connected: false, scene: null, fields: [], values: {},
  level: "", selected: null, run: null, runs: 0, errors: null, panes: [], assign: {},
  figure: null, figureName: null, study: null, studyView: null, timing: [], req: 0,
  pending: null, reloads: 0,
};

const COLORS = { sources: "#d6e6f7", math: "#eeeeee", continuous: "#fbf1c7",
  discrete: "#e6dcf5", delay: "#fde3cc", sinks: "#d9f0d3", nonlinear: "#f7d6e6",
  clock: "#f9c9c3", subsystem: "#fff3d6", port: "#ffffff", friction: "#f7e1d6" };
const LINE_COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
  "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"];

const $ = (sel) => document.querySelector(sel);
function el(tag, attrs, ...kids) {
  const svg = ["svg", "g", "rect", "text", "path", "circle", "line", "defs", "marker",
    "polygon", "title", "tspan"].includes(tag);
  const e = svg ? document.createElementNS("http://www.w3.org/2000/svg", tag)
                : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k === "text") e.textContent = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? "" : v);
  }
  for (const k of kids) if (k !== null && k !== undefined)
    e.append(typeof k === "string" ? document.createTextNode(k) : k);
  return e;
}
function fmt(v) {
  if (v === null || v === undefined) return "";
  if (typeof v === "number") {
    if (v === 0) return "0";
    const a = Math.abs(v);
    return (a >= 1e5 || a < 1e-3) ? v.toExponential(4).replace(/\.?0+e/, "e")
                                   : String(+v.toPrecision(6));
  }
  if (Array.isArray(v)) return "[" + v.map(fmt).join(", ") + "]";
  return String(v);
}
function ms(s) { return (1000 * s).toFixed(1) + " ms"; }

/* ---- the connection ------------------------------------------------------------------ */
const token = new URLSearchParams(location.search).get("token") || "";
let ws = null;
function connect() {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  ws = new WebSocket(`${proto}://${location.host}/ws?token=${encodeURIComponent(token)}`);
  ws.binaryType = "arraybuffer";
  ws.onopen = () => { bsk.connected = true; $("#conn").textContent = ""; };
  ws.onclose = () => {
    bsk.connected = false;
    $("#conn").textContent = "disconnected: retrying";
    setTimeout(connect, 1000);
  };
  ws.onmessage = (ev) => {
    bsk.arrived = performance.now();
    if (typeof ev.data === "string") onMessage(JSON.parse(ev.data));
    else onFrame(decode(ev.data));
  };
}
function send(msg) { if (ws && ws.readyState === 1) ws.send(JSON.stringify(msg)); }

function decode(buf) {
  const n = new DataView(buf).getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 4, n)));
  let off = 4 + n; off += (8 - off % 8) % 8;
  const arrays = header.arrays.map((len) => {
    const a = new Float64Array(buf, off, len); off += 8 * len; return a; });
  return { header, arrays };
}

function onMessage(m) {
  if (m.type === "hello") {
    bsk.kind = m.kind; bsk.client = m.client;
    $("#file").textContent = m.file;
    document.title = `blocksim serve: ${m.file}`;
  } else if (m.type === "scene") { onScene(m); }
  else if (m.type === "study") { onStudy(m); }
  else if (m.type === "error") { onError(m); }
  else if (m.type === "values") { bsk.values = m.values; renderFields(); }
  else if (m.type === "status") {
    if (m.running) setStatus("running", "running");
  }
}
function onFrame(f) {
  if (f.header.type === "run") onRun(f);
  else if (f.header.type === "figure") onFigure(f);
}

function setStatus(cls, text) {
  const s = $("#status"); s.className = "pill " + cls; s.textContent = text;
}

/* ---- errors -------------------------------------------------------------------------- */
function onError(m) {
  bsk.errors = m;
  const box = $("#errors");
  box.replaceChildren();
  const what = { load: "The diagram does not load", values: "These values are refused",
                 run: "The run failed" }[m.during] || "Problem";
  box.append(el("h2", { text: `${what} (the page keeps the last good diagram and run; ` +
    (m.during === "load" ? "it reloads when the file is saved" : "change the value") + ")" }));
  for (const p of m.problems) {
    box.append(el("div", { class: "problem", "data-block": p.block || "", text: p.text,
      onclick: () => { if (p.block) selectBlock(p.block, true); } }));
  }
  box.hidden = false;
  setStatus("error", "error");
  if (m.during === "load") document.querySelectorAll("#diagram-view > section")
    .forEach((s) => s.classList.add("stale"));
  for (const f of document.querySelectorAll(".field")) f.classList.remove("bad");
  if (m.during === "values") for (const p of m.problems) markBadField(p);
  markBlamed(m.problems.map((p) => p.block).filter(Boolean));
}
function clearErrors() {
  if (!bsk.errors && $("#errors").hidden) return;
  bsk.errors = null;
  $("#errors").hidden = true;
  document.querySelectorAll(".stale").forEach((s) => s.classList.remove("stale"));
  for (const f of document.querySelectorAll(".field")) f.classList.remove("bad");
  markBlamed([]);
}
function markBadField(p) {
  const blk = bsk.scene && bsk.scene.blocks[p.block];
  for (const f of bsk.fields) {
    if (!(f.name in bsk.values)) continue;
    if (!blk || f.uses.some((u) => u.startsWith(p.block + ".")))
      document.querySelector(`.field[data-name="${f.name}"]`)?.classList.add("bad");
  }
}

/* ---- the diagram --------------------------------------------------------------------- */
function onScene(m) {
  bsk.reloads += 1;
  bsk.scene = m.scene; bsk.fields = m.fields; bsk.values = m.values;
  bsk.figures = m.figures; bsk.signals = m.signals; bsk.watched = m.watched;
  $("#diagram-view").hidden = false; $("#study-view").hidden = true;
  $("#title").textContent = m.scene.title || "blocksim";
  $("#file").textContent = m.file;
  $("#file").title = "watched: " + m.watched.join(", ");
  clearErrors();
  if (!(bsk.level in m.scene.levels)) bsk.level = "";
  drawLevel(bsk.level, true);
  renderFields(true);
  if (bsk.selected && m.scene.blocks[bsk.selected]) showBlock(bsk.selected);
  else if (bsk.selected && !m.scene.blocks[bsk.selected]) { bsk.selected = null; }
  renderFigureList();
}

let view = null;             // the SVG's viewBox
function drawLevel(level, keepView) {
  const lv = bsk.scene.levels[level];
  const svg = $("#diagram");
  const prev = bsk.level === level && keepView ? view : null;
  bsk.level = level;
  svg.replaceChildren();
  svg.append(el("defs", {},
    el("marker", { id: "arrow", viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 7,
      markerHeight: 7, orient: "auto-start-reverse" }, el("path", { d: "M0,0 L10,5 L0,10 z",
      fill: "#222" })),
    el("marker", { id: "arrow-ev", viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 7,
      markerHeight: 7, orient: "auto-start-reverse" }, el("path", { d: "M0,0 L10,5 L0,10 z",
      fill: "#d62728" }))));
  const root = el("g", { id: "viewport" });
  svg.append(root);
  const nodes = Object.fromEntries(lv.nodes.map((n) => [n.id, n]));
  const portAt = (n, kind, port) => {
    const list = n[kind]; const k = Math.max(0, list.indexOf(port)); const m = list.length || 1;
    if (kind === "inputs") return [n.x, n.y + n.h * (k + 1) / (m + 1)];
    if (kind === "outputs") return [n.x + n.w, n.y + n.h * (k + 1) / (m + 1)];
    if (kind === "event_inputs") return [n.x + n.w * (k + 1) / (m + 1), n.y];
    return [n.x + n.w * (k + 1) / (m + 1), n.y + n.h];
  };
  const bottom = Math.max(...lv.nodes.map((n) => n.y + n.h));
  let nback = 0;
  const links = el("g", { class: "links" });
  for (const lk of lv.links) {
    const s = nodes[lk.src], d = nodes[lk.dst];
    const a = portAt(s, lk.event ? "event_outputs" : "outputs", lk.sport);
    const z = portAt(d, lk.event ? "event_inputs" : "inputs", lk.dport);
    let path;
    if (lk.event) {
      const dy = Math.max(30, Math.abs(z[1] - a[1]) / 2);
      path = `M${a[0]},${a[1]} C${a[0]},${a[1] + dy} ${z[0]},${z[1] - dy} ${z[0]},${z[1]}`;
    } else if (lk.back) {
      const yb = bottom + 18 + 9 * (nback++);
      path = `M${a[0]},${a[1]} H${a[0] + 14} V${yb} H${z[0] - 14} V${z[1]} H${z[0]}`;
    } else {
      const dx = Math.max(24, Math.abs(z[0] - a[0]) / 2);
      path = `M${a[0]},${a[1]} C${a[0] + dx},${a[1]} ${z[0] - dx},${z[1]} ${z[0]},${z[1]}`;
    }
    links.append(el("path", { d: path, class: "link" + (lk.event ? " event" : ""),
      "marker-end": lk.event ? "url(#arrow-ev)" : "url(#arrow)",
      "data-src": `${lk.src}.${lk.sport}`, "data-dst": `${lk.dst}.${lk.dport}` },
      el("title", { text: `${lk.leaf_src} \u2192 ${lk.leaf_dst}` +
        (lk.event ? " (activation)" : "") })));
  }
  root.append(links);
  for (const n of lv.nodes) {
    const g = el("g", { class: `node ${n.kind}`, "data-id": n.id,
      "data-name": n.kind === "block" ? n.id : null, "data-type": n.type,
      onclick: (ev) => { ev.stopPropagation(); onNodeClick(n); },
      ondblclick: (ev) => { ev.stopPropagation(); if (n.kind === "subsystem") openLevel(n.id); } });
    g.append(el("rect", { class: "box", x: n.x, y: n.y, width: n.w, height: n.h, rx: 5,
      fill: COLORS[n.clock ? "clock" : n.category] || "#fff" }));
    const cy = n.y + n.h / 2;
    g.append(el("text", { class: "name", x: n.x + n.w / 2, y: cy - 1, text: n.label }));
    g.append(el("text", { class: "type", x: n.x + n.w / 2, y: cy + 12,
      text: n.kind === "subsystem" ? `${n.type} \u25b8` : n.type }));
    for (const p of n.inputs) {
      const [px, py] = portAt(n, "inputs", p);
      g.append(el("polygon", { points: `${px},${py - 4} ${px + 5},${py} ${px},${py + 4}`,
        fill: "#1f4e9c" }));
      g.append(el("text", { class: "port", x: px + 7, y: py + 3, text: p }));
    }
    for (const p of n.outputs) {
      const [px, py] = portAt(n, "outputs", p);
      g.append(el("polygon", { points: `${px},${py - 4} ${px + 5},${py} ${px},${py + 4}`,
        fill: "#1f4e9c" }));
      g.append(el("text", { class: "port", x: px - 3, y: py + 3, "text-anchor": "end",
        text: p }));
    }
    for (const [kind, dy] of [["event_inputs", 0], ["event_outputs", 0]]) {
      for (const p of n[kind]) {
        const [px, py] = portAt(n, kind, p);
        g.append(el("polygon", { points: `${px - 4},${py - 5 + dy} ${px + 4},${py - 5 + dy} ` +
          `${px},${py + 1 + dy}`, fill: "#d62728" }, el("title", { text: p })));
      }
    }
    if (n.clock) {
      const cx = n.x + n.w - 12, cyy = n.y + 12;
      g.append(el("circle", { cx, cy: cyy, r: 7, fill: "#fff", stroke: "#d62728" }));
      g.append(el("path", { d: `M${cx},${cyy} V${cyy - 5} M${cx},${cyy} H${cx + 4}`,
        stroke: "#d62728", fill: "none" }));
    }
    g.append(el("title", { text: `${n.id} (${n.type})` }));
    root.append(g);
  }
  view = prev || { x: 0, y: 0, w: Math.max(lv.width, 200), h: Math.max(lv.height, 120) };
  if (lv.links.some((l) => l.back)) view.h = Math.max(view.h, bottom + 30 + 9 * nback);
  if (!prev) {        // the pane as tall as the drawing needs at this width (within limits)
    const w = svg.clientWidth || 800;
    svg.style.height = Math.round(Math.min(640, Math.max(240, w * view.h / view.w))) + "px";
  }
  if (!prev) bsk.fitted = { ...view };
  applyView();
  renderCrumbs();
  if (bsk.selected) markSelected(bsk.selected);
  if (bsk.errors) markBlamed(bsk.errors.problems.map((p) => p.block).filter(Boolean));
}
function applyView() {
  $("#diagram").setAttribute("viewBox", `${view.x} ${view.y} ${view.w} ${view.h}`);
}
function renderCrumbs() {
  const c = $("#crumbs"); c.replaceChildren();
  const parts = bsk.level ? bsk.level.split(".") : [];
  c.append(el("a", { text: bsk.scene.title || "diagram", onclick: () => openLevel("") }));
  parts.forEach((p, i) => {
    const id = parts.slice(0, i + 1).join(".");
    c.append(" \u203a ", el("a", { text: p, onclick: () => openLevel(id) }));
  });
}
function openLevel(id) { drawLevel(id, false); }
function onNodeClick(n) {
  if (n.kind === "block") selectBlock(n.id, false);
  else if (n.kind === "subsystem") showSubsystem(n);
}
function markSelected(name) {
  document.querySelectorAll("g.node.selected").forEach((g) => g.classList.remove("selected"));
  document.querySelector(`g.node[data-id="${CSS.escape(name)}"]`)?.classList.add("selected");
}
function markBlamed(names) {
  document.querySelectorAll("g.node.blamed").forEach((g) => g.classList.remove("blamed"));
  for (const name of names) {
    // the block, or the subsystem box that holds it at this level
    let id = name;
    while (id && !document.querySelector(`g.node[data-id="${CSS.escape(id)}"]`))
      id = id.includes(".") ? id.slice(0, id.lastIndexOf(".")) : "";
    if (id) document.querySelector(`g.node[data-id="${CSS.escape(id)}"]`).classList.add("blamed");
  }
}
function selectBlock(name, reveal) {
  if (!bsk.scene || !bsk.scene.blocks[name]) return;
  const level = name.includes(".") ? name.slice(0, name.lastIndexOf(".")) : "";
  if (reveal && level !== bsk.level && level in bsk.scene.levels) drawLevel(level, false);
  bsk.selected = name;
  markSelected(name);
  showBlock(name);
}

(function panZoom() {
  const svg = $("#diagram");
  let drag = null;
  svg.addEventListener("mousedown", (ev) => {
    drag = { x: ev.clientX, y: ev.clientY, v: { ...view } }; svg.classList.add("dragging"); });
  window.addEventListener("mouseup", () => { drag = null; svg.classList.remove("dragging"); });
  window.addEventListener("mousemove", (ev) => {
    if (!drag || !view) return;
    const r = svg.getBoundingClientRect();
    const k = Math.max(view.w / r.width, view.h / r.height);
    view.x = drag.v.x - (ev.clientX - drag.x) * k;
    view.y = drag.v.y - (ev.clientY - drag.y) * k;
    applyView();
  });
  svg.addEventListener("wheel", (ev) => {
    if (!view) return;
    ev.preventDefault();
    const r = svg.getBoundingClientRect();
    const k = Math.max(view.w / r.width, view.h / r.height);
    // the point under the cursor stays put (xMidYMid meet: the drawing is centred)
    const cx = view.x + view.w / 2 + (ev.clientX - r.left - r.width / 2) * k;
    const cy = view.y + view.h / 2 + (ev.clientY - r.top - r.height / 2) * k;
    const f = ev.deltaY > 0 ? 1.15 : 1 / 1.15;
    view = { x: cx - (cx - view.x) * f, y: cy - (cy - view.y) * f, w: view.w * f, h: view.h * f };
    applyView();
  }, { passive: false });
  $("#fit").onclick = () => { view = { ...bsk.fitted }; applyView(); };
})();

/* ---- a block's parameters ------------------------------------------------------------ */
function showBlock(name) {
  const b = bsk.scene.blocks[name];
  const vals = (bsk.run && bsk.run.header.blocks[name]) || {};
  const panel = $("#block-panel");
  panel.replaceChildren();
  panel.dataset.block = name;
  panel.dataset.values = JSON.stringify(vals);
  panel.append(el("h2", {}, name + " ", el("span", { class: "type", text: b.type })));
  panel.append(el("div", { class: "muted", text: `${b.file}${b.line ? ":" + b.line : ""}` +
    (b.plugin ? ` (plugin ${b.plugin})` : "") }));
  const tbl = el("table", {}, el("tr", {}, el("th", { text: "parameter" }),
    el("th", { text: "as written" }), el("th", { text: "value" }), el("th", { text: "unit" })));
  for (const p of b.params) {
    const v = p.name in vals ? vals[p.name] : p.value;
    tbl.append(el("tr", { "data-param": p.name, title: p.doc + (p.bounds ? ` (${p.bounds})` : "") },
      el("td", { class: "pname", text: p.name }),
      el("td", { class: "text", text: p.text === null ? "(default)" : p.text }),
      el("td", { class: "value", text: fmt(v) }),
      el("td", { class: "unit", text: p.unit })));
    tbl.append(el("tr", { class: "doc" }, el("td", {}), el("td", { colspan: 3, class: "muted",
      text: p.doc + (p.bounds ? ` (${p.bounds})` : "") })));
  }
  panel.append(tbl);
  const io = (label, list) => list.length ? el("div", { class: "muted",
    text: `${label}: ${list.join(", ")}` }) : null;
  panel.append(...[io("inputs", b.inputs), io("outputs", b.outputs),
    io("event inputs", b.event_inputs), io("event outputs", b.event_outputs)].filter(Boolean));
  panel.append(el("details", {}, el("summary", { text: `blocksim blocks ${b.type}` }),
    el("pre", { class: "doc", text: bsk.scene.docs[b.type] || "" })));
}
function showSubsystem(n) {
  const s = bsk.scene.subsystems[n.id] || {};
  const panel = $("#block-panel");
  panel.replaceChildren(
    el("h2", {}, n.id + " ", el("span", { class: "type", text: `subsystem ${n.type}` })),
    el("div", { class: "muted", text: `${s.file || ""}` +
      (s.used_at ? ` (used at ${s.used_at[0]}:${s.used_at[1]})` : "") }),
    el("p", {}, el("button", { text: "open", onclick: () => openLevel(n.id) })));
  panel.dataset.block = n.id;
  document.querySelectorAll("g.node.selected").forEach((g) => g.classList.remove("selected"));
  document.querySelector(`g.node[data-id="${CSS.escape(n.id)}"]`)?.classList.add("selected");
}

/* ---- the context's fields ------------------------------------------------------------ */
function renderFields(rebuild) {
  // the rows are made again only for a new scene; otherwise each follows the server's
  // value (a field being typed in keeps its text: updateField)
  const box = $("#fields");
  if (rebuild || box.children.length !== bsk.fields.length) {
    box.replaceChildren(...bsk.fields.map(fieldRow));
    return;
  }
  for (const row of box.children) updateField(row);
}
function currentText(f) { return f.name in bsk.values ? bsk.values[f.name] : f.text; }
function fieldRow(f) {
  const row = el("div", { class: "field", "data-name": f.name });
  const input = el("input", { type: "text", value: currentText(f), spellcheck: "false",
    title: `file: ${f.file_text}${f.line ? " (line " + f.line + ")" : ""}` });
  input.addEventListener("keydown", (ev) => { if (ev.key === "Enter") input.blur(); });
  input.addEventListener("change", () => setValue(f.name, input.value));
  row.append(el("span", { class: "name", text: f.name,
    title: f.uses.length ? "used by " + f.uses.join(", ") : "not used by a block's parameter" }),
    input);
  if (f.numeric) {
    const step = f.integer ? 1 : (f.max - f.min) / 200;
    const slider = el("input", { type: "range", min: f.min, max: f.max, step,
      value: Number(currentText(f)) });
    slider.addEventListener("input", () => {
      let v = Number(slider.value);
      if (f.strict_min && v <= f.min) v = f.min + step;
      input.value = String(+v.toPrecision(12));
      setValue(f.name, input.value);
    });
    row.append(slider);
  } else row.append(el("span", { class: "muted", text: f.expression ? "expression" : "" }));
  row.append(el("button", { text: "\u00d7", title: "back to the file's value",
    onclick: () => setValue(f.name, null) }));
  row.append(el("span", { class: "unit muted", text: (f.unit ? `[${f.unit}] ` : "") +
    (f.numeric ? `${fmt(f.min)} \u2026 ${fmt(f.max)}` : "") }));
  updateField(row);
  return row;
}
function updateField(row) {
  const f = bsk.fields.find((x) => x.name === row.dataset.name);
  if (!f) return;
  const text = currentText(f);
  const input = row.querySelector("input[type=text]");
  if (document.activeElement !== input && input.value !== text) input.value = text;
  const slider = row.querySelector("input[type=range]");
  if (slider && document.activeElement !== slider && isFinite(Number(text)) &&
      Number(slider.value) !== Number(text)) slider.value = Number(text);
  row.classList.toggle("changed", f.name in bsk.values);
}
function setValue(name, text) {
  bsk.req += 1;
  if (text === null) delete bsk.values[name]; else bsk.values[name] = text;
  bsk.pending = { req: bsk.req, t0: performance.now(), name, text };
  send({ type: "set", values: { [name]: text }, req: bsk.req });
  const row = document.querySelector(`.field[data-name="${CSS.escape(name)}"]`);
  if (row) updateField(row);
}
$("#reset").onclick = () => {
  bsk.req += 1; bsk.values = {};
  bsk.pending = { req: bsk.req, t0: performance.now() };
  send({ type: "reset", req: bsk.req }); renderFields();
};

/* ---- a run: status and signals ------------------------------------------------------- */
function onRun(f) {
  const h = f.header;
  const cols = {};
  h.columns.forEach((c, i) => { cols[c] = f.arrays[i + 1]; });
  const again = bsk.run && bsk.run.header.seq === h.seq;    // (the same run, other columns)
  bsk.run = { header: h, t: f.arrays[0], cols };
  if (!again) bsk.runs += 1;
  bsk.values = h.values;
  const received = bsk.arrived;
  const handled = performance.now();
  if (!bsk.errors || bsk.errors.during !== "load") clearErrors();
  if (h.error) onError({ during: "run", problems: [h.error] });
  setStatus(h.status === "ok" ? "ok" : "failed",
    h.status === "ok" ? "ok" : `${h.status} at t = ${fmt(h.t_end)}`);
  const st = h.stats;
  $("#runinfo").textContent = `run ${h.seq}: ${ms(h.wall_time)} (${h.how}; ` +
    `${h.solver.engine} engine` +
    `${h.solver.machine_code ? ", " + h.solver.machine_code + " machine code" : ""}); ` +
    `${h.solver.method}: ${st.steps} steps, ${st.rhs_evaluations} f evaluations, ` +
    `${st.events} events, ${st.zero_crossings} zero crossings, ${h.samples} samples` +
    ` (${h.view.points} drawn)` +
    (h.notes.length ? "; " + h.notes.join("; ") : "");
  $("#runinfo").title = JSON.stringify(st, null, 1);
  renderFields();
  if (bsk.selected && bsk.scene && bsk.scene.blocks[bsk.selected] &&
      JSON.stringify(h.blocks[bsk.selected]) !== $("#block-panel").dataset.values)
    showBlock(bsk.selected);
  updatePanes();
  const updated = performance.now();
  const mine = bsk.pending && h.req && h.req[bsk.client] >= bsk.pending.req ? bsk.pending : null;
  if (mine) bsk.pending = null;
  requestAnimationFrame(() => {
    bsk.drawnSeq = h.seq;
    if (mine) bsk.timing.push({ req: mine.req, seq: h.seq, sent: mine.t0, received,
      handled, updated, drawn: performance.now(), wall: h.wall_time });
  });
}

function defaultAssign(cols) {
  const a = {};
  cols.forEach((c, i) => { a[c] = i < 3 ? 1 : i < 6 ? 2 : 0; });
  return a;
}
function renderPicker() {
  const cols = bsk.run.header.all_columns;
  const box = $("#picker"); box.replaceChildren();
  const n = Math.max(0, ...Object.values(bsk.assign)) + 1;
  for (const c of cols) {
    const sel = el("select", { "data-signal": c, title: "the pane this signal is plotted in" },
      el("option", { value: 0, text: "\u2013" }));
    for (let k = 1; k <= n; k++) sel.append(el("option", { value: k, text: `pane ${k}` }));
    sel.value = bsk.assign[c] || 0;
    sel.onchange = () => { bsk.assign[c] = Number(sel.value); compactPanes(); updatePanes(); };
    box.append(el("label", {}, sel, " " + c));
  }
}
function compactPanes() {
  const used = [...new Set(Object.values(bsk.assign).filter((k) => k > 0))].sort((a, b) => a - b);
  for (const c in bsk.assign) bsk.assign[c] = bsk.assign[c] ? used.indexOf(bsk.assign[c]) + 1 : 0;
}
function shown() { return bsk.run.header.all_columns.filter((c) => bsk.assign[c] > 0); }
function paneWidth() { return Math.max(200, Math.round($("#panes").clientWidth || 800)); }
function subscription() { return JSON.stringify([shown(), bsk.window, paneWidth()]); }
function subscribe(now) {
  // what the server sends this page of each run: the panes' columns over the time window
  // they show, reduced to the samples that draw them at this width (engine/serve/live.py,
  // m4); ``now``: the last run again at once
  bsk.subscribed = subscription();
  send({ type: "columns", names: shown(), window: bsk.window, width: paneWidth(),
         send: !!now });
}
function updatePanes() {
  const cols = bsk.run.header.all_columns;
  if (bsk.paneCols !== cols.join("|")) {
    const known = Object.keys(bsk.assign).length && cols.every((c) => c in bsk.assign);
    if (!known) bsk.assign = defaultAssign(cols);
    bsk.paneCols = cols.join("|");
  }
  const missing = shown().some((c) => !(c in bsk.run.cols));
  const other = JSON.stringify(bsk.run.header.view.window) !== JSON.stringify(bsk.window);
  if (subscription() !== bsk.subscribed || missing) subscribe(missing || other);
  if (missing) return renderPicker();
  const key = JSON.stringify([cols, bsk.assign]);
  if (!bsk.panes.length || bsk.paneKey !== key) { bsk.paneKey = key; return buildPanes(); }
  syncing = true;
  for (const p of bsk.panes) {
    p.plot.setData([bsk.run.t, ...p.signals.map((s) => bsk.run.cols[s])], !bsk.window);
    if (bsk.window) p.plot.setScale("x", { min: bsk.window[0], max: bsk.window[1] });
  }
  syncing = false;
}
let syncing = false;
function onZoom(u) {
  // a pane's time axis moved (drag, wheel, pan): the others follow, and the server is
  // asked for the samples of the new window (after the moves stop for 80 ms)
  if (syncing) return;
  syncing = true;
  const { min, max } = u.scales.x;
  const [a, b] = bsk.run.header.t_range;
  bsk.window = min <= a && max >= b ? null : [min, max];
  for (const o of bsk.panes) if (o.plot !== u) o.plot.setScale("x", { min, max });
  syncing = false;
  clearTimeout(bsk.zoomTimer);
  bsk.zoomTimer = setTimeout(() => { if (subscription() !== bsk.subscribed) subscribe(true); },
                             80);
}
function unzoom() {
  bsk.window = null;
  const [a, b] = bsk.run.header.t_range;
  syncing = true;
  for (const o of bsk.panes) o.plot.setScale("x", { min: a, max: b });
  syncing = false;
  if (subscription() !== bsk.subscribed) subscribe(true);
}
function buildPanes() {
  renderPicker();
  for (const p of bsk.panes) p.plot.destroy();
  bsk.panes = [];
  const box = $("#panes"); box.replaceChildren();
  const n = Math.max(0, ...Object.values(bsk.assign));
  const width = box.clientWidth || 800;
  syncing = true;
  for (let k = 1; k <= n; k++) {
    const signals = bsk.run.header.all_columns.filter((c) => bsk.assign[c] === k);
    if (!signals.length) continue;
    const div = el("div", { class: "pane", "data-pane": k });
    box.append(div);
    const pane = { k, signals };
    const opts = {
      width, height: 200, scales: { x: { time: false } },
      series: [{ label: "t [s]", value: (u, v) => v === null ? "" : fmt(v) },
        ...signals.map((s, i) => ({ label: s, stroke: LINE_COLORS[i % LINE_COLORS.length],
          width: 1, value: (u, v) => v === null ? "" : fmt(v) }))],
      axes: [{ label: "t [s]", size: 36 }, { size: 60 }],
      cursor: { sync: { key: "bsk-signals" }, drag: { x: true, y: false } },
      legend: { live: true },
      hooks: { setScale: [(u, key) => { if (key === "x") onZoom(u); }] },
      plugins: [wheelPan()],
    };
    pane.plot = new uPlot(opts, [bsk.run.t, ...signals.map((s) => bsk.run.cols[s])], div);
    if (bsk.window) pane.plot.setScale("x", { min: bsk.window[0], max: bsk.window[1] });
    bsk.panes.push(pane);
  }
  syncing = false;
}
/* wheel: zoom the time axis around the cursor; shift-drag: pan; double click: everything */
function wheelPan() {
  return { hooks: { ready: (u) => {
    const over = u.over;
    over.addEventListener("wheel", (ev) => {
      ev.preventDefault();
      const { min, max } = u.scales.x;
      const at = u.posToVal(ev.offsetX, "x");
      const f = ev.deltaY > 0 ? 1.25 : 0.8;
      u.setScale("x", { min: at - (at - min) * f, max: at + (max - at) * f });
    }, { passive: false });
    if (u.root.closest("#panes"))          // (the whole run, not the samples of a window)
      over.addEventListener("dblclick", () => setTimeout(unzoom, 0));
    over.addEventListener("mousedown", (ev) => {
      if (!ev.shiftKey) return;
      ev.stopPropagation(); ev.preventDefault();
      const x0 = ev.clientX, { min, max } = u.scales.x;
      const per = (max - min) / u.bbox.width * devicePixelRatio;
      const move = (e) => u.setScale("x", { min: min - (e.clientX - x0) * per,
        max: max - (e.clientX - x0) * per });
      const up = () => { window.removeEventListener("mousemove", move);
        window.removeEventListener("mouseup", up); };
      window.addEventListener("mousemove", move); window.addEventListener("mouseup", up);
    }, true);
  } } };
}
window.addEventListener("resize", () => {
  const w = $("#panes").clientWidth;
  for (const p of bsk.panes) p.plot.setSize({ width: w, height: 200 });
  if (bsk.figure) drawFigure();
});

/* ---- tabs and the declared figures ---------------------------------------------------- */
for (const b of document.querySelectorAll(".tab")) {
  b.onclick = () => {
    for (const o of document.querySelectorAll(".tab")) o.classList.toggle("on", o === b);
    $("#tab-signals").hidden = b.dataset.tab !== "signals";
    $("#tab-figures").hidden = b.dataset.tab !== "figures";
    if (b.dataset.tab === "figures") pickFigure($("#figure-select").value);
    else { send({ type: "figure", name: null }); bsk.figureName = null; }
  };
}
function renderFigureList() {
  const sel = $("#figure-select"); const cur = sel.value;
  sel.replaceChildren();
  for (const f of bsk.figures || []) sel.append(el("option", { value: f.name,
    text: `${f.name}: ${f.title}` }));
  if (!(bsk.figures || []).length) sel.append(el("option", { value: "",
    text: "(the diagram declares no figures)" }));
  if (cur && (bsk.figures || []).some((f) => f.name === cur)) sel.value = cur;
  sel.onchange = () => pickFigure(sel.value);
}
function pickFigure(name) {
  bsk.figureName = name || null;
  send({ type: "figure", name: bsk.figureName });
}
function onFigure(f) {
  if (f.header.name !== bsk.figureName) return;
  bsk.figure = f;
  drawFigure();
}
function figureSeries(f, ref) {
  return ref.array !== undefined ? f.arrays[ref.array] : null;
}
function drawFigure() {
  const f = bsk.figure, h = f.header;
  const box = $("#figure"); box.replaceChildren();
  const ctx = Object.entries(h.context).map(([k, v]) => `${k} = ${fmt(v)}`).join(", ");
  $("#figure-note").textContent = (h.matches ? "" :
    `this figure belongs to a run with ${ctx}: drawn here from the current run`) +
    (h.stride > 1 ? ` (every ${h.stride}th sample)` : "");
  box.append(el("h2", { text: h.title }));
  const width = box.clientWidth || 800;
  h.panels.forEach((p, i) => {
    const div = el("div", { class: "pane", "data-panel": i }); box.append(div);
    const lines = p.lines.map((ln, j) => ({ label: ln.label, x: figureSeries(f, ln.x),
      y: figureSeries(f, ln.y), color: LINE_COLORS[j % LINE_COLORS.length],
      error: ln.x.error || ln.y.error }));
    const timeX = p.lines.every((ln) => ln.x.text === "t");
    if (timeX) {
      new uPlot({ width, height: 220, scales: { x: { time: false },
        y: p.logy ? { distr: 3 } : {} },
        series: [{ label: p.xlabel }, ...lines.map((l) => ({ label: l.label, stroke: l.color,
          width: 1, value: (u, v) => v === null ? "" : fmt(v) }))],
        axes: [{ label: p.xlabel, size: 36 }, { label: p.ylabel, size: 64 }],
        cursor: { drag: { x: true, y: false } }, plugins: [wheelPan()] },
        [f.arrays[0], ...lines.map((l) => l.y)], div);
    } else {
      xyPlot(div, { lines, xlabel: p.xlabel, ylabel: p.ylabel, width, height: 260 });
    }
  });
}

/* ---- an x-y plot on a canvas: lines or points, drag to zoom, double click to reset,
        the nearest point read out under the cursor -------------------------------------- */
function niceTicks(lo, hi, n) {
  if (!(hi > lo)) { hi = lo + 1; lo = lo - 1; }
  const raw = (hi - lo) / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((k) => k * mag).find((s) => s >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step)
    out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return out;
}
function xyPlot(target, o) {
  const dpr = window.devicePixelRatio || 1;
  const W = o.width, H = o.height, L = 70, R = 12, T = 10, B = 40;
  const cv = el("canvas", { width: W * dpr, height: H * dpr,
    style: `width:${W}px;height:${H}px` });
  const legend = el("div", { class: "muted xy-legend" });
  const readout = el("div", { class: "muted xy-readout" });
  target.append(cv, legend, readout);
  const g = cv.getContext("2d"); g.scale(dpr, dpr);
  let full = null;
  const bounds = () => {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const l of o.lines) if (l.x && l.y) for (let i = 0; i < l.x.length; i++) {
      const x = l.x[i], y = l.y[i];
      if (!isFinite(x) || !isFinite(y)) continue;
      if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
    }
    if (!isFinite(x0)) return { x0: 0, x1: 1, y0: 0, y1: 1 };
    const px = (x1 - x0) * 0.03 || 1, py = (y1 - y0) * 0.05 || 1;
    return { x0: x0 - px, x1: x1 + px, y0: y0 - py, y1: y1 + py };
  };
  let b = full = o.bounds || bounds();
  const sx = (x) => L + (x - b.x0) / (b.x1 - b.x0) * (W - L - R);
  const sy = (y) => T + (b.y1 - y) / (b.y1 - b.y0) * (H - T - B);
  function draw(box) {
    g.clearRect(0, 0, W, H);
    g.font = "11px system-ui, sans-serif"; g.fillStyle = "#333"; g.strokeStyle = "#e5e5e5";
    g.lineWidth = 1;
    for (const v of niceTicks(b.x0, b.x1, 8)) {
      g.beginPath(); g.moveTo(sx(v), T); g.lineTo(sx(v), H - B); g.stroke();
      g.textAlign = "center"; g.fillText(fmt(v), sx(v), H - B + 14);
    }
    for (const v of niceTicks(b.y0, b.y1, 5)) {
      g.beginPath(); g.moveTo(L, sy(v)); g.lineTo(W - R, sy(v)); g.stroke();
      g.textAlign = "right"; g.fillText(fmt(v), L - 4, sy(v) + 4);
    }
    g.textAlign = "center"; g.fillText(o.xlabel || "", L + (W - L - R) / 2, H - 6);
    g.save(); g.translate(12, T + (H - T - B) / 2); g.rotate(-Math.PI / 2);
    g.fillText(o.ylabel || "", 0, 0); g.restore();
    g.save(); g.beginPath(); g.rect(L, T, W - L - R, H - T - B); g.clip();
    for (const l of o.lines) {
      if (!l.x || !l.y) continue;
      g.strokeStyle = g.fillStyle = l.color; g.lineWidth = 1.2;
      if (l.points) {
        for (let i = 0; i < l.x.length; i++) if (isFinite(l.y[i])) {
          g.beginPath(); g.arc(sx(l.x[i]), sy(l.y[i]), 3, 0, 2 * Math.PI); g.fill(); }
      }
      if (l.line !== false) {
        g.beginPath(); let pen = false;
        for (let i = 0; i < l.x.length; i++) {
          const x = l.x[i], y = l.y[i];
          if (!isFinite(x) || !isFinite(y)) { pen = false; continue; }
          if (pen) g.lineTo(sx(x), sy(y)); else { g.moveTo(sx(x), sy(y)); pen = true; }
        }
        g.stroke();
      }
    }
    g.restore();
    g.strokeStyle = "#999"; g.strokeRect(L, T, W - L - R, H - T - B);
    if (box) { g.fillStyle = "rgba(31,95,191,0.15)"; g.fillRect(box.x, box.y, box.w, box.h); }
  }
  legend.replaceChildren(...o.lines.map((l) => el("span", { style: `color:${l.color};margin-right:12px`,
    text: "\u25a0 " + l.label + (l.error ? ` (${l.error})` : "") })));
  let drag = null;
  cv.addEventListener("mousedown", (ev) => { drag = { x: ev.offsetX, y: ev.offsetY }; });
  cv.addEventListener("mousemove", (ev) => {
    if (drag) { draw({ x: Math.min(drag.x, ev.offsetX), y: Math.min(drag.y, ev.offsetY),
      w: Math.abs(ev.offsetX - drag.x), h: Math.abs(ev.offsetY - drag.y) }); return; }
    let best = null, bd = 100;
    for (const l of o.lines) if (l.x && l.y) for (let i = 0; i < l.x.length; i++) {
      const d = Math.abs(sx(l.x[i]) - ev.offsetX) + Math.abs(sy(l.y[i]) - ev.offsetY);
      if (d < bd) { bd = d; best = [l, i]; }
    }
    readout.textContent = best ? `${best[0].label}: x = ${fmt(best[0].x[best[1]])}, ` +
      `y = ${fmt(best[0].y[best[1]])}` + (o.info ? o.info(best[0], best[1]) : "") : "";
  });
  cv.addEventListener("mouseup", (ev) => {
    if (!drag) return;
    const a = drag; drag = null;
    if (Math.abs(ev.offsetX - a.x) > 5 && Math.abs(ev.offsetY - a.y) > 5) {
      const ix = (px) => b.x0 + (px - L) / (W - L - R) * (b.x1 - b.x0);
      const iy = (py) => b.y1 - (py - T) / (H - T - B) * (b.y1 - b.y0);
      b = { x0: ix(Math.min(a.x, ev.offsetX)), x1: ix(Math.max(a.x, ev.offsetX)),
            y0: iy(Math.max(a.y, ev.offsetY)), y1: iy(Math.min(a.y, ev.offsetY)) };
    }
    draw();
  });
  cv.addEventListener("dblclick", () => { b = full; draw(); });
  draw();
  return { canvas: cv, lines: o.lines };
}

/* ---- a study's output folder --------------------------------------------------------- */
function onStudy(m) {
  bsk.study = m;
  $("#diagram-view").hidden = true; $("#study-view").hidden = false;
  $("#title").textContent = m.title;
  $("#file").textContent = m.file + (m.diagram ? ` (${m.diagram})` : "");
  clearErrors();
  setStatus("ok", `${m.finished} of ${m.n_runs} runs`);
  $("#runinfo").textContent = m.metrics.map((k) => `${k} = ${m.metric_texts[k] || ""}`).join("; ");
  const v = bsk.studyView || {};
  const params = m.parameters;
  v.metric = m.metrics.includes(v.metric) ? v.metric : m.metrics[0];
  const grid = m.grid.length ? m.grid : params;
  v.x = params.includes(v.x) ? v.x : grid[0];
  if (v.y === undefined) v.y = grid.length >= 2 ? grid[1] : "";
  if (v.by === undefined) v.by = grid.length >= 3 ? grid[2] : "";
  bsk.studyView = v;
  const ctl = $("#study-controls"); ctl.replaceChildren();
  const choose = (label, key, options) => {
    const sel = el("select", { "data-control": key });
    for (const o of options) sel.append(el("option", { value: o, text: o || "(none)" }));
    sel.value = v[key] || "";
    sel.onchange = () => { v[key] = sel.value; drawStudy(); };
    ctl.append(el("label", {}, label + " ", sel));
  };
  choose("metric", "metric", m.metrics);
  choose("x", "x", params);
  choose("y (heat map)", "y", ["", ...params]);
  choose("one per", "by", ["", ...params]);
  drawStudy();
}
function studyCells() {
  const m = bsk.study, v = bsk.studyView, T = m.table;
  const cells = new Map();
  let failed = 0;
  for (let i = 0; i < T.run.length; i++) {
    if (T.status[i] !== "ok") { failed++; continue; }
    const key = [T[v.x][i], v.y ? T[v.y][i] : null, v.by ? T[v.by][i] : null];
    const k = JSON.stringify(key);
    if (!cells.has(k)) cells.set(k, { x: key[0], y: key[1], by: key[2], values: [], runs: [] });
    const val = T[v.metric][i];
    const c = cells.get(k);
    c.runs.push(i);
    if (typeof val === "number" && isFinite(val)) c.values.push(val);
  }
  const out = [...cells.values()].map((c) => ({ ...c, n: c.values.length,
    mean: c.values.length ? c.values.reduce((a, b) => a + b, 0) / c.values.length : null,
    min: Math.min(...c.values), max: Math.max(...c.values) }));
  return { cells: out, failed };
}
function drawStudy() {
  const m = bsk.study, v = bsk.studyView;
  const { cells, failed } = studyCells();
  v.cells = cells.map(({ x, y, by, mean, n }) => ({ x, y, by, mean, n }));
  const box = $("#study-plot"); box.replaceChildren();
  const used = [v.x, v.y, v.by].filter(Boolean);
  const averaged = m.parameters.filter((p) => !used.includes(p));
  $("#study-note").textContent = [averaged.length ? `mean over ${averaged.join(", ")}` : "",
    failed ? `${failed} failed run(s) left out` : ""].filter(Boolean).join("; ");
  const width = box.clientWidth || 800;
  const bys = [...new Set(cells.map((c) => c.by))].sort((a, b) => a - b);
  if (!v.y) {
    const random = m.random.includes(v.x);
    const lines = bys.map((bv, j) => {
      const cs = cells.filter((c) => c.by === bv).sort((a, b) => a.x - b.x);
      return { label: v.by ? `${v.by} = ${fmt(bv)}` : v.metric, x: cs.map((c) => c.x),
        y: cs.map((c) => c.mean), cells: cs, color: LINE_COLORS[j % LINE_COLORS.length],
        points: true, line: !random };
    });
    xyPlot(box, { lines, xlabel: v.x, ylabel: v.metric, width, height: 380,
      info: (l, i) => `, ${l.cells[i].n} run(s)` });
  } else {
    const xs = [...new Set(cells.map((c) => c.x))].sort((a, b) => a - b);
    const ys = [...new Set(cells.map((c) => c.y))].sort((a, b) => a - b);
    for (const bv of bys) heatMap(box, cells.filter((c) => c.by === bv), xs, ys,
      v.by ? `${v.by} = ${fmt(bv)}` : "", width / Math.min(bys.length, 3) - 10);
  }
}
function viridis(t) {
  const s = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  t = Math.min(1, Math.max(0, t)) * (s.length - 1);
  const i = Math.min(s.length - 2, Math.floor(t)), f = t - i;
  const c = s[i].map((a, k) => Math.round(a + (s[i + 1][k] - a) * f));
  return `rgb(${c.join(",")})`;
}
function heatMap(box, cells, xs, ys, title, width) {
  const v = bsk.studyView;
  const L = 70, T = 24, B = 40, R = 70;
  const cw = Math.max(28, (width - L - R) / xs.length), ch = Math.max(22, Math.min(48, 300 / ys.length));
  const W = L + cw * xs.length + R, H = T + ch * ys.length + B;
  const vals = cells.map((c) => c.mean).filter((x) => x !== null);
  let lo = Math.min(...vals), hi = Math.max(...vals);
  const log = lo > 0 && hi / lo >= 20;
  const norm = (x) => log ? (Math.log(x) - Math.log(lo)) / (Math.log(hi) - Math.log(lo) || 1)
                          : (x - lo) / ((hi - lo) || 1);
  const svg = el("svg", { width: W, height: H, class: "heat", "data-by": title });
  svg.append(el("text", { x: L, y: 14, text: title || `${v.metric}` }));
  const tip = document.body.querySelector(".tip") || document.body.appendChild(
    el("div", { class: "tip", hidden: true }));
  for (const c of cells) {
    const i = xs.indexOf(c.x), j = ys.indexOf(c.y);
    const x = L + i * cw, y = T + (ys.length - 1 - j) * ch;
    const fill = c.mean === null ? "#eee" : viridis(norm(c.mean));
    const g = el("g", {});
    g.append(el("rect", { class: "cell", x, y, width: cw, height: ch, fill,
      "data-x": c.x, "data-y": c.y, "data-mean": c.mean === null ? "" : c.mean,
      onmousemove: (ev) => { tip.hidden = false; tip.style.left = ev.clientX + 12 + "px";
        tip.style.top = ev.clientY + 12 + "px";
        tip.textContent = `${v.x} = ${fmt(c.x)}\n${v.y} = ${fmt(c.y)}\n${v.metric} = ` +
          `${fmt(c.mean)} (${c.n} run${c.n === 1 ? "" : "s"})`; },
      onmouseleave: () => { tip.hidden = true; },
      onclick: (ev) => { document.querySelectorAll("rect.cell.picked").forEach((r) =>
        r.classList.remove("picked")); ev.target.classList.add("picked"); showRuns(c); } }));
    const bright = c.mean !== null && norm(c.mean) > 0.55;
    g.append(el("text", { x: x + cw / 2, y: y + ch / 2 + 4, "text-anchor": "middle",
      fill: bright ? "#000" : "#fff", "pointer-events": "none",
      text: c.mean === null ? "failed" : +c.mean.toPrecision(3) + "" }));
    svg.append(g);
  }
  xs.forEach((xv, i) => svg.append(el("text", { x: L + i * cw + cw / 2, y: H - B + 14,
    "text-anchor": "middle", text: fmt(xv) })));
  ys.forEach((yv, j) => svg.append(el("text", { x: L - 4, y: T + (ys.length - 1 - j) * ch +
    ch / 2 + 4, "text-anchor": "end", text: fmt(yv) })));
  svg.append(el("text", { x: L + cw * xs.length / 2, y: H - 6, "text-anchor": "middle",
    text: v.x }));
  svg.append(el("text", { x: 12, y: T + ch * ys.length / 2, "text-anchor": "middle",
    transform: `rotate(-90 12 ${T + ch * ys.length / 2})`, text: v.y }));
  for (let k = 0; k <= 20; k++) {                  // the colour scale
    const yy = T + ch * ys.length * (1 - (k + 1) / 21);
    svg.append(el("rect", { x: W - R + 10, y: yy, width: 14, height: ch * ys.length / 21 + 0.5,
      fill: viridis(k / 20) }));
  }
  svg.append(el("text", { x: W - R + 28, y: T + 8, text: fmt(hi) }));
  svg.append(el("text", { x: W - R + 28, y: T + ch * ys.length, text: fmt(lo) }));
  box.append(svg);
}
function showRuns(c) {
  const m = bsk.study, T = m.table;
  const cols = ["run", ...m.parameters, ...m.metrics, "status", "error"];
  const tbl = el("table", {}, el("tr", {}, ...cols.map((k) => el("th", { text: k }))));
  for (const i of c.runs) tbl.append(el("tr", {}, ...cols.map((k) =>
    el("td", { text: fmt(T[k][i]) }))));
  $("#study-runs").replaceChildren(el("h2", { text: `${c.runs.length} run(s)` }), tbl);
}

connect();
