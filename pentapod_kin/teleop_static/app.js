// pentapod teleop page: touch joystick + rotation bar -> command frames over a
// WebSocket; state stream -> live top-down view. Plain JavaScript, no build step.
//
// Command frame (pentapod_kin/remote/frame.py, README "Remote control"), little-endian:
//   0xA5 0x5A | LEN=15 | mode u8 | seq u16 | vx f32 | vy f32 | wz f32 | CRC-16/CCITT-FALSE u16
// vx forward, vy left (m/s), wz counter-clockwise (rad/s); CRC over LEN..wz.
// Pose frame (pentapod_kin/remote/pose_frame.py), little-endian, sent when a pose
// slider moves and once a second (the robot keeps the last pose):
//   0xA5 0x4F | LEN=26 | seq u16 | dx dy dz f32 (m) | roll pitch yaw f32 (rad) | CRC u16
"use strict";

const FRAME_SIZE = 20;
const MODE = { stop: 0, stand: 1, sit: 2, walk: 3 };
const SEND_PERIOD_MS = 50;      // 20 Hz while touched; FU1 asks 10 Hz or more
const DEAD_ZONE = 0.08;         // of the joystick radius: a resting thumb sends zero
const RECONNECT_MS = 1000;
const TRAIL_POINTS = 600;
const VIEW_SPAN_M = 0.8;        // width of the live view, metres
const MIN_MARGIN_M = 0.01;      // the planner's default min_margin, for the colour
// what the mode readout says while the body is not simply standing or walking
const POSTURE_TEXT = { sitting_down: "sitting down", sitting: "sitting", standing_up: "standing up" };

const CRC_TABLE = (() => {
  const table = new Uint16Array(256);
  for (let i = 0; i < 256; i++) {
    let crc = i << 8;
    for (let b = 0; b < 8; b++) crc = crc & 0x8000 ? ((crc << 1) ^ 0x1021) & 0xffff : (crc << 1) & 0xffff;
    table[i] = crc;
  }
  return table;
})();

function crc16(bytes, start, end) {
  let crc = 0xffff;
  for (let i = start; i < end; i++) crc = ((crc << 8) & 0xffff) ^ CRC_TABLE[((crc >> 8) ^ bytes[i]) & 0xff];
  return crc;
}

let seq = 0;
function commandFrame(mode, vx, vy, wz) {
  const buf = new ArrayBuffer(FRAME_SIZE);
  const view = new DataView(buf);
  const bytes = new Uint8Array(buf);
  view.setUint8(0, 0xa5);
  view.setUint8(1, 0x5a);
  view.setUint8(2, 15);
  view.setUint8(3, mode);
  view.setUint16(4, seq, true);
  view.setFloat32(6, vx, true);
  view.setFloat32(10, vy, true);
  view.setFloat32(14, wz, true);
  view.setUint16(18, crc16(bytes, 2, 18), true);
  seq = (seq + 1) & 0xffff;
  return buf;
}

const POSE_FRAME_SIZE = 31;
const POSE_PERIOD_MS = 1000;
let poseSeq = 0;
function poseFrame(offset) {
  const buf = new ArrayBuffer(POSE_FRAME_SIZE);
  const view = new DataView(buf);
  const bytes = new Uint8Array(buf);
  view.setUint8(0, 0xa5);
  view.setUint8(1, 0x4f);
  view.setUint8(2, 26);
  view.setUint16(3, poseSeq, true);
  offset.forEach((v, i) => view.setFloat32(5 + 4 * i, v, true));
  view.setUint16(29, crc16(bytes, 2, 29), true);
  poseSeq = (poseSeq + 1) & 0xffff;
  return buf;
}

// ------------------------------------------------------------------ link

const $ = (id) => document.getElementById(id);
const teleop = { role: null, state: null, hello: null, framesSent: 0, connected: false };
window.teleop = teleop;   // for the end-to-end test and for debugging
let ws = null;

function connect() {
  const token = new URLSearchParams(location.search).get("token");
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  const url = `${scheme}://${location.host}/ws` + (token ? `?token=${encodeURIComponent(token)}` : "");
  ws = new WebSocket(url);
  ws.binaryType = "arraybuffer";
  ws.onopen = () => { teleop.connected = true; showLink(); };
  ws.onmessage = (event) => {
    if (typeof event.data !== "string") return;
    const msg = JSON.parse(event.data);
    if (msg.type === "state") { teleop.state = msg; onState(msg); }
    else if (msg.type === "hello") { teleop.hello = msg; setRole(msg.role); }
    else if (msg.type === "role") { setRole(msg.role); }
    else if (msg.type === "refused") { note(`refused: ${msg.reason}`); }
    else if (msg.type === "fault") { note(`server fault, robot stopped: ${msg.reason}`); }
  };
  ws.onclose = () => {
    teleop.connected = false;
    setRole(null);
    releaseAll();
    showLink();
    setTimeout(connect, RECONNECT_MS);
  };
}

function send(frame) {
  if (ws && ws.readyState === WebSocket.OPEN && teleop.role === "control") {
    ws.send(frame);
    teleop.framesSent++;
  }
}

function setRole(role) {
  teleop.role = role;
  const pill = $("role");
  pill.textContent = role === "control" ? "you drive" : role === "watch" ? "watching" : "—";
  pill.className = "pill" + (role === "watch" ? " watch" : role === "control" ? " on" : "");
  $("claim").hidden = true;
}

function showLink() {
  const pill = $("link");
  pill.textContent = teleop.connected ? "connected" : "offline";
  pill.className = "pill " + (teleop.connected ? "on" : "off");
  if (!teleop.connected) note("connection lost, reconnecting… (the robot stops by itself)");
}

function note(text) { $("note").textContent = text; }

$("claim").addEventListener("click", () => {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify({ type: "claim" }));
});

// ------------------------------------------------------------------ controls

const input = { jx: 0, jy: 0, turn: 0 };
const active = new Map();   // pointerId -> "stick" | "turn"

function limits() {
  const h = teleop.hello;
  return h ? { speed: h.max_speed, turn: h.max_turn_rate } : { speed: 0, turn: 0 };
}

function placeKnob(el, x, y) {
  el.querySelector(".knob").style.transform = `translate(calc(-50% + ${x}px), calc(-50% + ${y}px))`;
}

function stickMove(el, event) {
  const r = el.getBoundingClientRect();
  const radius = r.width / 2;
  let dx = event.clientX - (r.left + radius);
  let dy = event.clientY - (r.top + radius);
  const len = Math.hypot(dx, dy);
  if (len > radius) { dx *= radius / len; dy *= radius / len; }
  placeKnob(el, dx, dy);
  const mag = Math.min(len / radius, 1);
  const scale = mag < DEAD_ZONE ? 0 : (mag - DEAD_ZONE) / (1 - DEAD_ZONE) / (mag || 1);
  input.jx = (dx / radius) * scale;    // right
  input.jy = (-dy / radius) * scale;   // up = forward
}

function turnMove(el, event) {
  const r = el.getBoundingClientRect();
  const half = r.width / 2 - 28;
  let dx = event.clientX - (r.left + r.width / 2);
  dx = Math.max(-half, Math.min(half, dx));
  placeKnob(el, dx, 0);
  const u = dx / half;
  input.turn = Math.abs(u) < DEAD_ZONE ? 0 : u;   // right = clockwise
}

function bindPad(el, kind, move) {
  el.addEventListener("pointerdown", (event) => {
    if (teleop.role !== "control") return;
    event.preventDefault();
    el.setPointerCapture(event.pointerId);
    active.set(event.pointerId, kind);
    el.classList.add("active");
    move(el, event);
    sendWalk();
  });
  el.addEventListener("pointermove", (event) => {
    if (active.get(event.pointerId) === kind) move(el, event);
  });
  const end = (event) => {
    if (active.get(event.pointerId) !== kind) return;
    active.delete(event.pointerId);
    el.classList.remove("active");
    placeKnob(el, 0, 0);
    if (kind === "stick") { input.jx = 0; input.jy = 0; } else { input.turn = 0; }
    if (active.size === 0) sendWalk();   // one zero frame: stop deliberately, not by timeout
  };
  el.addEventListener("pointerup", end);
  el.addEventListener("pointercancel", end);
  el.addEventListener("lostpointercapture", end);
}

function releaseAll() {
  active.clear();
  input.jx = input.jy = input.turn = 0;
  for (const id of ["stick", "turnbar"]) { $(id).classList.remove("active"); placeKnob($(id), 0, 0); }
}

function sendWalk() {
  const lim = limits();
  // body frame: forward = stick up, left = stick left; wz > 0 counter-clockwise
  send(commandFrame(MODE.walk, input.jy * lim.speed, -input.jx * lim.speed, -input.turn * lim.turn));
}

bindPad($("stick"), "stick", stickMove);
bindPad($("turnbar"), "turn", turnMove);
setInterval(() => { if (active.size > 0) sendWalk(); }, SEND_PERIOD_MS);

// body pose: height (mm) and tilt (degrees) over the gait, sent as pose frames
const DEG = Math.PI / 180;
function sendPose() {
  const dz = Number($("height").value) / 1000;
  send(poseFrame([0, 0, dz, Number($("roll").value) * DEG, Number($("pitch").value) * DEG, 0]));
}
for (const id of ["height", "roll", "pitch"]) $(id).addEventListener("input", sendPose);
$("level").addEventListener("click", () => {
  for (const id of ["height", "roll", "pitch"]) $(id).value = 0;
  sendPose();
});
setInterval(sendPose, POSE_PERIOD_MS);

for (const name of ["stand", "sit", "stop"]) {
  $(name).addEventListener("click", () => {
    releaseAll();
    send(commandFrame(MODE[name], 0, 0, 0));
  });
}

// ------------------------------------------------------------------ live view

const canvas = $("view");
const ctx = canvas.getContext("2d");
const trail = [];

function onState(s) {
  const [x, y] = s.body;
  const last = trail[trail.length - 1];
  if (!last || Math.hypot(x - last[0], y - last[1]) > 0.002) {
    trail.push([x, y]);
    if (trail.length > TRAIL_POINTS) trail.shift();
  }
  const [vx, vy, wz] = s.velocity;
  $("speed").textContent = `${(Math.hypot(vx, vy) * 1000).toFixed(0)} mm/s`;
  $("turn").textContent = `${(wz * 180 / Math.PI).toFixed(0)} °/s`;
  // no margin while the body rests on the ground with no foot bearing weight
  $("margin").textContent = s.margin === null ? "–" : `${(s.margin * 1000).toFixed(0)} mm`;
  $("rate").textContent = `${s.rate_hz.toFixed(0)} Hz`;
  const mm = (v) => `${Math.round(v * 1000) || 0}`;   // "|| 0": no "-0"
  $("pos").textContent = `${mm(x)}, ${mm(y)}`;
  const [, , dz, roll, pitch] = s.pose_offset;   // the pose reached
  $("pose-dz").textContent = `${mm(dz)} mm`;
  $("pose-roll").textContent = `${Math.round(roll / DEG) || 0}°`;
  $("pose-pitch").textContent = `${Math.round(pitch / DEG) || 0}°`;
  $("mode").textContent = POSTURE_TEXT[s.posture]
    || (s.timed_out && s.mode === "walk" ? "idle" : s.mode);
  if (teleop.role === "watch") {
    $("claim").hidden = s.controlled;
    note(s.controlled ? "another device is driving" : "nobody is driving: take control");
  } else if (teleop.role === "control") {
    const height = `body at ${mm(s.body[2])} mm`;
    if (s.posture === "sitting") note("sitting: press Stand to stand up");
    else if (s.posture === "sitting_down") note(`sitting down: ${height}`);
    else if (s.posture === "standing_up") note(`standing up: ${height}`);
    else note(s.latched ? "stopped: press Stand to walk again" : "");
  }
  draw(s);
}

function draw(s) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  const [bx, by, , , , yaw] = s.body;
  const scale = Math.min(w, h) / VIEW_SPAN_M;
  // world x points up the screen, world y to the left: the view follows the robot
  const sx = (px, py) => w / 2 - (py - by) * scale;
  const sy = (px, py) => h / 2 - (px - bx) * scale;
  const toScreen = (px, py) => [sx(px, py), sy(px, py)];
  const c = Math.cos(yaw), sn = Math.sin(yaw);
  const bodyToWorld = ([px, py]) => [bx + c * px - sn * py, by + sn * px + c * py];

  // 10 cm grid, fixed to the ground
  ctx.strokeStyle = "#26303a";
  ctx.lineWidth = 1;
  const step = 0.1, half = VIEW_SPAN_M;
  ctx.beginPath();
  for (let g = Math.floor((bx - half) / step) * step; g <= bx + half; g += step) {
    ctx.moveTo(0, sy(g, 0)); ctx.lineTo(w, sy(g, 0));
  }
  for (let g = Math.floor((by - half) / step) * step; g <= by + half; g += step) {
    ctx.moveTo(sx(0, g), 0); ctx.lineTo(sx(0, g), h);
  }
  ctx.stroke();

  // path of the body centre
  ctx.strokeStyle = "#4fb3ff66";
  ctx.lineWidth = 2;
  ctx.beginPath();
  trail.forEach(([px, py], i) => { const [u, v] = toScreen(px, py); i ? ctx.lineTo(u, v) : ctx.moveTo(u, v); });
  ctx.stroke();

  // support polygon of the stance feet (legs are in order around the body)
  const stance = s.feet.filter((_, i) => s.contact[i]);
  if (stance.length >= 3) {
    ctx.fillStyle = s.margin >= MIN_MARGIN_M ? "#3fb95022" : "#e5484d33";
    ctx.strokeStyle = s.margin >= MIN_MARGIN_M ? "#3fb95088" : "#e5484daa";
    ctx.beginPath();
    stance.forEach(([px, py], i) => { const [u, v] = toScreen(px, py); i ? ctx.lineTo(u, v) : ctx.moveTo(u, v); });
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
  }

  // body disc and heading
  const radius = teleop.hello ? teleop.hello.robot.body_radius : 0.1;
  const [cx, cy] = toScreen(bx, by);
  ctx.fillStyle = "#2b3a48";
  ctx.strokeStyle = "#9fb3c8";
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.arc(cx, cy, radius * scale, 0, 2 * Math.PI);
  ctx.fill();
  ctx.stroke();
  const [hx, hy] = toScreen(...bodyToWorld([radius * 0.9, 0]));
  ctx.strokeStyle = "#4fb3ff";
  ctx.lineWidth = 3;
  ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(hx, hy); ctx.stroke();

  // legs: hip -> femur joint -> knee -> foot, seen from above
  s.legs.forEach((points, i) => {
    ctx.strokeStyle = s.contact[i] ? "#d0d7de" : "#d29922";
    ctx.lineWidth = 3;
    ctx.beginPath();
    const screen = points.map((p) => toScreen(...bodyToWorld(p)));
    screen.forEach(([u, v], k) => (k ? ctx.lineTo(u, v) : ctx.moveTo(u, v)));
    ctx.stroke();
    ctx.fillStyle = ctx.strokeStyle;   // femur joint and knee (the knee may reach past the foot)
    for (const [u, v] of screen.slice(1, 3)) { ctx.beginPath(); ctx.arc(u, v, 3, 0, 2 * Math.PI); ctx.fill(); }
  });
  s.feet.forEach(([px, py], i) => {
    const [u, v] = toScreen(px, py);
    ctx.beginPath();
    ctx.arc(u, v, 6, 0, 2 * Math.PI);
    if (s.contact[i]) { ctx.fillStyle = "#3fb950"; ctx.fill(); }
    else { ctx.strokeStyle = "#d29922"; ctx.lineWidth = 2; ctx.stroke(); }
  });

  // centre of mass and scale bar
  ctx.fillStyle = "#ffffff";
  ctx.beginPath(); ctx.arc(cx, cy, 3, 0, 2 * Math.PI); ctx.fill();
  ctx.strokeStyle = "#8b98a5";
  ctx.fillStyle = "#8b98a5";
  ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(12, h - 14); ctx.lineTo(12 + 0.1 * scale, h - 14); ctx.stroke();
  ctx.font = "12px system-ui, sans-serif";
  ctx.fillText("10 cm", 12, h - 20);
  ctx.fillText(`t ${s.t.toFixed(1)} s`, w - 64, h - 14);
}

connect();
