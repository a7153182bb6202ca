// vigil-view's page: the cell in 3D (three.js) at the live joints, the watchdog's predicted
// path and closest pair, the decision, and a strip chart of clearance and speed.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';

const elements = new Map();
const $ = (id) => {
  let e = elements.get(id);
  if (!e) { e = document.getElementById(id); elements.set(id, e); }
  return e;
};
// DOM writes only when the text changes: an unchanged panel costs no style or layout work.
const shown = new Map();
function setText(id, text) {
  if (shown.get(id) === text) return;
  shown.set(id, text);
  $(id).textContent = text;
}
function setClass(id, name) {
  const key = `class:${id}`;
  if (shown.get(key) === name) return;
  shown.set(key, name);
  $(id).className = name;
}
// --replay-root: the run this page plays (/?run=NAME), passed on to every API call.
const run = new URLSearchParams(location.search).get('run');
const runQuery = run ? `?run=${encodeURIComponent(run)}` : '';
const fmt = (v, d = 1) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toFixed(d));

// What tests (and curious users) can read: window.vigil.
const vigil = {
  ready: false, error: null, messages: 0, frames: 0, seq: 0, lastSeq: 0, playing: null, joints: [], closestText: '', bandsText: '', pathPoints: 0, path: [],
  run: run || '', softwareRenderer: '',
  drawn: [], received: [], rate: { messages_per_s: 0, frames_per_s: 0 }, source: '', time_s: 0, lastError: '',
  sceneJoints: () => sceneJoints(),
  command: (cmd) => send(cmd),   // replay: {cmd: 'play' | 'pause' | 'seek' (t_s) | 'speed' (x)}
};
window.vigil = vigil;

// ---- scene ----------------------------------------------------------------------------
const view = $('view');
const chart = $('chart');
// A software rasteriser (no GPU: SwiftShader, llvmpipe) pays for every multisample: there the
// page draws without MSAA, which keeps it at the state rate on more machines.
function softwareRenderer() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2') || document.createElement('canvas').getContext('webgl');
    const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|softpipe|software/i.test(name) ? name : '';
  } catch (e) {
    return '';
  }
}
const software = softwareRenderer();
vigil.softwareRenderer = software;
const renderer = new THREE.WebGLRenderer({ antialias: !software, preserveDrawingBuffer: false });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15181d);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
camera.up.set(0, 0, 1);
camera.position.set(2.1, -1.9, 1.5);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0.45, 0, 0.1);
controls.update();
let dirty = true;  // render only when a sample came or the view moved: 31 Hz stays cheap
controls.addEventListener('change', () => { dirty = true; });
scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(2, -3, 4);
scene.add(sun);
const grid = new THREE.GridHelper(4, 20, 0x3a4250, 0x262b33);
grid.rotation.x = Math.PI / 2;
grid.position.z = -0.6;
scene.add(grid);

let links = [];        // THREE.Group per link, posed by forward kinematics
let cellJoints = [];   // kinematic tree joints in topological order
const path = new THREE.Line(
  new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(64 * 3), 3)),
  new THREE.LineBasicMaterial({ color: 0x7bd88f }));
path.frustumCulled = false;
scene.add(path);
const pathDots = new THREE.Points(path.geometry, new THREE.PointsMaterial({ color: 0x7bd88f, size: 0.015 }));
pathDots.frustumCulled = false;
scene.add(pathDots);
const witness = new THREE.Line(
  new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3)),
  new THREE.LineBasicMaterial({ color: 0xff6188 }));
witness.frustumCulled = false;
scene.add(witness);
const witnessEnds = [0, 1].map(() => {
  const m = new THREE.Mesh(new THREE.SphereGeometry(0.012, 12, 8), new THREE.MeshBasicMaterial({ color: 0xff6188 }));
  scene.add(m);
  return m;
});

// Sizes are read here only (on resize), never between DOM writes of a frame: no forced layout.
let chartW = 0, chartH = 0;
function resize() {
  dirty = true;
  chartDirty = true;
  chartW = chart.clientWidth;
  chartH = chart.clientHeight;
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);

const palette = [0x8a93a3, 0xf0a14a, 0xe88c3a, 0xf0a14a, 0xe88c3a, 0xf0a14a, 0xe88c3a, 0xdddddd, 0x5b8fd6, 0x6fb0e0];
function linkColour(name, moving) {
  if (/probe|tool/.test(name)) return 0xeeeeee;
  if (/table|part|rotary/.test(name)) return moving ? 0x5b8fd6 : 0x6c7a8c;
  if (/link|base|wrist|flange/.test(name)) return 0xf0a14a;
  return palette[0];
}

function shapeMesh(s, material) {
  let g = null;
  switch (s.kind) {
    case 'box': g = new THREE.BoxGeometry(s.size[0], s.size[1], s.size[2]); break;
    case 'sphere': g = new THREE.SphereGeometry(s.radius, 24, 16); break;
    case 'cylinder': g = new THREE.CylinderGeometry(s.radius, s.radius, s.length, 32).rotateX(Math.PI / 2); break;
    default: return null;
  }
  const m = new THREE.Mesh(g, material);
  m.matrixAutoUpdate = false;
  m.matrix.fromArray(s.T);
  return m;
}

async function loadMesh(s, material, group) {
  const r = await fetch(s.url);
  if (!r.ok) throw new Error(`${s.url}: HTTP ${r.status}`);
  const buf = await r.arrayBuffer();
  let obj;
  if (s.format.toLowerCase() === 'obj') {
    obj = new OBJLoader().parse(new TextDecoder().decode(buf));
    obj.traverse((c) => { if (c.isMesh) c.material = material; });
  } else {
    const g = new STLLoader().parse(buf);
    g.computeVertexNormals();
    obj = new THREE.Mesh(g, material);
  }
  const holder = new THREE.Group();
  holder.matrixAutoUpdate = false;
  holder.matrix.fromArray(s.T).multiply(new THREE.Matrix4().makeScale(s.scale[0], s.scale[1], s.scale[2]));
  holder.add(obj);
  group.add(holder);
}

async function loadCell() {
  const r = await fetch(`/api/cell${runQuery}`);
  if (!r.ok) throw new Error(`/api/cell: HTTP ${r.status}`);
  const cell = await r.json();
  cellJoints = cell.joints;
  const movingLinks = new Set();
  for (const j of cell.joints) if (j.q_index >= 0 || movingLinks.has(j.parent)) movingLinks.add(j.child);
  const pending = [];
  links = cell.links.map((l) => {
    const g = new THREE.Group();
    g.name = l.name;
    g.matrixAutoUpdate = false;
    g.userData = { q: 0, qIndex: -1 };
    const material = new THREE.MeshStandardMaterial({ color: linkColour(l.name, movingLinks.has(l.index)), roughness: 0.6, metalness: 0.1 });
    for (const s of l.shapes) {
      if (s.kind === 'mesh') pending.push(loadMesh(s, material, g));
      else { const m = shapeMesh(s, material); if (m) g.add(m); }
    }
    scene.add(g);
    return g;
  });
  await Promise.all(pending);
  pose(cell.home_rad || []);
  vigil.ready = true;
}

// Forward kinematics over the tree: T_world_child = T_world_parent * origin * motion(q).
const tmp = new THREE.Matrix4(), mot = new THREE.Matrix4(), axis = new THREE.Vector3();
function pose(q) {
  if (!links.length) return;
  links[0].matrix.identity();
  for (const j of cellJoints) {
    const child = links[j.child], parent = links[j.parent];
    if (!child || !parent) continue;
    const v = j.q_index >= 0 && j.q_index < q.length ? q[j.q_index] : 0;
    tmp.fromArray(j.origin);
    axis.set(j.axis[0], j.axis[1], j.axis[2]);
    if (j.type === 'revolute') mot.makeRotationAxis(axis, v);
    else if (j.type === 'prismatic') mot.makeTranslation(axis.x * v, axis.y * v, axis.z * v);
    else mot.identity();
    child.matrix.multiplyMatrices(parent.matrix, tmp).multiply(mot);
    child.userData.q = v;
    child.userData.qIndex = j.q_index;
  }
  for (const l of links) l.matrixWorldNeedsUpdate = true;
}
/// The joint values the scene graph holds now, by q index.
function sceneJoints() {
  const q = [];
  for (const l of links) if (l.userData.qIndex >= 0) q[l.userData.qIndex] = l.userData.q;
  return q;
}

// ---- strip chart ----------------------------------------------------------------------
let chartDirty = true;
const history = [];   // {t, clear_mm, speed, target, dlow}
const kChartSeconds = 20;
function drawChart() {
  const w = chartW, h = chartH, dpr = window.devicePixelRatio || 1;
  if (chart.width !== Math.round(w * dpr)) { chart.width = Math.round(w * dpr); chart.height = Math.round(h * dpr); }
  const c = chart.getContext('2d');
  c.setTransform(dpr, 0, 0, dpr, 0, 0);
  c.clearRect(0, 0, w, h);
  c.fillStyle = '#101216'; c.fillRect(0, 0, w, h);
  if (!history.length) return;
  const tEnd = history[history.length - 1].t, tStart = tEnd - kChartSeconds;
  const x = (t) => 40 + ((t - tStart) / kChartSeconds) * (w - 50);
  let maxMm = 100;
  for (const p of history) if (Number.isFinite(p.clear_mm)) maxMm = Math.max(maxMm, Math.min(p.clear_mm, 400));
  const yc = (mm) => h - 18 - (Math.max(0, Math.min(mm, maxMm)) / maxMm) * (h - 30);
  const ys = (pct) => h - 18 - (pct / 100) * (h - 30);
  c.strokeStyle = '#2c323c'; c.lineWidth = 1;
  for (let i = 0; i <= 4; i++) { const y = 12 + (i * (h - 30)) / 4; c.beginPath(); c.moveTo(40, y); c.lineTo(w - 10, y); c.stroke(); }
  c.font = '11px system-ui'; c.fillStyle = '#9aa4b2';
  c.fillText(`${maxMm.toFixed(0)} mm`, 2, 16); c.fillText('0', 28, h - 18);
  c.fillText('clearance (mm, pink)   monitor speed (%, blue)   d_low (dashed)', 48, h - 4);
  const line = (key, y, colour, dash) => {
    c.strokeStyle = colour; c.setLineDash(dash || []); c.lineWidth = 1.6; c.beginPath();
    let on = false;
    for (const p of history) {
      if (p.t < tStart || !Number.isFinite(p[key])) { on = false; continue; }
      if (on) c.lineTo(x(p.t), y(p[key])); else { c.moveTo(x(p.t), y(p[key])); on = true; }
    }
    c.stroke(); c.setLineDash([]);
  };
  line('speed', ys, '#78dce8');
  line('dlow', yc, '#ffd866', [5, 4]);
  line('clear_mm', yc, '#ff6188');
}

// ---- panel ----------------------------------------------------------------------------
function pairText(p) {
  if (!p) return null;
  return `${p.name}: ${fmt(p.now_mm)} mm now, ${fmt(p.predicted_mm)} mm predicted`;
}
function updatePanel(m) {
  const s = m.state, d = m.diag, w = m.witness;
  setText('source', m.source === 'replay' ? (run ? `(replay: ${run})` : '(replay)') : '(live)');
  const decision = d ? d.decision : 'none';
  setText('decision', d ? { none: 'clear', beep: 'warning (beep)', slow: 'slowing', estop: 'E-STOP' }[decision] : 'no watchdog');
  setClass('decision', 'big ' + decision);
  setText('cause', d && d.cause !== 'none' ? d.cause.replace(/_/g, ' ') : '–');
  const pair = d ? d.closest || d.worst : null;
  let text;
  if (pair) text = `closest pair (watchdog): ${pairText(pair)}`;
  else if (w) text = `closest pair (geometry): ${w.pair}: ${fmt(w.clearance_mm)} mm`;
  else text = 'closest pair: –';
  if (d && d.worst && (!d.closest || d.worst.name !== d.closest.name)) text += `; decision pair ${pairText(d.worst)}`;
  setText('closest', text);
  vigil.closestText = text;
  const now = pair ? pair.now_mm : w ? w.clearance_mm : null;
  setText('clear_now', `${fmt(now)} mm`);
  setText('clear_pred', pair ? `${fmt(pair.predicted_mm)} mm` : '–');
  const bands = pair && pair.d_low_mm !== null ? `${fmt(pair.d_low_mm)} / ${fmt(pair.d_high_mm)} mm` : '–';
  setText('bands', bands);
  vigil.bandsText = bands;
  setText('horizon', d && d.horizon_s !== null ? `${fmt(d.horizon_s * 1000, 0)} ms, ${d.path_tool_m.length} points` : '–');
  setText('mode', s.mode + (s.moving ? ', moving' : ', still'));
  setText('estop', s.estop_latched ? `LATCHED (${s.stop_reason})` : 'released');
  setClass('estop', s.estop_latched ? 'on' : '');
  setText('speed', `${fmt(s.monitor_speed_cmd_pct, 0)} % / ${fmt(s.monitor_speed_eff_pct, 0)} %`);
  setText('target', d ? `${fmt(d.speed_target_pct, 0)} %${d.set_speed ? ' (asked)' : ''}` : '–');
  setText('hb', `${fmt(s.heartbeat_age_ms, 0)} ms, ${s.supervision}`);
  setText('echo', `#${s.echo_heartbeat_seq}, ${fmt(s.echo_hold_ms, 1)} ms`);
  setText('beep', `${s.beep_level} / 10`);
  const fill = `${s.beep_level * 10}%`;
  if (shown.get('beepfill') !== fill) { shown.set('beepfill', fill); $('beepfill').style.width = fill; }
  const t = s.time_s !== undefined ? s.time_s : s.cycle * 0.016;
  setText('seq', `${s.seq}, ${fmt(t, 2)} s`);
  setText('joints', s.q_rad.map((v) => (v * 180 / Math.PI).toFixed(1)).join(' '));
  if (m.replay) {
    if (shown.get('replay') !== 'block') { shown.set('replay', 'block'); $('replay').style.display = 'block'; }
    setText('play', m.replay.playing ? 'pause' : 'play');
    setText('rtime', `${fmt(m.replay.t_s, 2)} / ${fmt(m.replay.end_s, 2)} s`);
    if (!seeking) {
      const v = String((m.replay.t_s - m.replay.start_s) / Math.max(1e-9, m.replay.end_s - m.replay.start_s));
      if (shown.get('seek') !== v) { shown.set('seek', v); $('seek').value = v; }
    }
  }
}

function updateScene(m) {
  pose(m.state.q_rad);
  const d = m.diag;
  const pts = d && d.path_tool_m ? d.path_tool_m : [];
  const a = path.geometry.attributes.position;
  for (let i = 0; i < pts.length && i < 64; i++) a.setXYZ(i, pts[i][0], pts[i][1], pts[i][2]);
  a.needsUpdate = true;
  path.geometry.setDrawRange(0, Math.min(pts.length, 64));
  vigil.pathPoints = Math.min(pts.length, 64);
  vigil.path = pts;
  const pair = d ? d.closest || d.worst : null;
  const colour = d && d.decision === 'estop' ? 0xff6188 : d && d.decision !== 'none' ? 0xffd866 : 0x7bd88f;
  path.material.color.setHex(colour);
  pathDots.material.color.setHex(colour);
  const w = m.witness;
  witness.visible = !!w;
  witnessEnds.forEach((e) => { e.visible = !!w; });
  if (w) {
    const wa = witness.geometry.attributes.position;
    wa.setXYZ(0, w.a[0], w.a[1], w.a[2]);
    wa.setXYZ(1, w.b[0], w.b[1], w.b[2]);
    wa.needsUpdate = true;
    witnessEnds[0].position.set(w.a[0], w.a[1], w.a[2]);
    witnessEnds[1].position.set(w.b[0], w.b[1], w.b[2]);
    const dl = pair && pair.d_low_mm !== null ? pair.d_low_mm : 10;
    const wc = w.clearance_mm !== null && w.clearance_mm < dl ? 0xff6188 : w.clearance_mm !== null && w.clearance_mm < 3 * dl ? 0xffd866 : 0x78dce8;
    witness.material.color.setHex(wc);
    witnessEnds.forEach((e) => e.material.color.setHex(wc));
  }
  const t = m.state.time_s !== undefined ? m.state.time_s : m.state.cycle * 0.016;
  if (history.length && t < history[history.length - 1].t) history.length = 0;  // seek back, new run
  history.push({
    t, clear_mm: pair ? pair.now_mm : w ? w.clearance_mm : NaN, speed: m.state.monitor_speed_eff_pct,
    dlow: pair && pair.d_low_mm !== null ? pair.d_low_mm : NaN,
  });
  while (history.length && history[0].t < t - kChartSeconds - 1) history.shift();
}

// ---- stream ---------------------------------------------------------------------------
let latest = null, drawnSeq = -1, ws = null, seeking = false;
const msgTimes = [], frameTimes = [];
function connect() {
  ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws${runQuery}`);
  ws.onopen = () => { $('conn').textContent = `connected to ${location.host}`; };
  ws.onclose = () => { $('conn').textContent = 'disconnected: retrying…'; setTimeout(connect, 1000); };
  ws.onmessage = (ev) => {
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { return; }
    if (m.type === 'error') { vigil.lastError = m.error; $('conn').textContent = `server: ${m.error}`; return; }
    if (m.type !== 'sample' || !m.state) return;
    vigil.messages++;
    msgTimes.push(performance.now());
    vigil.source = m.source;
    // The newest message's replay flag and seq (messages arrive in order: once playing is false
    // after a pause, nothing sent before the pause is still to come).
    vigil.playing = m.replay ? m.replay.playing : null;
    vigil.lastSeq = m.state.seq;
    vigil.received.push({ seq: m.state.seq, q: m.state.q_rad });
    if (vigil.received.length > 400) vigil.received.shift();
    latest = m;
  };
}
const send = (cmd) => { if (ws && ws.readyState === 1) ws.send(JSON.stringify(cmd)); };
$('play').onclick = () => send({ cmd: $('play').textContent === 'pause' ? 'pause' : 'play' });
$('speedx').onchange = () => send({ cmd: 'speed', x: Number($('speedx').value) });
$('seek').oninput = () => { seeking = true; };
$('seek').onchange = () => {
  seeking = false;
  if (latest && latest.replay) {
    const r = latest.replay;
    send({ cmd: 'seek', t_s: r.start_s + Number($('seek').value) * (r.end_s - r.start_s) });
  }
};

function rate(times, now) {
  while (times.length && times[0] < now - 2000) times.shift();
  return times.length / 2;
}

// One animation frame: at most one scene update, panel and chart per received sample (the newest;
// older ones not yet drawn are skipped), a render only when something changed, and the rate
// text twice a second rather than every frame.
let nextRateText = 0;
const workTimes = [], workMs = [], rafTimes = [];
function frame() {
  requestAnimationFrame(frame);
  const now = performance.now();
  rafTimes.push(now);
  if (latest && vigil.ready && latest.state.seq !== drawnSeq) {
    updateScene(latest);
    updatePanel(latest);
    drawnSeq = latest.state.seq;
    vigil.seq = drawnSeq;
    vigil.time_s = latest.state.time_s !== undefined ? latest.state.time_s : latest.state.cycle * 0.016;
    vigil.joints = sceneJoints();
    vigil.drawn.push({ seq: drawnSeq, q: vigil.joints.slice() });
    if (vigil.drawn.length > 400) vigil.drawn.shift();
    chartDirty = true;
    frameTimes.push(now);
    dirty = true;
  }
  if (chartDirty) {
    drawChart();
    chartDirty = false;
  }
  if (dirty) {
    renderer.render(scene, camera);
    vigil.frames++;
    dirty = false;
  }
  const spent = performance.now() - now;
  if (spent > 0.05) { workTimes.push(now); workMs.push(spent); }
  while (workTimes.length && workTimes[0] < now - 2000) { workTimes.shift(); workMs.shift(); }
  if (now >= nextRateText) {
    vigil.rate = {
      messages_per_s: rate(msgTimes, now), frames_per_s: rate(frameTimes, now),
      work_ms: workMs.length ? workMs.reduce((x, y) => x + y, 0) / workMs.length : 0,
      animation_frames_per_s: rate(rafTimes, now),
    };
    setText('rate', `${vigil.rate.messages_per_s.toFixed(1)} msg/s, ${vigil.rate.frames_per_s.toFixed(1)} updates/s`);
    nextRateText = now + 500;
  }
}

resize();
loadCell().catch((e) => { vigil.error = String(e); $('conn').textContent = `cell: ${e}`; });
connect();
requestAnimationFrame(frame);
