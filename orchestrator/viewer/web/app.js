// Shoal viewer page: reads /api/run (or the live stream /api/stream) from
// `shoal view` and shows the run: a three.js scene (seabed, tracks, vehicle
// poses, acoustic links, DAT fixes, a science point cloud), a time slider
// with strip charts, the mission timeline and the run summary.
// Coordinates: the scenario's NED frame (north n, east e, depth d, metres);
// in the scene x = east, y = -depth * vertical exaggeration, z = -north.
'use strict';

// The same palette as shoal plot (orchestrator/plot): vehicle i has colour i in every view.
const VEHICLE_COLOURS = ['#f76707', '#1c7ed6', '#37b24d', '#ae3ec9', '#f59f00', '#1098ad', '#d6336c', '#5c7cfa'];
const OUTCOME_COLOURS = {
  delivered: '#43d675', lost_range: '#8a949e', lost_noise: '#ffa726', lost_collision: '#ff3d3d',
  lost_half_duplex: '#b388ff', lost_modem_off: '#a1887f', lost_fault: '#f48fb1',
  rejected_modem_off: '#ffee58', rejected_oversize: '#26c6da',
};
const OUTCOME_LABELS = {
  delivered: 'delivered', lost_range: 'lost: range', lost_noise: 'lost: noise', lost_collision: 'lost: collision',
  lost_half_duplex: 'lost: half-duplex', lost_modem_off: 'lost: modem off', lost_fault: 'lost: fault',
  rejected_modem_off: 'not sent: modem off', rejected_oversize: 'not sent: oversize',
};
const TRACK_LO = 0.22;       // tracks use viridis from here up: its dark end vanishes on the dark scene
const LINK_LINGER_S = 3.0;   // a decided frame stays drawn this long after it was decided
const DAT_LINGER_S = 4.0;

// Viridis, 9 stops (matplotlib's), for depth, time and point clouds.
const VIRIDIS = [[68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
                 [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]];
function colormap(u) {
  if (!isFinite(u)) return [0.5, 0.5, 0.5];
  u = Math.min(1, Math.max(0, u)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(u)), f = u - i;
  const a = VIRIDIS[i], b = VIRIDIS[i + 1];
  return [0, 1, 2].map(k => (a[k] + f * (b[k] - a[k])) / 255);
}
function cssColour(rgb) { return 'rgb(' + rgb.map(x => Math.round(x * 255)).join(',') + ')'; }
function fmt(x, digits) { return (x === null || x === undefined || !isFinite(x)) ? '—' : Number(x).toFixed(digits); }
function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const k in (attrs || {})) e.setAttribute(k, attrs[k]);
  if (text !== undefined) e.textContent = text;
  return e;
}

// ---------------------------------------------------------------- state
const S = {
  run: null,           // the JSON of /api/run (arrays grown by live deltas)
  t: 0,                // slider time, sim s
  playing: false,
  live: false,
  cloud: null,         // current point cloud JSON
  dirty: true,
};
window.shoal = { state: S, setTime: t => setTime(t), ready: false };

// ---------------------------------------------------------------- data helpers
// Index of the last sample with t <= time (0 if none).
function sampleIndex(v, time) {
  const t = v.t;
  if (!t.length || time <= t[0]) return 0;
  let lo = 0, hi = t.length - 1;
  if (time >= t[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= time) lo = mid; else hi = mid;
  }
  return lo;
}
function vehicleByName(name) { return S.run.vehicles.find(v => v.name === name); }
function positionAt(v, time) {
  const i = sampleIndex(v, time);
  return { n: v.n[i], e: v.e[i], d: v.d[i], yaw: v.yaw[i], pitch: v.pitch[i], i };
}
function tEnd() {
  let t = S.run.t_end_s || 0;
  for (const v of S.run.vehicles) if (v.t.length) t = Math.max(t, v.t[v.t.length - 1]);
  return t;
}

// ---------------------------------------------------------------- 3D scene
const G = {};  // three.js objects
function vz() { return Number(document.getElementById('vz').value); }
function toScene(n, e, d) { return new THREE.Vector3(e, -d * vz(), -n); }

function initScene() {
  const canvas = document.getElementById('view3d');
  G.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  G.renderer.setPixelRatio(1);
  G.scene = new THREE.Scene();
  G.scene.background = new THREE.Color(0x0b1622);
  G.camera = new THREE.PerspectiveCamera(45, 1, 1, 1e6);
  G.controls = new THREE.OrbitControls(G.camera, canvas);
  G.controls.addEventListener('change', () => { S.dirty = true; S.cameraMoved = true; });
  G.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.7);
  sun.position.set(0.4, 1, 0.3);
  G.scene.add(sun);
  G.world = new THREE.Group();     // rebuilt when the data or the exaggeration changes
  G.dynamic = new THREE.Group();   // rebuilt when the time changes
  G.scene.add(G.world);
  G.scene.add(G.dynamic);
  window.addEventListener('resize', resize);
  resize();
}

function resize() {
  const c = document.getElementById('view3d');
  const w = c.parentElement.clientWidth, h = c.parentElement.clientHeight;
  G.renderer.setSize(w, h, false);
  for (const m of FatMaterials) m.resolution.set(w, h);
  G.camera.aspect = w / Math.max(h, 1);
  G.camera.updateProjectionMatrix();
  for (const ch of Charts) ch.resize();
  S.dirty = true;
}

function bounds() {
  let n0 = Infinity, n1 = -Infinity, e0 = Infinity, e1 = -Infinity, d1 = 0;
  for (const v of S.run.vehicles) {
    for (let i = 0; i < v.t.length; ++i) {
      n0 = Math.min(n0, v.n[i]); n1 = Math.max(n1, v.n[i]);
      e0 = Math.min(e0, v.e[i]); e1 = Math.max(e1, v.e[i]);
      d1 = Math.max(d1, v.d[i]);
    }
  }
  if (!isFinite(n0)) { n0 = -100; n1 = 100; e0 = -100; e1 = 100; }
  const span = Math.max(n1 - n0, e1 - e0, 100);
  return { n0, n1, e0, e1, d1, span };
}

function disposeGroup(g) {
  while (g.children.length) {
    const o = g.children.pop();
    const k = FatMaterials.indexOf(o.material);
    if (k >= 0) FatMaterials.splice(k, 1);
    if (o.geometry) o.geometry.dispose();
    if (o.material) { if (o.material.map) o.material.map.dispose(); o.material.dispose(); }
  }
}

function textSprite(text, colour, size) {
  const c = document.createElement('canvas');
  const ctx = c.getContext('2d');
  ctx.font = 'bold 44px DejaVu Sans, Arial, sans-serif';
  c.width = Math.ceil(ctx.measureText(text).width) + 16;
  c.height = 60;
  ctx.font = 'bold 44px DejaVu Sans, Arial, sans-serif';
  ctx.fillStyle = 'rgba(10,20,30,0.65)';
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = colour;
  ctx.fillText(text, 8, 46);
  const tex = new THREE.CanvasTexture(c);
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false }));
  s.scale.set(size * c.width / c.height, size, 1);
  s.renderOrder = 10;
  return s;
}

function trackColours(v, mode, vi, tmax, dmax) {
  const cols = new Float32Array(v.t.length * 3);
  const base = new THREE.Color(VEHICLE_COLOURS[vi % VEHICLE_COLOURS.length]);
  for (let i = 0; i < v.t.length; ++i) {
    let rgb = [base.r, base.g, base.b];
    if (mode === 'depth') rgb = colormap(TRACK_LO + (1 - TRACK_LO) * (1 - v.d[i] / Math.max(dmax, 1)));
    if (mode === 'time') rgb = colormap(TRACK_LO + (1 - TRACK_LO) * v.t[i] / Math.max(tmax, 1));
    cols.set(rgb, 3 * i);
  }
  return cols;
}

// A line of `width` px (three's Line2: WebGL lines are 1 px otherwise).
const FatMaterials = [];
function fatLine(pos, colours, width) {
  const g = new THREE.LineGeometry();
  g.setPositions(Array.from(pos));
  g.setColors(Array.from(colours));
  const m = new THREE.LineMaterial({ linewidth: width, vertexColors: THREE.VertexColors });
  m.resolution.set(G.renderer.domElement.width, G.renderer.domElement.height);
  FatMaterials.push(m);
  const line = new THREE.Line2(g, m);
  line.computeLineDistances();
  return line;
}
function fatSegments(pos, colours, width) {
  const g = new THREE.LineSegmentsGeometry();
  g.setPositions(pos);
  g.setColors(colours);
  const m = new THREE.LineMaterial({ linewidth: width, vertexColors: THREE.VertexColors });
  m.resolution.set(G.renderer.domElement.width, G.renderer.domElement.height);
  FatMaterials.push(m);
  return new THREE.LineSegments2(g, m);
}

function buildWorld() {
  disposeGroup(G.world);
  const b = bounds();
  G.bounds = b;
  const mode = document.getElementById('colour-by').value;
  const tmax = tEnd();
  // Sea surface grid, 100 m (or coarser) cells.
  const cell = Math.pow(10, Math.ceil(Math.log10(b.span / 12)));
  const size = Math.ceil((b.span * 1.6) / cell) * cell;
  const grid = new THREE.GridHelper(size, size / cell, 0x3b5670, 0x22364a);
  grid.position.set((b.e0 + b.e1) / 2, 0, -(b.n0 + b.n1) / 2);
  G.world.add(grid);
  G.gridCell = cell;
  const north = textSprite('N', '#9fc3e6', b.span / 25);
  north.position.set((b.e0 + b.e1) / 2, 0, -(b.n1 + b.span * 0.35));
  G.world.add(north);
  buildSeabed(b);
  // Tracks.
  S.run.vehicles.forEach((v, vi) => {
    const pos = new Float32Array(v.t.length * 3);
    for (let i = 0; i < v.t.length; ++i) pos.set([v.e[i], -v.d[i] * vz(), -v.n[i]], 3 * i);
    G.world.add(fatLine(pos, trackColours(v, mode, vi, tmax, b.d1), 3.5));
    // Its shadow on the surface, in the vehicle's colour: which track is whose.
    const sh = new Float32Array(v.t.length * 3);
    for (let i = 0; i < v.t.length; ++i) sh.set([v.e[i], 0, -v.n[i]], 3 * i);
    const gs = new THREE.BufferGeometry();
    gs.setAttribute('position', new THREE.BufferAttribute(sh, 3));
    G.world.add(new THREE.Line(gs, new THREE.LineBasicMaterial({
      color: VEHICLE_COLOURS[vi % VEHICLE_COLOURS.length], transparent: true, opacity: 0.35 })));
  });
  // Timeline events: small markers where they happened.
  for (const ev of S.run.events) {
    const v = vehicleByName(ev.vehicle);
    if (!v) continue;
    const p = positionAt(v, ev.t);
    const m = new THREE.Mesh(new THREE.OctahedronGeometry(Math.max(b.span / 400, 0.8)),
      new THREE.MeshBasicMaterial({ color: 0xdddddd, transparent: true, opacity: 0.7 }));
    m.position.copy(toScene(p.n, p.e, p.d));
    G.world.add(m);
  }
  if (S.cloud) buildCloud();
  updateSceneLegend(mode, tmax, b.d1);
  S.dirty = true;
}

function buildSeabed(b) {
  const sb = S.run.seabed;
  if (!sb) return;
  if (sb.flat) {
    const w = (b.e1 - b.e0) + b.span * 0.6, h = (b.n1 - b.n0) + b.span * 0.6;
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(w, h, 1, 1),
      new THREE.MeshLambertMaterial({ color: 0x6b5a3a, transparent: true, opacity: 0.55, side: THREE.DoubleSide }));
    plane.rotation.x = -Math.PI / 2;
    plane.position.set((b.e0 + b.e1) / 2, -sb.depth_m * vz(), -(b.n0 + b.n1) / 2);
    G.world.add(plane);
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(plane.geometry),
      new THREE.LineBasicMaterial({ color: 0x9c8660 }));
    edges.rotation.copy(plane.rotation);
    edges.position.copy(plane.position);
    G.world.add(edges);
    const label = textSprite('flat seabed ' + fmt(sb.depth_m, 0) + ' m', '#d8c7a0', b.span / 40);
    label.position.set(b.e1 + b.span * 0.25, -sb.depth_m * vz(), -b.n0);
    G.world.add(label);
    return;
  }
  const geo = new THREE.BufferGeometry();
  const pos = new Float32Array(sb.rows * sb.cols * 3), col = new Float32Array(sb.rows * sb.cols * 3);
  let dmin = Infinity, dmax = -Infinity;
  for (const x of sb.depth) if (x !== null) { dmin = Math.min(dmin, x); dmax = Math.max(dmax, x); }
  for (let r = 0; r < sb.rows; ++r) {
    for (let c = 0; c < sb.cols; ++c) {
      const k = r * sb.cols + c, d = sb.depth[k] === null ? dmax : sb.depth[k];
      pos.set([sb.e0 + c * sb.step, -d * vz(), -(sb.n0 + r * sb.step)], 3 * k);
      const u = (d - dmin) / Math.max(dmax - dmin, 1e-6);
      col.set([0.55 - 0.35 * u, 0.45 - 0.25 * u, 0.30 - 0.1 * u], 3 * k);
    }
  }
  const idx = [];
  for (let r = 0; r + 1 < sb.rows; ++r) {
    for (let c = 0; c + 1 < sb.cols; ++c) {
      const k = r * sb.cols + c;
      idx.push(k, k + 1, k + sb.cols, k + 1, k + sb.cols + 1, k + sb.cols);
    }
  }
  geo.setIndex(idx);
  geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geo.setAttribute('color', new THREE.BufferAttribute(col, 3));
  geo.computeVertexNormals();
  G.world.add(new THREE.Mesh(geo, new THREE.MeshLambertMaterial({ vertexColors: THREE.VertexColors, side: THREE.DoubleSide })));
}

function buildCloud() {
  if (G.cloud) { G.world.remove(G.cloud); G.cloud.geometry.dispose(); G.cloud.material.dispose(); G.cloud = null; }
  const c = S.cloud;
  if (!c || !c.v.length) { updateCloudLegend(); return; }
  const pos = new Float32Array(c.v.length * 3), col = new Float32Array(c.v.length * 3);
  for (let i = 0; i < c.v.length; ++i) {
    pos.set([c.e[i], -c.d[i] * vz(), -c.n[i]], 3 * i);
    col.set(colormap((c.v[i] - c.min) / Math.max(c.max - c.min, 1e-9)), 3 * i);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  G.cloud = new THREE.Points(g, new THREE.PointsMaterial({
    size: Math.max(G.bounds.span / 150, 2), vertexColors: THREE.VertexColors, transparent: true, opacity: 0.8 }));
  G.world.add(G.cloud);
  updateCloudLegend();
}

function legendBar(lo, hi, units, title, from) {
  from = from || 0;
  const box = el('div');
  box.appendChild(el('div', {}, title));
  const c = el('canvas', { width: 180, height: 12 });
  const ctx = c.getContext('2d');
  for (let x = 0; x < 180; ++x) { ctx.fillStyle = cssColour(colormap(from + (1 - from) * x / 179)); ctx.fillRect(x, 0, 1, 12); }
  box.appendChild(c);
  const row = el('div', { style: 'display:flex;justify-content:space-between;width:180px;font-size:11px' });
  row.appendChild(el('span', {}, lo));
  row.appendChild(el('span', {}, hi + (units ? ' ' + units : '')));
  box.appendChild(row);
  return box;
}

function updateSceneLegend(mode, tmax, dmax) {
  const L = document.getElementById('scene-legend');
  L.innerHTML = '';
  if (mode === 'depth') L.appendChild(legendBar(fmt(dmax, 0) + ' m', '0', 'm depth', 'Track colour: depth', TRACK_LO));
  if (mode === 'time') L.appendChild(legendBar('0', fmt(tmax, 0), 's', 'Track colour: sim time', TRACK_LO));
  const who = el('div', { style: 'margin-top:4px' });
  S.run.vehicles.forEach((v, vi) => {
    const s = el('span', { style: 'margin-right:10px' });
    s.appendChild(el('span', { class: 'swatch', style: 'background:' + VEHICLE_COLOURS[vi % VEHICLE_COLOURS.length] }));
    s.appendChild(document.createTextNode(v.name));
    who.appendChild(s);
  });
  L.appendChild(who);
  L.appendChild(el('div', { style: 'font-size:11px;color:#9fb2c6' },
    'grid ' + G.gridCell + ' m · vertical ×' + vz() + ' · ◆ timeline event'));
}

function updateCloudLegend() {
  const L = document.getElementById('cloud-legend');
  L.innerHTML = '';
  const c = S.cloud;
  if (!c) { L.style.display = 'none'; return; }
  L.style.display = '';
  if (!c.v.length) { L.textContent = c.variable + ': no data'; return; }
  L.appendChild(legendBar(fmt(c.min, 2), fmt(c.max, 2), c.units, c.variable + ' (' + c.source + ', ' + c.v.length + ' points)'));
}

function buildAcousticLegend() {
  const L = document.getElementById('acoustic-legend');
  L.innerHTML = '';
  L.appendChild(el('div', { style: 'font-weight:bold' }, 'Acoustic frames'));
  const counts = {};
  for (const f of S.run.frames) counts[f.outcome] = (counts[f.outcome] || 0) + 1;
  for (const o of S.run.outcomes) {
    const row = el('div');
    row.appendChild(el('span', { class: 'swatch', style: 'background:' + OUTCOME_COLOURS[o] }));
    row.appendChild(document.createTextNode(OUTCOME_LABELS[o] + ' (' + (counts[o] || 0) + ')'));
    L.appendChild(row);
  }
  const dat = el('div');
  dat.appendChild(el('span', { class: 'swatch', style: 'background:#fff;height:2px' }));
  const fixes = S.run.dat.filter(d => d.valid).length;
  dat.appendChild(document.createTextNode('DAT fix (range, azimuth) ' + fixes + ' · timeouts ' + (S.run.dat.length - fixes)));
  L.appendChild(dat);
}

function vehicleMarker(colour, size) {
  const g = new THREE.Group();
  const body = new THREE.Mesh(new THREE.ConeGeometry(size * 0.35, size * 1.6, 12),
    new THREE.MeshLambertMaterial({ color: colour, emissive: colour, emissiveIntensity: 0.35 }));
  body.rotation.x = -Math.PI / 2;   // cone tip along -z = north at yaw 0
  g.add(body);
  return g;
}

function updateDynamic() {
  disposeGroup(G.dynamic);
  const b = G.bounds, t = S.t;
  const size = markerSize();
  const pos = {};
  S.run.vehicles.forEach((v, vi) => {
    if (!v.t.length) return;
    const p = positionAt(v, t);
    pos[v.name] = p;
    const colour = VEHICLE_COLOURS[vi % VEHICLE_COLOURS.length];
    const m = vehicleMarker(colour, size);
    m.position.copy(toScene(p.n, p.e, p.d));
    m.rotation.order = 'YXZ';
    m.rotation.y = -p.yaw;                           // heading: clockwise from north
    m.rotation.x = Math.atan(Math.tan(p.pitch) * vz());  // nose up, with the exaggeration
    G.dynamic.add(m);
    const label = textSprite(v.name, colour, size * 1.2);
    label.position.copy(toScene(p.n, p.e, p.d)).add(new THREE.Vector3(0, size * 1.2, 0));
    G.dynamic.add(label);
    // Drop line to the surface.
    const g = new THREE.BufferGeometry().setFromPoints([toScene(p.n, p.e, 0), toScene(p.n, p.e, p.d)]);
    G.dynamic.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.5 })));
  });
  // Acoustic frames on the water (sent, not yet decided) and just decided.
  const segs = [], cols = [];
  for (const f of S.run.frames) {
    if (f.t_tx > t || f.t + LINK_LINGER_S < t) continue;
    const a = pos[f.src];
    if (!a) continue;
    const c = new THREE.Color(OUTCOME_COLOURS[f.outcome]);
    const inFlight = t < f.t;
    const k = inFlight ? 0.45 : 1.0;
    if (f.rx_address < 0 || !pos[f.rx]) {       // refused at the sender: a ring
      const ring = new THREE.Mesh(new THREE.RingGeometry(size * 0.9, size * 1.2, 24),
        new THREE.MeshBasicMaterial({ color: c, side: THREE.DoubleSide }));
      ring.position.copy(toScene(a.n, a.e, a.d));
      ring.rotation.x = -Math.PI / 2;
      G.dynamic.add(ring);
      continue;
    }
    const r = pos[f.rx];
    const pa = toScene(a.n, a.e, a.d), pr = toScene(r.n, r.e, r.d);
    // In flight: drawn from the sender up to where the wavefront is.
    const u = inFlight ? Math.min(1, (t - f.t_tx) / Math.max(f.t - f.t_tx, 1e-3)) : 1;
    const pe = pa.clone().lerp(pr, u);
    segs.push(pa.x, pa.y, pa.z, pe.x, pe.y, pe.z);
    cols.push(c.r * k, c.g * k, c.b * k, c.r, c.g, c.b);
    if (!inFlight && f.kind === 'data') {
      // A decided data frame says what became of it, at the receiver.
      const dot = new THREE.Mesh(new THREE.SphereGeometry(size * 0.3, 10, 8), new THREE.MeshBasicMaterial({ color: c }));
      dot.position.copy(pr);
      G.dynamic.add(dot);
      const label = textSprite(f.src + '→' + f.rx + ': ' + OUTCOME_LABELS[f.outcome], OUTCOME_COLOURS[f.outcome], size * 1.1);
      label.position.copy(pa.clone().lerp(pr, 0.5)).add(new THREE.Vector3(0, size * 1.6, 0));
      G.dynamic.add(label);
    }
  }
  if (segs.length) G.dynamic.add(fatSegments(segs, cols, 4));
  // DAT fixes: where the fix puts the target (range along the measured azimuth / elevation).
  for (const d of S.run.dat) {
    if (d.t > t || d.t + DAT_LINGER_S < t) continue;
    const v = vehicleByName(d.vehicle);
    if (!v) continue;
    const p = positionAt(v, d.t);
    const from = toScene(p.n, p.e, p.d);
    if (!d.valid) {
      const ring = new THREE.Mesh(new THREE.RingGeometry(size * 1.4, size * 1.6, 24),
        new THREE.MeshBasicMaterial({ color: 0x888888, side: THREE.DoubleSide }));
      ring.position.copy(from);
      ring.rotation.x = -Math.PI / 2;
      G.dynamic.add(ring);
      continue;
    }
    const bearing = p.yaw + d.azimuth_rad, el_ = d.elevation_rad + p.pitch * 0;  // elevation is in the body frame
    const horiz = d.range_m * Math.cos(d.elevation_rad);
    const tn = p.n + horiz * Math.cos(bearing), te = p.e + horiz * Math.sin(bearing);
    const td = p.d + d.range_m * Math.sin(el_);
    const to = toScene(tn, te, td);
    const g = new THREE.BufferGeometry().setFromPoints([from, to]);
    const line = new THREE.Line(g, new THREE.LineDashedMaterial({ color: 0xffffff, dashSize: size * 0.6, gapSize: size * 0.4 }));
    line.computeLineDistances();
    G.dynamic.add(line);
    const dot = new THREE.Mesh(new THREE.SphereGeometry(size * 0.3, 10, 8), new THREE.MeshBasicMaterial({ color: 0xffffff }));
    dot.position.copy(to);
    G.dynamic.add(dot);
  }
  S.dirty = true;
}

// Vehicle markers: a size that reads at the current camera distance.
function markerSize() {
  const d = G.camera.position.distanceTo(G.controls.target);
  return Math.max(d / 45, 1.5);
}

// Looks at centre (scene coordinates) from the south-west, above, from `dist`.
function lookAt(c, dist) {
  G.controls.target.copy(c);
  G.camera.position.set(c.x - dist * 0.45, c.y + dist * 0.6, c.z + dist * 0.66);
  G.camera.near = dist / 1000;
  G.camera.far = dist * 100;
  G.camera.updateProjectionMatrix();
  G.controls.update();
}

function frameCamera() {
  const b = G.bounds;
  lookAt(new THREE.Vector3((b.e0 + b.e1) / 2, -b.d1 * vz() / 2, -(b.n0 + b.n1) / 2), b.span * 0.95);
  if (S.run) updateDynamic();
}

// Frames the vehicles at the slider's time (at least 120 m across).
function focusVehicles() {
  const pts = S.run.vehicles.filter(v => v.t.length).map(v => { const p = positionAt(v, S.t); return toScene(p.n, p.e, p.d); });
  if (!pts.length) return;
  const box = new THREE.Box3().setFromPoints(pts);
  const c = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  lookAt(c, Math.max(size.x, size.z, size.y, 40) * 1.8);
  updateDynamic();
}
window.shoal.focusVehicles = () => focusVehicles();
window.shoal.overview = () => frameCamera();

// ---------------------------------------------------------------- strip charts
const Charts = [];
class StripChart {
  constructor(title, units, getter, opts) {
    this.title = title; this.units = units; this.get = getter; this.opts = opts || {};
    this.canvas = el('canvas');
    document.getElementById('charts').appendChild(this.canvas);
    this.canvas.addEventListener('mousedown', e => this.click(e));
    this.canvas.addEventListener('mousemove', e => { if (e.buttons & 1) this.click(e); });
    Charts.push(this);
  }
  resize() {
    this.canvas.width = this.canvas.clientWidth || 600;
    this.canvas.height = this.canvas.clientHeight || 60;
    this.cache = null;
  }
  xOf(t) { return 60 + (this.canvas.width - 70) * t / Math.max(tEnd(), 1e-9); }
  // Sim-time labels along the bottom edge, at a round step.
  timeTicks(ctx, H) {
    ctx.fillStyle = '#7d8fa3';
    ctx.textAlign = 'center';
    const te = tEnd(), step = Math.pow(10, Math.floor(Math.log10(Math.max(te, 1) / 4)));
    const nice = te / step > 10 ? step * 2 : step;
    for (let x = 0; x <= te; x += nice) ctx.fillText(fmt(x, 0) + (x === 0 ? ' s' : ''), this.xOf(x), H - 1);
    ctx.textAlign = 'left';
  }
  click(e) {
    const r = this.canvas.getBoundingClientRect();
    const u = (e.clientX - r.left - 60) / (this.canvas.width - 70);
    setTime(Math.min(1, Math.max(0, u)) * tEnd());
  }
  range() {
    let lo = Infinity, hi = -Infinity;
    for (const v of S.run.vehicles) {
      const ys = this.get(v);
      if (!ys) continue;
      for (const y of ys) if (y !== null && isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
    }
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-6) { lo -= 0.5; hi += 0.5; }
    const pad = (hi - lo) * 0.08;
    return [lo - pad, hi + pad];
  }
  drawBase(ctx, W, H) {
    ctx.fillStyle = '#0f1720';
    ctx.fillRect(0, 0, W, H);
    const [lo, hi] = this.range();
    const inv = this.opts.invert;
    const top = 14, bottom = 13;
    const yOf = y => inv ? top + (H - top - bottom) * (y - lo) / (hi - lo) : H - bottom - (H - top - bottom) * (y - lo) / (hi - lo);
    ctx.strokeStyle = '#22364a';
    ctx.font = '10px DejaVu Sans, Arial';
    ctx.lineWidth = 1;
    ctx.textAlign = 'right';
    ctx.fillStyle = '#7d8fa3';
    const digits = Math.abs(hi - lo) < 2 ? 2 : Math.abs(hi - lo) < 20 ? 1 : 0;
    for (const y of [lo + (hi - lo) * 0.15, hi - (hi - lo) * 0.15]) {
      ctx.beginPath(); ctx.moveTo(60, yOf(y)); ctx.lineTo(W - 10, yOf(y)); ctx.stroke();
      ctx.fillText(fmt(y, digits), 56, yOf(y) + 3);
    }
    ctx.textAlign = 'left';
    ctx.fillStyle = '#9fc3e6';
    ctx.fillText(this.title + (this.units ? ' [' + this.units + ']' : ''), 64, 10);
    // Time ticks, on the bottom chart only.
    if (this.opts.timeAxis) this.timeTicks(ctx, H);
    S.run.vehicles.forEach((v, vi) => {
      const ys = this.get(v);
      if (!ys) return;
      ctx.strokeStyle = VEHICLE_COLOURS[vi % VEHICLE_COLOURS.length];
      ctx.lineWidth = 1.3;
      ctx.beginPath();
      let pen = false;
      for (let i = 0; i < v.t.length; ++i) {
        const y = ys[i];
        if (y === null || !isFinite(y)) { pen = false; continue; }
        const X = this.xOf(v.t[i]), Y = yOf(y);
        if (pen) ctx.lineTo(X, Y); else ctx.moveTo(X, Y);
        pen = true;
      }
      ctx.stroke();
    });
    if (this.opts.events) {
      ctx.fillStyle = '#ffffff';
      for (const ev of S.run.events) ctx.fillRect(this.xOf(ev.t) - 0.5, 0, 1, 5);
    }
  }
  draw() {
    const W = this.canvas.width, H = this.canvas.height, ctx = this.canvas.getContext('2d');
    if (!this.cache) {
      this.drawBase(ctx, W, H);
      this.cache = ctx.getImageData(0, 0, W, H);
    } else {
      ctx.putImageData(this.cache, 0, 0);
    }
    const x = this.xOf(S.t);
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, H); ctx.stroke();
  }
}

// The acoustic strip: one row per receiving vehicle, a tick per frame outcome.
class AcousticChart extends StripChart {
  constructor() { super('acoustic frames at each receiver (colour: outcome; tall: data, short: DAT)', '', null, { timeAxis: true }); }
  range() { return [0, 1]; }
  drawBase(ctx, W, H) {
    ctx.fillStyle = '#0f1720';
    ctx.fillRect(0, 0, W, H);
    ctx.font = '10px DejaVu Sans, Arial';
    ctx.fillStyle = '#9fc3e6';
    ctx.fillText(this.title, 64, 10);
    const names = S.run.vehicles.map(v => v.name);
    const rows = names.length + 1;   // + a row for requests refused at their sender
    const rowH = (H - 26) / rows;
    ctx.textAlign = 'right';
    names.forEach((n, i) => { ctx.fillStyle = '#7d8fa3'; ctx.fillText('→ ' + n, 56, 14 + rowH * (i + 0.7)); });
    ctx.fillStyle = '#7d8fa3';
    ctx.fillText('not sent', 56, 14 + rowH * (names.length + 0.7));
    ctx.textAlign = 'left';
    ctx.strokeStyle = '#1b2a3a';
    for (let i = 0; i <= rows; ++i) { ctx.beginPath(); ctx.moveTo(60, 14 + rowH * i); ctx.lineTo(W - 10, 14 + rowH * i); ctx.stroke(); }
    this.timeTicks(ctx, H);
    for (const f of S.run.frames) {
      let row = names.indexOf(f.rx);
      if (f.rx_address < 0) row = names.length;
      if (row < 0) continue;
      ctx.fillStyle = OUTCOME_COLOURS[f.outcome];
      const h = f.kind === 'data' ? rowH * 0.8 : rowH * 0.45;
      ctx.fillRect(this.xOf(f.t) - 1.5, 14 + rowH * row + (rowH - h) / 2, 3, h);
    }
  }
}

function initCharts() {
  document.getElementById('charts').innerHTML = '';
  Charts.length = 0;
  new StripChart('depth', 'm', v => v.d, { invert: true, events: true });
  new StripChart('pitch', 'deg', v => v.pitch.map(x => x * 180 / Math.PI));
  new StripChart('speed through water', 'm/s', v => v.speed);
  const sensorChart = new StripChart('sensor', '', v => v.sensors[document.getElementById('sensor').value]);
  sensorChart.dynamicTitle = true;
  G.sensorChart = sensorChart;
  new AcousticChart();
  updateSensorTitle();
  for (const c of Charts) c.resize();
}
function updateSensorTitle() {
  const s = document.getElementById('sensor').value;
  G.sensorChart.title = s.replace(/_[a-z0-9]+$/, '').replace(/_/g, ' ');
  G.sensorChart.units = (s.match(/_([a-z0-9]+)$/) || ['', ''])[1];
  G.sensorChart.cache = null;
}

// ---------------------------------------------------------------- side panel
function headingDeg(yaw) { let h = yaw * 180 / Math.PI; while (h < 0) h += 360; while (h >= 360) h -= 360; return h; }

function buildPanel() {
  const r = S.run;
  document.getElementById('title').textContent = r.scenario + ' — seed ' + r.seed;
  const ul = document.getElementById('vehicles');
  ul.innerHTML = '';
  r.vehicles.forEach((v, vi) => {
    const li = el('li', { class: 'vehicle', 'data-name': v.name });
    const name = el('span', { class: 'vname', style: 'color:' + VEHICLE_COLOURS[vi % VEHICLE_COLOURS.length] }, v.name);
    li.appendChild(name);
    li.appendChild(el('span', { class: 'addr' }, v.modem_address >= 0 ? ' modem ' + v.modem_address : ''));
    li.appendChild(el('span', { class: 'pose' }));
    ul.appendChild(li);
  });
  const tl = document.getElementById('timeline');
  tl.innerHTML = '';
  for (const ev of r.events) addEventItem(ev);
  const sel = document.getElementById('sensor');
  if (!sel.options.length) for (const s of r.sensors) sel.appendChild(el('option', { value: s }, s));
  // The first sensor with data (a run without ocean data has no temperature).
  const has = s => r.vehicles.some(v => (v.sensors[s] || []).some(x => x !== null));
  if (!sel.dataset.chosen) sel.value = r.sensors.find(has) || r.sensors[0];
  const cl = document.getElementById('cloud');
  while (cl.options.length > 1) cl.remove(1);
  for (const c of r.clouds) cl.appendChild(el('option', { value: c.id }, c.label));
  buildSummary();
  buildAcousticLegend();
}

function addEventItem(ev) {
  const li = el('li', { class: 'event', 'data-t': String(ev.t) });
  li.appendChild(el('span', { class: 't' }, fmt(ev.t, 1) + ' s'));
  li.appendChild(el('b', {}, ev.vehicle + ' '));
  li.appendChild(document.createTextNode(ev.text));
  li.addEventListener('click', () => setTime(ev.t));
  document.getElementById('timeline').appendChild(li);
}

function buildSummary() {
  const r = S.run, s = r.summary;
  const box = document.getElementById('summary');
  const asserts = document.getElementById('assertions');
  asserts.innerHTML = '';
  const status = document.getElementById('status');
  if (!s) {
    box.textContent = S.live ? 'running… (live)' : 'no summary.json';
    status.textContent = S.live ? 'live' : '';
    return;
  }
  box.textContent = 'status   ' + s.status + '\nmode     ' + s.mode + '\nsim      ' + fmt(s.sim_s, 1) + ' s\nwall     ' +
    fmt(s.wall_s, 2) + ' s\nRTF      ' + fmt(s.rtf, 0) + '\nwindows  ' + s.windows;
  let failed = 0;
  for (const a of (s.assertions || [])) {
    const li = el('li', { class: 'assertion ' + (a.passed ? 'pass' : 'fail') }, a.name);
    li.appendChild(el('span', { class: 'detail' }, a.detail));
    asserts.appendChild(li);
    if (!a.passed) failed++;
  }
  status.innerHTML = '';
  status.appendChild(document.createTextNode(s.status + ' · RTF ' + fmt(s.rtf, 0) + ' · '));
  const n = (s.assertions || []).length;
  status.appendChild(el('span', { class: failed ? 'fail' : 'pass' },
    !n ? 'no assertions' : failed ? failed + ' of ' + n + ' assertions failed' : 'all ' + n + ' assertions passed'));
}

function updatePanel() {
  const t = S.t;
  for (const li of document.querySelectorAll('#vehicles li.vehicle')) {
    const v = vehicleByName(li.dataset.name);
    const pose = li.querySelector('.pose');
    if (!v || !v.t.length) { pose.textContent = 'no data'; continue; }
    const i = sampleIndex(v, t);
    // The readout is the logged STATE at or before the slider time; data-* carry it exactly.
    pose.dataset.t = String(v.t[i]);
    pose.dataset.n = String(v.n[i]);
    pose.dataset.e = String(v.e[i]);
    pose.dataset.d = String(v.d[i]);
    pose.dataset.yaw = String(v.yaw[i]);
    pose.dataset.pitch = String(v.pitch[i]);
    pose.textContent = 't ' + fmt(v.t[i], 1) + ' s  N ' + fmt(v.n[i], 1) + '  E ' + fmt(v.e[i], 1) +
      '  depth ' + fmt(v.d[i], 1) + ' m\nheading ' + fmt(headingDeg(v.yaw[i]), 1) + '°  pitch ' +
      fmt(v.pitch[i] * 180 / Math.PI, 1) + '°  speed ' + fmt(v.speed[i], 2) + ' m/s';
  }
  let current = null;
  for (const li of document.querySelectorAll('#timeline li.event')) {
    const et = Number(li.dataset.t);
    li.classList.toggle('past', et <= t);
    li.classList.remove('current');
    if (et <= t) current = li;
  }
  if (current) current.classList.add('current');
  document.getElementById('clock').textContent = fmt(t, 1) + ' / ' + fmt(tEnd(), 1) + ' s';
}

// ---------------------------------------------------------------- time
function setTime(t) {
  S.t = Math.min(Math.max(0, Number(t)), tEnd());
  const slider = document.getElementById('slider');
  slider.value = String(S.t);
  updateDynamic();
  updatePanel();
  for (const c of Charts) c.draw();
  S.dirty = true;
}

function initTransport() {
  const slider = document.getElementById('slider');
  slider.addEventListener('input', () => setTime(Number(slider.value)));
  const play = document.getElementById('play');
  play.addEventListener('click', () => {
    S.playing = !S.playing;
    if (S.playing && S.t >= tEnd()) setTime(0);
    play.innerHTML = S.playing ? '&#10074;&#10074;' : '&#9654;';
  });
  document.addEventListener('keydown', e => { if (e.code === 'Space' && e.target.tagName !== 'SELECT') { e.preventDefault(); play.click(); } });
  document.getElementById('colour-by').addEventListener('change', buildWorld);
  document.getElementById('focus').addEventListener('click', focusVehicles);
  document.getElementById('overview').addEventListener('click', frameCamera);
  document.getElementById('vz').addEventListener('input', () => {
    document.getElementById('vz-value').textContent = '×' + vz();
    buildWorld(); updateDynamic();
  });
  document.getElementById('sensor').addEventListener('change', e => { e.target.dataset.chosen = '1'; updateSensorTitle(); G.sensorChart.draw(); });
  document.getElementById('cloud').addEventListener('change', e => loadCloud(e.target.value));
}

function updateSlider() {
  const slider = document.getElementById('slider');
  slider.max = String(tEnd());
  slider.step = String(S.run.window_s || 0.2);
}

async function loadCloud(id) {
  if (!id) { S.cloud = null; buildCloud(); S.dirty = true; return; }
  const res = await fetch('/api/cloud?id=' + encodeURIComponent(id) + '&t=' + S.t);
  const j = await res.json();
  if (j.error) { S.cloud = { variable: id, v: [], error: j.error }; } else { S.cloud = j; }
  buildCloud();
  S.dirty = true;
}

// ---------------------------------------------------------------- loop
let lastFrame = null;
function frame(now) {
  if (S.playing && lastFrame !== null) {
    const dt = (now - lastFrame) / 1000 * Number(document.getElementById('speed').value);
    const t = S.t + dt;
    if (t >= tEnd() && !S.live) { S.playing = false; document.getElementById('play').innerHTML = '&#9654;'; }
    setTime(Math.min(t, tEnd()));
  }
  lastFrame = now;
  if (S.cameraMoved && !S.playing) { S.cameraMoved = false; updateDynamic(); }
  if (S.dirty) {
    G.renderer.render(G.scene, G.camera);
    if (!window.shoal.timing.render) mark('render');
    S.dirty = false;
    window.shoal.frames = (window.shoal.frames || 0) + 1;
  }
  requestAnimationFrame(frame);
}

function mark(name) { (window.shoal.timing = window.shoal.timing || {})[name] = Math.round(performance.now()); }

function start(run) {
  mark('json');
  S.run = run;
  // Vertical exaggeration: the tracks' depth range a quarter of their horizontal extent (1..20).
  const b = bounds();
  const vzAuto = Math.round(Math.min(20, Math.max(1, 0.25 * b.span / Math.max(b.d1, 1))));
  document.getElementById('vz').value = String(vzAuto);
  document.getElementById('vz-value').textContent = '×' + vzAuto;
  buildPanel();
  mark('panel');
  initCharts();
  mark('charts');
  updateSlider();
  buildWorld();
  mark('world');
  frameCamera();
  setTime(0);
  mark('time');
  resize();
  requestAnimationFrame(frame);
  window.shoal.ready = true;
  document.body.dataset.ready = '1';
}

// ---------------------------------------------------------------- live
function appendDelta(d) {
  const r = S.run;
  for (const dv of d.vehicles) {
    let v = vehicleByName(dv.name);
    if (!v) { r.vehicles.push(dv); continue; }
    for (const k of ['t', 'n', 'e', 'd', 'depth', 'roll', 'pitch', 'yaw', 'speed', 'lat', 'lon']) v[k] = v[k].concat(dv[k]);
    for (const k in dv.sensors) v.sensors[k] = (v.sensors[k] || []).concat(dv.sensors[k]);
    if (v.modem_address < 0) v.modem_address = dv.modem_address;
  }
  for (const ev of d.events) { r.events.push(ev); addEventItem(ev); }
  r.frames = r.frames.concat(d.frames);
  r.dat = r.dat.concat(d.dat);
  r.pace.sim_s = r.pace.sim_s.concat(d.pace.sim_s);
  r.pace.wall_s = r.pace.wall_s.concat(d.pace.wall_s);
  r.t_end_s = d.t_end_s;
  if (d.acoustic_stats) r.acoustic_stats = d.acoustic_stats;
  if (d.summary) { r.summary = d.summary; buildSummary(); }
}

function startLive() {
  S.live = true;
  document.getElementById('follow-label').hidden = false;
  const src = new EventSource('/api/stream');
  let lastBuild = 0;
  src.addEventListener('snapshot', e => { start(JSON.parse(e.data)); });
  src.addEventListener('delta', e => {
    if (!S.run) return;
    const d = JSON.parse(e.data);
    const hadVehicles = S.run.vehicles.length;
    appendDelta(d);
    if (S.run.vehicles.length !== hadVehicles) buildPanel();
    updateSlider();
    const now = performance.now();
    if (now - lastBuild > 1000) { buildWorld(); if (!hadVehicles) frameCamera(); lastBuild = now; }
    buildAcousticLegend();
    for (const c of Charts) c.cache = null;
    setTime(document.getElementById('follow').checked ? tEnd() : S.t);
  });
  src.addEventListener('end', () => { src.close(); buildWorld(); buildPanel(); setTime(S.t); document.getElementById('status').prepend('ended · '); });
}

// ---------------------------------------------------------------- boot
initScene();
initTransport();
document.getElementById('vz-value').textContent = '×' + vz();
mark('boot');
// The request left in <head> (index.html), while three.js was still being parsed.
(window.shoalRunRequest || fetch('/api/run')).then(r => r.json()).then(run => {
  if (run.live) { startLive(); return; }
  start(run);
}).catch(e => { document.getElementById('status').textContent = 'cannot load the run: ' + e; });
