// The live view's page: polls /api/state every 0.5 s and draws it; the operator's buttons POST to
// /api/deploy, /api/update and /api/command (the same code as `ama-ground deploy`, `update`, `command`).
"use strict";
const SVG = "http://www.w3.org/2000/svg";
const STEPS = ["beginUpdate", "stopOldSpec", "reconfigure", "startNewSpec"];
let state = null;
let selected = new URLSearchParams(location.search).get("vehicle");  // ?vehicle=ID selects one
let busy = false;

function el(tag, attrs, text) {
  const e = tag.startsWith("svg:") ? document.createElementNS(SVG, tag.slice(4)) : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
const fmt = (x, d = 1) => (typeof x === "number" ? x.toFixed(d) : "-");
const shortId = (id) => (id ? id : "-");

function vehicleOf(id) { return state && state.vehicles.find((v) => v.id === id); }

function renderVehicles() {
  const box = document.getElementById("vehicles");
  const vs = state.vehicles;
  document.getElementById("vehicle-count").textContent = vs.length ? `${vs.length} heard on DDS domain ${state.domain}` : `DDS domain ${state.domain}`;
  if (!vs.length) { box.replaceChildren(el("p", { class: "empty" }, `No vehicle heard yet on DDS domain ${state.domain}.`)); return; }
  if (!selected || !vehicleOf(selected)) selected = vs[0].id;
  box.replaceChildren(...vs.map((v) => {
    const s = v.status || {};
    const t = v.telemetry || {};
    const card = el("div", { class: "vehicle" + (v.id === selected ? " selected" : ""), "data-vehicle": v.id, id: "vehicle-" + v.id });
    card.addEventListener("click", () => { selected = v.id; render(); });
    const top = el("div", { class: "top" });
    top.append(el("span", { class: "name" }, v.id), el("span", { class: "badge " + (s.mode || "idle"), id: "mode-" + v.id }, s.mode || "no status"));
    if (t.flight_mode) top.append(el("span", { class: "note" }, `${t.flight_mode}${t.landed ? ", landed" : ", airborne"}`));
    card.append(top);
    const kv = el("div", { class: "kv" });
    const row = (k, v2, attrs) => { kv.append(el("span", { class: "k" }, k), el("span", attrs || {}, v2)); };
    row("controller", shortId(s.controller), { class: "mono", id: "controller-" + v.id });
    row("state", s.controller_state === undefined ? "-" : String(s.controller_state));
    row("update", shortId(s.update), { class: "mono" });
    row("update phase", s.phase || "-", { id: "phase-" + v.id, class: "phase phase-" + (s.phase || "none") });
    const b = el("span");
    if (typeof t.battery_pct === "number") {
      const pct = Math.max(0, Math.min(100, t.battery_pct));
      const bar = el("span", { class: "battery" + (pct < 20 ? " low" : pct < 40 ? " mid" : "") });
      bar.append(el("i", { style: `width:${pct}%` }));
      b.append(bar, document.createTextNode(`${fmt(pct, 0)} %  (${fmt(t.battery_voltage, 1)} V)`));
    } else b.textContent = "-";
    kv.append(el("span", { class: "k" }, "battery"), b);
    const p = t.position;
    row("position", p ? `(${fmt(p[0])}, ${fmt(p[1])}, ${fmt(p[2])}) m, ${fmt(t.speed)} m/s` : "-");
    row("modules", s.modules && s.modules.length ? s.modules.join(", ") : "-");
    row("mission", v.mission || "-");
    if (s.error) row("last error", s.error, { class: "mono" });
    card.append(kv);
    const steps = el("div", { class: "steps", id: "steps-" + v.id });
    const flown = new Map((v.phases || []).map((x) => [x.step, x.time]));
    steps.append(el("span", { class: "k note" }, "DCU steps"));
    STEPS.forEach((st, i) => {
      const done = flown.has(st);
      const last = done && i === STEPS.length - 1;
      const badge = el("span", { class: "step" + (done ? " done" : "") + (last ? " last" : ""), title: done ? `at ${fmt(flown.get(st), 1)} s` : "not yet" }, st);
      if (done) badge.append(el("small", {}, `${fmt(flown.get(st), 1)} s`));
      steps.append(badge);
    });
    card.append(steps);
    return card;
  }));
}

function renderMap() {
  const svg = document.getElementById("map");
  const v = vehicleOf(selected);
  const title = document.getElementById("map-title");
  const note = document.getElementById("map-note");
  const map = v && v.map;
  title.textContent = v ? `Map: ${v.id}` : "Map";
  note.textContent = map ? (v.mission ? `mission ${v.mission}` : "") : v ? "no mission file known for this vehicle: trail only" : "";
  const kids = [];
  const defs = el("svg:defs");
  for (const [id, a, b] of [["hatch-old", "#fecaca", "#ef4444"], ["hatch-new", "#fed7aa", "#f97316"]]) {
    const pat = el("svg:pattern", { id, width: 6, height: 6, patternUnits: "userSpaceOnUse", patternTransform: id === "hatch-old" ? "rotate(45)" : "rotate(-45)" });
    pat.append(el("svg:rect", { width: 6, height: 6, fill: a }), el("svg:rect", { width: 2, height: 6, fill: b }));
    defs.append(pat);
  }
  kids.push(defs);
  // World frame: x east, y north (drawn up). Bounds: the grid, else the trail.
  let x0, y0, x1, y1, cell = 10;
  const trail = v ? v.trail : [];
  const pos = v && v.telemetry ? v.telemetry.position : null;
  if (map) {
    cell = map.cell_size;
    x0 = map.origin[0]; y0 = map.origin[1];
    x1 = x0 + map.columns * cell; y1 = y0 + map.rows * cell;
  } else {
    const xs = trail.map((p) => p[0]).concat(pos ? [pos[0]] : []);
    const ys = trail.map((p) => p[1]).concat(pos ? [pos[1]] : []);
    if (xs.length) { x0 = Math.min(...xs) - 10; x1 = Math.max(...xs) + 10; y0 = Math.min(...ys) - 10; y1 = Math.max(...ys) + 10; }
    else { x0 = -10; y0 = -10; x1 = 10; y1 = 10; }
  }
  const pad = cell * 0.6;
  const w = x1 - x0 + 2 * pad, h = y1 - y0 + 2 * pad;
  svg.setAttribute("viewBox", `${x0 - pad} ${-y1 - pad} ${w} ${h}`);
  const px = Math.max(w, h) / 600;  // world units per screen pixel (about)
  const g = el("svg:g", { "stroke-width": px });
  if (map) {
    const kind = new Map();
    for (const c of map.blocked) kind.set(c, "blocked");
    const cx = (c) => x0 + (c % map.columns) * cell, cy = (c) => y0 + Math.floor(c / map.columns) * cell;
    if (map.columns * map.rows <= 20000)
      for (let c = 0; c < map.columns * map.rows; ++c)
        g.append(el("svg:rect", { x: cx(c), y: -(cy(c) + cell), width: cell, height: cell, class: kind.get(c) || "cell" }));
    for (const layer of map.layers) {
      if (layer.kind === "start") continue;
      for (const c of layer.cells)
        g.append(el("svg:rect", { x: cx(c), y: -(cy(c) + cell), width: cell, height: cell, class: layer.kind, "fill-opacity": layer.kind.startsWith("goal") ? 0.75 : 0.85 },));
    }
    for (const layer of map.layers.filter((l) => l.kind === "start"))
      for (const c of layer.cells)
        g.append(el("svg:circle", { cx: cx(c) + cell / 2, cy: -(cy(c) + cell / 2), r: cell * 0.3, class: "start", "stroke-width": 2 * px }));
    const fs = Math.min(cell * 0.32, 11 * px);
    if (map.columns * map.rows <= 400)
      for (let c = 0; c < map.columns * map.rows; ++c)
        g.append(el("svg:text", { x: cx(c) + cell * 0.06, y: -(cy(c) + cell * 0.94) + fs, "font-size": fs, class: "axis" }, String(c)));
  }
  // The trail, one polyline per run of one segment (old / update / new / fallback).
  let run = [];
  const flush = () => {
    if (run.length > 1)
      g.append(el("svg:polyline", { points: run.map((p) => `${p[0]},${-p[1]}`).join(" "), class: "trail seg" + run[0][2], "stroke-width": 3 * px }));
    run = run.length ? [run[run.length - 1]] : [];
  };
  for (const p of trail) {
    if (run.length && run[run.length - 1][2] !== p[2]) { flush(); run = [[run[0][0], run[0][1], p[2]]]; }
    run.push(p);
  }
  flush();
  for (const other of state.vehicles) {
    const t = other.telemetry;
    if (!t) continue;
    if (other.id !== selected && (!map || other.mission !== v.mission)) continue;
    const [x, y] = t.position;
    g.append(el("svg:circle", { cx: x, cy: -y, r: 7 * px, class: "veh", "stroke-width": 2 * px }));
    g.append(el("svg:text", { x: x + 9 * px, y: -y - 9 * px, "font-size": 14 * px, class: "veh-label", "stroke-width": 3 * px }, other.id));
  }
  kids.push(g);
  svg.replaceChildren(...kids);
}

function renderLog() {
  const v = vehicleOf(selected);
  document.getElementById("log-vehicle").textContent = v ? `${v.id}: newest first` : "";
  const hide = document.getElementById("hide-events").checked;
  const rows = [];
  const log = v ? v.log : [];
  for (let i = log.length - 1; i >= 0; --i) {
    const e = log[i];
    if (hide && (e.kind === "event" || e.kind === "action")) continue;
    const tr = el("tr", { class: "log-row kind-" + e.kind });
    const kind = el("td", { class: "kind" });
    kind.append(el("span", {}, e.kind.replace("_", "-")));
    tr.append(el("td", { class: "t" }, fmt(e.time, 2)), kind, el("td", { class: "mono" }, e.text));
    rows.push(tr);
  }
  document.querySelector("#log tbody").replaceChildren(...rows);
}

const MILESTONES = new Set(["phase", "hot_swap", "fallback", "ack", "refused", "operator", "gap"]);
function renderMilestones() {
  const v = vehicleOf(selected);
  const rows = [];
  const log = v ? v.log : [];
  for (let i = log.length - 1; i >= 0 && rows.length < 12; --i) {
    const e = log[i];
    const step = (e.kind === "action" || e.kind === "event") && STEPS.some((st) => e.text.includes(` ${st} `));
    if (!MILESTONES.has(e.kind) && !step) continue;
    const tr = el("tr", { class: "kind-" + e.kind });
    const kind = el("td", { class: "kind" });
    kind.append(el("span", {}, e.kind.replace("_", "-")));
    tr.append(el("td", { class: "t" }, fmt(e.time, 1)), kind, el("td", { class: "what mono" }, e.text));
    rows.push(tr);
  }
  if (!rows.length) rows.push(el("tr", {}, ""));
  document.querySelector("#milestones tbody").replaceChildren(...rows);
}

function renderActions() {
  document.getElementById("action-vehicle").textContent = selected ? `acting on ${selected}` : "no vehicle";
  const sel = document.getElementById("mission");
  const names = state.missions.map((m) => m.name);
  const current = Array.from(sel.options).map((o) => o.value);
  if (names.join("\n") !== current.join("\n")) {
    const keep = sel.value;
    sel.replaceChildren(...state.missions.map((m) =>
      el("option", { value: m.name }, `${m.name} (${m.controller}${m.updates.length ? " -> " + m.updates.join(" -> ") : ""})`)));
    if (names.includes(keep)) sel.value = keep;
  }
  const v = vehicleOf(selected);
  if (v && v.mission && names.includes(v.mission) && !sel.dataset.touched) sel.value = v.mission;
  for (const b of document.querySelectorAll("#actions button")) b.disabled = busy || !selected;
  document.getElementById("deploy").disabled = busy || !selected || !names.length;
  document.getElementById("update").disabled = busy || !selected || !names.length;
}

function render() {
  renderVehicles();
  renderMap();
  renderLog();
  renderMilestones();
  renderActions();
}

async function poll() {
  const link = document.getElementById("link");
  try {
    const r = await fetch("/api/state", { cache: "no-store" });
    if (!r.ok) throw new Error("HTTP " + r.status);
    state = await r.json();
    link.textContent = `live: DDS domain ${state.domain}`;
    link.className = "link ok";
    render();
  } catch (e) {
    link.textContent = "ground station unreachable (" + e.message + ")";
    link.className = "link lost";
  }
  setTimeout(poll, 500);
}

async function act(path, body, label) {
  const answer = document.getElementById("answer");
  busy = true;
  renderActions();
  answer.className = "answer";
  answer.textContent = `${label}: waiting for ${body.vehicle}\u2026`;
  try {
    const r = await fetch(path, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
    const j = await r.json();
    answer.className = "answer " + (j.ok ? "ok" : "bad");
    answer.textContent = j.ok ? `${label}: done. ${(j.report || "").trim()}` : `${label} refused (HTTP ${r.status}): ${j.error}`;
  } catch (e) {
    answer.className = "answer bad";
    answer.textContent = `${label}: ${e.message}`;
  }
  busy = false;
  if (state) renderActions();
}

document.getElementById("mission").addEventListener("change", (e) => { e.target.dataset.touched = "1"; });
document.getElementById("deploy").addEventListener("click", () => {
  const mission = document.getElementById("mission").value;
  act("/api/deploy", { vehicle: selected, mission }, `deploy ${mission}`);
});
document.getElementById("update").addEventListener("click", () => {
  const mission = document.getElementById("mission").value;
  act("/api/update", { vehicle: selected, mission }, `update ${mission}`);
});
for (const b of document.querySelectorAll("button[data-command]"))
  b.addEventListener("click", () => {
    const command = b.dataset.command;
    if (command === "abort" && !confirm(`Abort the mission of ${selected}?`)) return;
    act("/api/command", { vehicle: selected, command }, command);
  });
document.getElementById("hide-events").addEventListener("change", () => { if (state) renderLog(); });
poll();
