// The lab console's page: draws the maze from /api/state, sends the user's choices to the
// API, and follows the run on the /ws stream (one JSON array of messages per frame).
"use strict";

const SVG_NS = "http://www.w3.org/2000/svg";
const MM = 1000; // the drawing's unit is the millimetre; the maze frame's is the metre
const MAX_EVENTS = 300;

let layout = null; // /api/state at load
let target = null; // [x, y]
let trail = [];

function $(id) { return document.getElementById(id); }

function svg(tag, attrs, parent) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  if (parent) parent.appendChild(el);
  return el;
}

// Maze frame (metres, y north) to drawing (mm, y down).
function sx(x_m) { return x_m * MM; }
function sy(y_m) { return (layout.maze.height * layout.maze.cell_m - y_m) * MM; }
function centre(cell) {
  const c = layout.maze.cell_m;
  return [sx((cell[0] + 0.5) * c), sy((cell[1] + 0.5) * c)];
}

function showMessage(text, ok) {
  const el = $("message");
  el.textContent = text;
  el.className = ok ? "ok" : "";
}

async function post(url, body) {
  const response = await fetch(url, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  const data = await response.json().catch(() => ({ error: `HTTP ${response.status}` }));
  if (!response.ok) {
    showMessage(data.error || `HTTP ${response.status}`, false);
    return null;
  }
  return data;
}

function drawMaze() {
  const m = layout.maze;
  const c = m.cell_m * MM;
  const root = $("maze");
  const pad = 20;
  root.setAttribute("viewBox", `${-pad} ${-pad} ${m.width * c + 2 * pad} ${m.height * c + 2 * pad}`);
  root.replaceChildren();
  const cells = svg("g", { id: "cells" }, root);
  for (let y = 0; y < m.height; y++) {
    for (let x = 0; x < m.width; x++) {
      const rect = svg("rect", {
        class: "cell", "data-cell": `${x},${y}`,
        x: x * c, y: (m.height - 1 - y) * c, width: c, height: c,
      }, cells);
      rect.addEventListener("click", () => pickTarget([x, y]));
      const label = svg("text", { class: "label", x: x * c + 8, y: (m.height - y) * c - 8 }, root);
      label.textContent = `${x},${y}`;
    }
  }
  const walls = svg("g", { id: "walls" }, root);
  m.h_walls.forEach((row, j) => row.forEach((wall, x) => {
    if (wall) svg("line", { class: "wall", x1: x * c, x2: (x + 1) * c, y1: (m.height - j) * c, y2: (m.height - j) * c }, walls);
  }));
  m.v_walls.forEach((row, y) => row.forEach((wall, i) => {
    if (wall) svg("line", { class: "wall", x1: i * c, x2: i * c, y1: (m.height - y - 1) * c, y2: (m.height - y) * c }, walls);
  }));
  for (let j = 0; j <= m.height; j++) {
    for (let i = 0; i <= m.width; i++) {
      svg("rect", { class: "post", x: i * c - 6, y: j * c - 6, width: 12, height: 12 }, walls);
    }
  }
  svg("polyline", { id: "path", points: "" }, root);
  svg("polyline", { id: "trail", points: "" }, root);
  const robot = svg("g", { id: "robot" }, root);
  const l = layout.robot.length_m * MM, w = layout.robot.width_m * MM;
  svg("rect", { class: "body", x: -l / 2, y: -w / 2, width: l, height: w, rx: 12 }, robot);
  svg("polygon", { class: "nose", points: `${l / 2 - 4},0 ${l / 2 - 30},-18 ${l / 2 - 30},18` }, robot);
}

function headingRad(name) { return { E: 0, N: Math.PI / 2, W: Math.PI, S: -Math.PI / 2 }[name]; }

function placeRobot(pose, cell) {
  const robot = $("robot");
  robot.setAttribute("data-x-m", pose.x_m);
  robot.setAttribute("data-y-m", pose.y_m);
  robot.setAttribute("data-theta-rad", pose.theta_rad);
  robot.setAttribute("data-cell", `${cell[0]},${cell[1]}`);
  const deg = -pose.theta_rad * 180 / Math.PI; // y down: counter-clockwise is negative
  robot.setAttribute("transform", `translate(${sx(pose.x_m)} ${sy(pose.y_m)}) rotate(${deg})`);
}

function robotAtStart() {
  const start = layout.task.start, c = layout.maze.cell_m;
  const pose = { x_m: (start[0] + 0.5) * c, y_m: (start[1] + 0.5) * c, theta_rad: headingRad(layout.task.heading) };
  placeRobot(pose, start);
}

function markCells() {
  document.querySelectorAll(".cell").forEach((el) => el.classList.remove("start", "target"));
  const start = layout.task.start;
  document.querySelector(`[data-cell="${start[0]},${start[1]}"].cell`).classList.add("start");
  document.querySelector(`[data-cell="${target[0]},${target[1]}"].cell`).classList.add("target");
  $("start-cell").textContent = `[${start}] facing ${layout.task.heading}`;
  $("target-cell").textContent = `[${target}]`;
}

function drawPath(cells) {
  $("path").setAttribute("points", cells.map((cell) => centre(cell).join(",")).join(" "));
}

function drawTable4() {
  const s = layout.sensors, table = $("table4");
  table.replaceChildren();
  const head = table.insertRow();
  head.appendChild(document.createElement("th")).textContent = "tdL \\ tdR";
  for (const [lo, hi] of s.td_right_bins_us) head.appendChild(document.createElement("th")).textContent = `${lo}-${hi}`;
  s.table.forEach((row, i) => {
    const tr = table.insertRow();
    const [lo, hi] = s.td_left_bins_us[i];
    tr.appendChild(document.createElement("th")).textContent = `${lo}-${hi}`;
    row.forEach((action, j) => {
      const td = tr.insertCell();
      td.textContent = action;
      td.id = `t4-${i}-${j}`;
    });
  });
  $("thresholds").textContent =
    `front stop below ${s.front_stop_us} us; border: y below ${s.border_y_uT} uT with both side sensors on posts`;
}

function bin(bins, td) { return bins.findIndex(([lo, hi]) => td >= lo && td <= hi); }

function showReadings(tick) {
  const [fl, fr, sl, sr] = tick.td_us, s = layout.sensors;
  for (const [id, td] of [["td-fl", fl], ["td-fr", fr]]) {
    $(id).textContent = `${td} us`;
    $(id).classList.toggle("alarm", td < s.front_stop_us);
  }
  $("td-sl").textContent = `${sl} us`;
  $("td-sr").textContent = `${sr} us`;
  $("mag-y").textContent = `${tick.mag_uT[1]} uT`;
  $("mag-y").classList.toggle("alarm", tick.mag_uT[1] < s.border_y_uT);
  $("operation").textContent = tick.decision ? `${tick.operation} (${tick.decision})` : tick.operation;
  document.querySelectorAll("#table4 td.active").forEach((el) => el.classList.remove("active"));
  const i = bin(s.td_left_bins_us, sl), j = bin(s.td_right_bins_us, sr);
  if (i >= 0 && j >= 0) $(`t4-${i}-${j}`).classList.add("active");
  $("clock").textContent = `t = ${tick.t_s.toFixed(2)} s`;
}

function addEvent(event) {
  const list = $("events");
  const li = document.createElement("li");
  const t = document.createElement("span");
  t.className = "t";
  t.textContent = `${event.t_s.toFixed(2)} s `;
  li.append(t, `${event.type}: ${event.detail}`);
  li.dataset.type = event.type;
  list.prepend(li);
  while (list.children.length > MAX_EVENTS) list.lastChild.remove();
}

function showRun(run) {
  let li = document.querySelector(`#runs li[data-run="${run.number}"]`);
  if (!li) {
    li = document.createElement("li");
    li.dataset.run = run.number;
    $("runs").prepend(li);
  }
  li.replaceChildren(`run ${run.number} (${run.planner}): ${run.outcome || "running"} `);
  if (run.outcome) {
    for (const [href, text] of [[`/runs/${run.number}/report`, "report"],
      [`/runs/${run.number}/trajectory.png`, "trajectory"], [`/runs/${run.number}/summary.json`, "summary"]]) {
      const a = document.createElement("a");
      a.href = href; a.textContent = text; a.target = "_blank";
      li.append(a, " ");
    }
  }
  const dir = document.createElement("div");
  dir.className = "note";
  dir.textContent = run.run_dir + (run.reason ? ` (${run.reason})` : "");
  li.append(dir);
}

function setTarget(cell) { target = cell; markCells(); }

function handle(message) {
  switch (message.type) {
    case "start":
      trail = [];
      $("trail").setAttribute("points", "");
      $("events").replaceChildren();
      $("status").textContent = "running";
      setTarget(message.target);
      showRun(message.run);
      break;
    case "tick":
      placeRobot(message.pose, message.cell);
      trail.push(`${sx(message.pose.x_m).toFixed(1)},${sy(message.pose.y_m).toFixed(1)}`);
      if (message.plan) drawPath(message.plan);
      if (message.target[0] !== target[0] || message.target[1] !== target[1]) setTarget(message.target);
      message.events.forEach(addEvent);
      showReadings(message);
      break;
    case "target":
      setTarget(message.target);
      break;
    case "done":
      $("status").textContent = message.run.outcome;
      showRun(message.run);
      if (message.run.reason) showMessage(`run ${message.run.number}: ${message.run.reason}`, message.run.outcome === "reached_target");
      break;
  }
}

function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onmessage = (frame) => {
    JSON.parse(frame.data).forEach(handle);
    $("trail").setAttribute("points", trail.join(" "));
  };
  ws.onclose = () => setTimeout(connect, 1000);
}

async function pickTarget(cell) {
  const data = await post("/api/target", { cell });
  if (data) {
    setTarget(data.target);
    showMessage(data.live ? `new target [${data.target}]: the host replans at the next plan request` : `target [${data.target}]`, true);
  }
}

async function start() {
  const data = await post("/api/start", { planner: $("planner").value, speed: $("speed").value });
  if (data) showMessage(`run ${data.run.number} started: ${data.run.run_dir}`, true);
}

async function changeSpeed() {
  await post("/api/speed", { speed: $("speed").value });
}

async function init() {
  const response = await fetch("/api/state");
  layout = await response.json();
  $("maze-name").textContent = `: ${layout.maze.name} (${layout.maze.width}x${layout.maze.height})`;
  for (const p of layout.planners) {
    const option = document.createElement("option");
    option.value = p.name; option.textContent = p.label;
    $("planner").appendChild(option);
  }
  $("planner").value = layout.default_planner;
  drawMaze();
  drawTable4();
  target = layout.task.target;
  markCells();
  robotAtStart();
  layout.runs.forEach(showRun);
  const last = layout.runs[layout.runs.length - 1];
  $("status").textContent = layout.running ? "running" : (last ? last.outcome : "idle");
  $("start").addEventListener("click", start);
  $("speed").addEventListener("change", changeSpeed);
  connect();
}

init();
