// The participant page: draws what the node sends (layout once, then a view per change) and
// sends the person's commands. Every move names the step it answers; the node takes one move
// per shown step, so a reload or a second tab cannot move twice (decision 0019).
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const KEYS = {
  ArrowUp: "up", ArrowDown: "down", ArrowLeft: "left", ArrowRight: "right",
  w: "up", s: "down", a: "left", d: "right", W: "up", S: "down", A: "left", D: "right", " ": "wait",
};
let layout = null;
let view = null;
let socket = null;
let shownAt = 0;
let shownKey = "";

function el(name, attrs, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function cellXY(n) {
  const c = layout.open.find((o) => o[0] === n);
  return c ? { x: c[2] + 0.5, y: c[1] + 0.5 } : null;
}

function drawMaze() {
  const svg = document.getElementById("maze");
  svg.replaceChildren();
  svg.setAttribute("viewBox", `0 0 ${layout.cols} ${layout.rows}`);
  const defs = el("defs", {}, svg);
  const marker = el("marker", { id: "arrow", viewBox: "0 0 10 10", refX: "8", refY: "5",
    markerWidth: "4", markerHeight: "4", orient: "auto-start-reverse" }, defs);
  el("path", { d: "M 0 0 L 10 5 L 0 10 z", fill: "#8a8a8a" }, marker);
  el("rect", { x: 0, y: 0, width: layout.cols, height: layout.rows, class: "wall" }, svg);
  for (const [n, row, col] of layout.open) {
    el("rect", { x: col, y: row, width: 1, height: 1, class: "floor" }, svg);
    const label = el("text", { x: col + 0.06, y: row + 0.24, class: "label" }, svg);
    label.textContent = n;
  }
  const red = cellXY(layout.red);
  el("circle", { cx: red.x, cy: red.y, r: 0.3, class: "button-red", id: "button-red" }, svg);
  const blue = cellXY(layout.blue);
  el("rect", { x: blue.x - 0.27, y: blue.y - 0.27, width: 0.54, height: 0.54, class: "button-blue", id: "button-blue" }, svg);
  el("g", { id: "hands" }, svg);
}

function drawHands() {
  const hands = document.getElementById("hands");
  if (!hands) return;
  hands.replaceChildren();
  if (!view || view.cell == null) return;
  if (view.partner_from != null && view.partner_from !== view.partner_cell) {
    const a = cellXY(view.partner_from), b = cellXY(view.partner_cell);
    if (a && b) el("line", { x1: a.x, y1: a.y, x2: a.x + (b.x - a.x) * 0.7, y2: a.y + (b.y - a.y) * 0.7, class: "trail" }, hands);
  }
  const p = cellXY(view.partner_cell);
  if (p) el("rect", { x: p.x - 0.05, y: p.y - 0.05, width: 0.36, height: 0.36, rx: 0.08, class: "partner", id: "partner-hand" }, hands);
  const y = cellXY(view.cell);
  if (y) el("circle", { cx: y.x - 0.12, cy: y.y - 0.12, r: 0.2, class: "you", id: "your-hand" }, hands);
}

function status() {
  const practice = view.practice ? "Practice — " : "";
  switch (view.phase) {
    case "instructions": return "Please read the instructions";
    case "practice": return "Practice";
    case "your-move": return `${practice}Your move`;
    case "waiting": return `${practice}Waiting for partner…`;
    case "trial-over": return `${practice}Trial over`;
    case "session-over": return layout.more_blocks ? "This block is over. The next one starts in a moment." : "Session over. Thank you!";
    default: return "Connecting…";
  }
}

function resultText() {
  const r = view.result;
  if (!r) return "";
  if (r.success) return `Success: you both pressed ${r.goal === "red" ? "the red circle" : "the blue square"}.`;
  if (r.reason) return `Not this time (${r.reason}).`;
  return "Not this time: you did not press the same button.";
}

function render() {
  const b = document.body;
  b.dataset.phase = view.phase;
  b.dataset.run = view.run ?? "";
  b.dataset.trial = view.trial ?? "";
  b.dataset.step = view.step ?? "";
  b.dataset.cell = view.cell ?? "";
  b.dataset.partnerCell = view.partner_cell ?? "";
  b.dataset.practice = view.practice ? "true" : "false";
  b.dataset.practiceDone = view.practice_done ? "true" : "false";
  document.getElementById("status").textContent = status();
  document.getElementById("instructions").hidden = view.phase !== "instructions";
  const practice = document.getElementById("practice");
  practice.hidden = view.phase !== "practice";
  document.getElementById("practice-title").textContent = view.practice_done ? "Practice over" : "Practice";
  document.getElementById("practice-text").textContent = view.practice_done
    ? "Now the real trials begin, with your partner. Press Begin when you are ready."
    : `First, ${layout.practice_trials} practice trials with a computer partner. They are not recorded.`;
  document.getElementById("board").hidden = ["instructions", "practice", "connecting"].includes(view.phase);
  const key = `${view.run}/${view.trial}/${view.step}/${view.practice}`;
  if (view.phase === "your-move" && key !== shownKey) { shownKey = key; shownAt = performance.now(); }
  for (const button of document.querySelectorAll("#pad button")) button.disabled = view.phase !== "your-move";
  document.getElementById("result").textContent = ["trial-over", "session-over"].includes(view.phase) ? resultText() : "";
  drawHands();
  tick();
  noteDrawn(key);
}

// Latency, measured in the page (the benchmark reads it): from a recorded trial's key press
// to the frame that draws the next state (with the partner's move), in ms.
window.keyToDrawnMs = [];
let pressed = null;
function noteDrawn(key) {
  // The next step shows a new key; a trial's end keeps the last step's key.
  const next = view.phase === "your-move" ? key !== pressed?.key : ["trial-over", "session-over"].includes(view.phase);
  if (!pressed || !next) return;
  const at = pressed.at;
  pressed = null;
  requestAnimationFrame(() => window.keyToDrawnMs.push(performance.now() - at));
}

function tick() {
  const out = document.getElementById("countdown");
  if (!view || view.phase !== "your-move" || !layout.step_timeout_ms) { out.textContent = ""; return; }
  const left = Math.max(0, layout.step_timeout_ms - (performance.now() - shownAt));
  out.textContent = `${Math.ceil(left / 1000)} s left`;
}

function send(message) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
}

function move(name) {
  if (!view || view.phase !== "your-move") return;
  if (!view.practice) pressed = { key: `${view.run}/${view.trial}/${view.step}/${view.practice}`, at: performance.now() };
  send({ type: "move", run: view.run, trial: view.trial, step: view.step, practice: view.practice, move: name,
         shown_ms: Math.round(performance.now() - shownAt) });
}

function connect() {
  socket = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  socket.onmessage = (event) => {
    const message = JSON.parse(event.data);
    if (message.type === "layout") { layout = message; drawMaze(); document.getElementById("role-hint").textContent = message.hint || ""; document.getElementById("block-title").textContent = message.block_title || ""; }
    if (message.type === "view" && layout) { view = message; render(); }
  };
  // A lost connection (the node restarted, the network blinked) is retried; the node sends
  // the layout and the current view again.
  socket.onclose = () => { document.body.dataset.phase = "connecting"; setTimeout(connect, 300); };
}

document.addEventListener("keydown", (event) => {
  const name = KEYS[event.key];
  if (name) { event.preventDefault(); move(name); }
});
for (const button of document.querySelectorAll("#pad button")) button.addEventListener("click", () => move(button.dataset.move));
document.getElementById("start").addEventListener("click", () => send({ type: "start" }));
document.getElementById("begin").addEventListener("click", () => send({ type: "begin" }));
setInterval(tick, 250);
connect();
