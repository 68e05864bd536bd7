// dqcad view: the shaded model, its frames as instanced triads, a t-scrubber, colour maps and
// the model's parameters. Live mode talks to the dqcad view server; embedded mode (a
// self-contained HTML file or a notebook cell) reads window.DQCAD_EMBED.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';

const embed = window.DQCAD_EMBED || null;
const $ = (id) => document.getElementById(id);
const canvas = $('view');
const stage = $('stage');

const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
renderer.setClearColor(0xeef0f4, 1);
const labels = new CSS2DRenderer();
labels.domElement.style.position = 'absolute';
labels.domElement.style.top = '0';
labels.domElement.style.pointerEvents = 'none';
stage.appendChild(labels.domElement);

const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(35, 1, 0.1, 1e5);
camera.up.set(0, 0, 1);
scene.add(camera);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
const keyLight = new THREE.DirectionalLight(0xffffff, 2.2);
keyLight.position.set(0.6, 0.8, 1.0);
camera.add(keyLight); // the light follows the camera: the side you look at is always lit
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;

const world = new THREE.Group();
scene.add(world);
const frameGroup = new THREE.Group();
world.add(frameGroup);

const state = {
  version: -1, seq: -1, status: 'building', model: null, meshGeometry: null, scene: null,
  fieldValues: {}, triads: { control: null, samples: null, scrub: null, bench: null },
  labelObjects: [], renderedAt: null, renderedVersion: -1, cameraFitted: false, diag: 1,
  schema: null, values: {}, error: null, lastBuildTime: null,
};
let needsRender = true;
const requestRender = () => { needsRender = true; };
controls.addEventListener('change', () => { requestRender(); saveCamera(); });

// ---- helpers ------------------------------------------------------------------------------

function f32(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

function resize() {
  const w = stage.clientWidth, h = stage.clientHeight;
  renderer.setSize(w, h, false);
  labels.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);

const cameraKey = () => 'dqcad-view-camera:' + (state.schema ? state.schema.model : 'embedded');
function saveCamera() {
  if (!state.cameraFitted) return;
  try {
    localStorage.setItem(cameraKey(), JSON.stringify({
      p: camera.position.toArray(), t: controls.target.toArray(),
    }));
  } catch (e) { /* storage may be off (file:// pages, notebooks) */ }
}
function restoreCamera() {
  try {
    const saved = JSON.parse(localStorage.getItem(cameraKey()) || 'null');
    if (saved && saved.p && saved.t) {
      camera.position.fromArray(saved.p);
      controls.target.fromArray(saved.t);
      controls.update();
      return true;
    }
  } catch (e) { /* ignore */ }
  return false;
}

function fitCamera(bounds) {
  const lo = new THREE.Vector3(...bounds[0]), hi = new THREE.Vector3(...bounds[1]);
  const centre = lo.clone().add(hi).multiplyScalar(0.5);
  const radius = Math.max(hi.clone().sub(lo).length() / 2, 1e-3);
  const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.2;
  const dir = new THREE.Vector3(1.0, -1.3, 0.85).normalize();
  camera.position.copy(centre).addScaledVector(dir, distance);
  controls.target.copy(centre);
  controls.update();
}

function updateClipping() {
  const d = Math.max(state.diag, 1e-3);
  camera.near = d / 500;
  camera.far = d * 200;
  camera.updateProjectionMatrix();
}

// ---- colour maps --------------------------------------------------------------------------

const DIVERGING = [[0.19, 0.35, 0.75], [0.55, 0.70, 0.90], [0.93, 0.93, 0.93],
  [0.95, 0.65, 0.45], [0.75, 0.20, 0.18]];
const SEQUENTIAL = [[0.80, 0.12, 0.12], [0.96, 0.55, 0.18], [0.98, 0.88, 0.35],
  [0.55, 0.80, 0.45], [0.45, 0.65, 0.85]];
const PLAIN = [0.62, 0.70, 0.82];
const MISSING = [0.72, 0.72, 0.74];

function ramp(stops, x) {
  const s = Math.min(Math.max(x, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(s), stops.length - 2), f = s - i;
  return stops[i].map((v, k) => v + (stops[i + 1][k] - v) * f);
}

function colourOf(field, value) {
  if (!Number.isFinite(value)) return MISSING;
  const [a, b] = field.range;
  const x = b > a ? (value - a) / (b - a) : 0.5;
  return ramp(field.diverging ? DIVERGING : SEQUENTIAL, x);
}

function fmt(v) {
  if (!Number.isFinite(v)) return String(v);
  const a = Math.abs(v);
  if (a === 0) return '0';
  if (a >= 100) return v.toFixed(0);
  if (a >= 10) return v.toFixed(1);
  if (a >= 1) return v.toFixed(2);
  return v.toPrecision(2);
}

function showLegend(mode) {
  const field = state.scene && state.scene.fields[mode];
  const legend = $('legend');
  if (!field) { legend.hidden = true; return; }
  legend.hidden = false;
  $('legend-title').textContent = `${field.label} (${field.unit})`;
  const stops = field.diverging ? DIVERGING : SEQUENTIAL;
  const css = stops.map((c, i) => `rgb(${c.map((v) => Math.round(v * 255)).join(',')}) ` +
    `${((i * 100) / (stops.length - 1)).toFixed(0)}%`);
  $('legend-bar').style.background = `linear-gradient(to top, ${css.join(', ')})`;
  const ticks = $('legend-ticks');
  ticks.textContent = '';
  const [a, b] = field.range;
  for (let i = 0; i <= 4; i++) {
    const v = a + ((b - a) * i) / 4;
    const span = document.createElement('span');
    span.style.top = `${100 - i * 25}%`;
    span.textContent = (i === 4 && field.capped ? '≥ ' : '') + fmt(v);
    ticks.appendChild(span);
  }
  let note = field.diverging
    ? 'turn about the frame Z per mm along a sweep\'s path or a net\'s u; signed, right-handed' : '';
  if (mode === 'fold') {
    note = 'distance to folding over itself: a section to its bend\'s centre, a thickened ' +
      'wall to its centre of curvature';
    if (field.min !== null && field.min !== undefined) note += `; smallest ${fmt(field.min)} mm`;
  }
  note += '. Grey: no frames there (not a sweep, loft or thickened net).';
  $('legend-note').textContent = note;
}

// ---- the model ----------------------------------------------------------------------------

const material = new THREE.MeshStandardMaterial({
  color: 0xffffff, vertexColors: true, roughness: 0.55, metalness: 0.05, side: THREE.DoubleSide,
  polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
});
let modelMesh = null;

function colourGeometry() {
  if (!state.meshGeometry) return;
  const mode = $('colour').value;
  const base = state.meshGeometry;
  const n = base.getAttribute('position').count;
  const colours = new Float32Array(n * 3);
  const field = state.scene && state.scene.fields[mode];
  const values = field ? state.fieldValues[mode] : null;
  for (let i = 0; i < n; i++) {
    const c = values ? colourOf(field, values[i]) : PLAIN;
    colours[3 * i] = c[0]; colours[3 * i + 1] = c[1]; colours[3 * i + 2] = c[2];
  }
  base.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  // the server sends normals that are sharp along edges and smooth elsewhere
  if (!base.getAttribute('normal')) base.computeVertexNormals();
  if (modelMesh && modelMesh.geometry !== base) {
    modelMesh.geometry.dispose();
    modelMesh.geometry = base;
  } else if (!modelMesh) {
    modelMesh = new THREE.Mesh(base, material);
    world.add(modelMesh);
  }
  showLegend(mode);
  requestRender();
}

function setXray() {
  const on = $('xray').checked;
  material.transparent = on;
  material.opacity = on ? 0.35 : 1.0;
  material.depthWrite = !on;
  material.needsUpdate = true;
  requestRender();
}

// ---- triads ---------------------------------------------------------------------------------

function triadGeometry() {
  // three thin boxes along x (red), y (green), z (blue) from the origin, length 1
  const parts = [];
  const colours = [[0.86, 0.12, 0.12], [0.10, 0.62, 0.16], [0.12, 0.28, 0.90]];
  const w = 0.07;
  for (let axis = 0; axis < 3; axis++) {
    const size = [w, w, w];
    size[axis] = 1;
    const box = new THREE.BoxGeometry(...size).toNonIndexed();
    const offset = [0, 0, 0];
    offset[axis] = 0.5;
    box.translate(...offset);
    const n = box.getAttribute('position').count;
    const c = new Float32Array(n * 3);
    for (let i = 0; i < n; i++) c.set(colours[axis], 3 * i);
    box.setAttribute('color', new THREE.BufferAttribute(c, 3));
    parts.push(box);
  }
  const merged = new THREE.BufferGeometry();
  for (const name of ['position', 'normal', 'color']) {
    const arrays = parts.map((p) => p.getAttribute(name).array);
    const total = arrays.reduce((s, a) => s + a.length, 0);
    const out = new Float32Array(total);
    let k = 0;
    for (const a of arrays) { out.set(a, k); k += a.length; }
    merged.setAttribute(name, new THREE.BufferAttribute(out, 3));
  }
  return merged;
}
const TRIAD = triadGeometry();
const triadMaterial = new THREE.MeshLambertMaterial({ vertexColors: true });

function makeTriads(matrices, scale, name) {
  // one InstancedMesh: one draw call however many triads
  const count = matrices.length / 16;
  const mesh = new THREE.InstancedMesh(TRIAD, triadMaterial, Math.max(count, 1));
  mesh.count = count;
  mesh.name = name;
  const m = new THREE.Matrix4(), s = new THREE.Matrix4().makeScale(scale, scale, scale);
  for (let i = 0; i < count; i++) {
    m.fromArray(matrices, 16 * i).multiply(s);
    mesh.setMatrixAt(i, m);
  }
  mesh.instanceMatrix.needsUpdate = true;
  mesh.frustumCulled = false;
  return mesh;
}

function spacing(matrices) {
  // median distance from each frame origin to its nearest neighbour (a subsample when many)
  const n = matrices.length / 16;
  if (n < 2) return state.diag * 0.1;
  const step = Math.max(1, Math.floor(n / 200));
  const d = [];
  for (let i = 0; i < n; i += step) {
    let best = Infinity;
    for (let j = 0; j < n; j++) {
      if (j === i) continue;
      const dx = matrices[16 * i + 12] - matrices[16 * j + 12];
      const dy = matrices[16 * i + 13] - matrices[16 * j + 13];
      const dz = matrices[16 * i + 14] - matrices[16 * j + 14];
      const dist = Math.hypot(dx, dy, dz);
      if (dist > 1e-9 && dist < best) best = dist;
    }
    if (Number.isFinite(best)) d.push(best);
  }
  d.sort((a, b) => a - b);
  return d.length ? d[Math.floor(d.length / 2)] : state.diag * 0.1;
}

function concat(arrays) {
  const total = arrays.reduce((s, a) => s + a.length, 0);
  const out = new Float32Array(total);
  let k = 0;
  for (const a of arrays) { out.set(a, k); k += a.length; }
  return out;
}

function clearFrames() {
  for (const child of [...frameGroup.children]) {
    frameGroup.remove(child);
    if (child.isInstancedMesh) child.dispose();
    if (child.geometry && child.geometry !== TRIAD) child.geometry.dispose();
  }
  state.labelObjects = [];
  state.triads.control = state.triads.samples = state.triads.scrub = null;
}

function labelStride(shape, count) {
  if (shape) return [Math.max(1, Math.ceil(shape[0] / 5)), Math.max(1, Math.ceil(shape[1] / 6))];
  return [Math.max(1, Math.ceil(count / 16)), 1];
}

function buildFrames() {
  clearFrames();
  const sets = (state.scene && state.scene.frameSets) || [];
  const controls_ = [], samples_ = [];
  let controlScale = Infinity, sampleScale = Infinity;
  const lines = [];
  for (const [si, fs] of sets.entries()) {
    const c = f32(fs.control), s = f32(fs.samples);
    if (fs.controlCount) {
      controls_.push(c);
      controlScale = Math.min(controlScale, 0.45 * spacing(c));
      // the control polygon (rows and columns of a net)
      const shape = fs.shape || [1, fs.controlCount];
      const closed = Array.isArray(fs.closed) ? fs.closed : [false, !!fs.closed];
      const at = (i, j) => [c[16 * (i * shape[1] + j) + 12], c[16 * (i * shape[1] + j) + 13],
        c[16 * (i * shape[1] + j) + 14]];
      for (let i = 0; i < shape[0]; i++) {
        for (let j = 0; j < shape[1]; j++) {
          if (j + 1 < shape[1] || closed[1]) lines.push(...at(i, j), ...at(i, (j + 1) % shape[1]));
          if (fs.shape && (i + 1 < shape[0] || closed[0])) {
            lines.push(...at(i, j), ...at((i + 1) % shape[0], j));
          }
        }
      }
      // labels: a sparse, even subset, so a dense net stays readable
      const [ri, rj] = labelStride(fs.shape, fs.controlCount);
      // around a closed direction the last label would sit beside the first: stop a stride short
      const endI = closed[0] ? shape[0] - ri + 1 : shape[0];
      const endJ = closed[1] ? shape[1] - rj + 1 : shape[1];
      for (let i = 0; i < endI; i += ri) {
        for (let j = 0; j < endJ; j += rj) {
          const div = document.createElement('div');
          div.className = 'frame-label';
          const prefix = sets.length > 1 ? `${si}:` : '';
          div.textContent = prefix + (fs.shape ? `${i},${j}` : `${j}`);
          const label = new CSS2DObject(div);
          label.position.set(...at(i, j));
          if (fs.shape) {
            // a net's frame Z is its surface normal: the label faces where Z points
            const k = 16 * (i * shape[1] + j);
            label.userData.normal = new THREE.Vector3(c[k + 8], c[k + 9], c[k + 10]);
          }
          frameGroup.add(label);
          state.labelObjects.push(label);
        }
      }
    }
    if (fs.sampleCount) {
      samples_.push(s);
      sampleScale = Math.min(sampleScale, 0.6 * spacing(s));
    }
  }
  const cap = state.diag * 0.06, floor = state.diag * 0.008;
  if (controls_.length) {
    const scale = Math.min(Math.max(controlScale, floor), cap);
    state.triads.control = makeTriads(concat(controls_), scale, 'control triads');
    frameGroup.add(state.triads.control);
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.Float32BufferAttribute(lines, 3));
    const poly = new THREE.LineSegments(geo, new THREE.LineBasicMaterial({
      color: 0x39414f, transparent: true, opacity: 0.45,
    }));
    poly.name = 'control polygon';
    frameGroup.add(poly);
    state.triads.polygon = poly;
  }
  if (samples_.length) {
    const scale = Math.min(Math.max(sampleScale, floor * 0.5), cap * 0.5);
    state.triads.samples = makeTriads(concat(samples_), scale, 'sampled triads');
    frameGroup.add(state.triads.samples);
  }
  buildScrubber();
  applyToggles();
}

function applyToggles() {
  const showC = $('show-control').checked, showS = $('show-samples').checked;
  if (state.triads.control) state.triads.control.visible = showC;
  if (state.triads.polygon) state.triads.polygon.visible = showC;
  if (state.triads.samples) state.triads.samples.visible = showS;
  const showL = showC && $('show-labels').checked;
  for (const l of state.labelObjects) l.visible = showL;
  requestRender();
}

// ---- t-scrubber -------------------------------------------------------------------------------

function buildScrubber() {
  const curves = (state.scene && state.scene.curves) || [];
  $('scrub-section').hidden = curves.length === 0;
  if (!curves.length) return;
  state.curves = curves.map((c) => ({ t: f32(c.t), m: f32(c.matrices), twist: f32(c.twist) }));
  const mesh = makeTriads(new Float32Array(16 * curves.length), 1, 'scrubber triads');
  mesh.renderOrder = 2;
  state.triads.scrub = mesh;
  frameGroup.add(mesh);
  updateScrubber();
}

function updateScrubber() {
  const t = parseFloat($('scrub').value);
  $('scrub-t').textContent = t.toFixed(3);
  if (!state.curves || !state.triads.scrub) return;
  const scale = Math.max(state.diag * 0.08, 1e-3);
  const lines = [];
  const m = new THREE.Matrix4(), s = new THREE.Matrix4().makeScale(scale, scale, scale);
  const pos = new THREE.Vector3(), quat = new THREE.Quaternion(), sc = new THREE.Vector3();
  const euler = new THREE.Euler();
  state.curves.forEach((c, k) => {
    const n = c.t.length;
    const x = t * (n - 1), i = Math.min(Math.floor(x), n - 2), f = x - i;
    const a = new THREE.Matrix4().fromArray(c.m, 16 * i);
    const b = new THREE.Matrix4().fromArray(c.m, 16 * (i + 1));
    const pa = new THREE.Vector3(), qa = new THREE.Quaternion(), pb = new THREE.Vector3();
    const qb = new THREE.Quaternion();
    a.decompose(pa, qa, sc);
    b.decompose(pb, qb, sc);
    pos.copy(pa).lerp(pb, f);
    quat.copy(qa).slerp(qb, f);
    m.compose(pos, quat, new THREE.Vector3(1, 1, 1));
    state.triads.scrub.setMatrixAt(k, m.clone().multiply(s));
    euler.setFromQuaternion(quat, 'XYZ');
    const deg = (r) => THREE.MathUtils.radToDeg(r).toFixed(0).padStart(5);
    const twist = c.twist[i] + (c.twist[i + 1] - c.twist[i]) * f;
    const prefix = state.curves.length > 1 ? `curve ${k}\n` : '';
    lines.push(prefix +
      `x y z ${[pos.x, pos.y, pos.z].map((v) => v.toFixed(1).padStart(7)).join('')} mm\n` +
      `rx ry rz ${deg(euler.x)}${deg(euler.y)}${deg(euler.z)}°\n` +
      `twist ${twist.toFixed(3).padStart(8)} deg/mm`);
  });
  state.triads.scrub.instanceMatrix.needsUpdate = true;
  $('scrub-readout').textContent = lines.join('\n');
  requestRender();
}

// ---- parameters -------------------------------------------------------------------------------

function buildParams(schema, values) {
  const form = $('params');
  const key = JSON.stringify(schema.parameters.map((p) => [p.name, p.type, p.min, p.max, p.gt,
    p.lt, p.choices]));
  if (form.dataset.key === key) {
    // same inputs: only show the values the server built with
    for (const p of schema.parameters) setInput(p, values[p.name]);
    return;
  }
  form.dataset.key = key;
  form.textContent = '';
  $('params-section').hidden = schema.parameters.length === 0;
  for (const p of schema.parameters) {
    const div = document.createElement('div');
    div.className = 'param';
    const title = document.createElement('div');
    title.innerHTML = '<span class="name"></span> <span class="unit"></span>';
    title.querySelector('.name').textContent = p.name;
    title.querySelector('.unit').textContent = p.unit ? `(${p.unit})` : '';
    div.appendChild(title);
    const row = document.createElement('div');
    row.className = 'row';
    div.appendChild(row);
    const low = p.min ?? p.gt, high = p.max ?? p.lt;
    let input;
    if (p.choices) {
      input = document.createElement('select');
      for (const c of p.choices) {
        const o = document.createElement('option');
        o.value = JSON.stringify(c);
        o.textContent = String(c);
        input.appendChild(o);
      }
      row.appendChild(input);
    } else if (p.type === 'bool') {
      input = document.createElement('input');
      input.type = 'checkbox';
      row.appendChild(input);
    } else if (p.type === 'int' || p.type === 'float') {
      input = document.createElement('input');
      input.type = 'number';
      input.step = p.step ?? (p.type === 'int' ? 1 : 'any');
      if (low !== undefined) input.min = low;
      if (high !== undefined) input.max = high;
      if (low !== undefined && high !== undefined) {
        const range = document.createElement('input');
        range.type = 'range';
        range.min = low;
        range.max = high;
        range.step = p.step ?? (p.type === 'int' ? 1 : niceStep(high - low));
        range.dataset.param = p.name;
        range.addEventListener('input', () => { input.value = range.value; });
        range.addEventListener('change', () => { input.value = range.value; submitParams(); });
        row.appendChild(range);
        input.range = range;
      }
      row.appendChild(input);
    } else {
      input = document.createElement('input');
      input.type = 'text';
      row.appendChild(input);
    }
    input.name = p.name;
    input.dataset.param = p.name;
    input.param = p;
    input.addEventListener('change', () => {
      if (input.range) input.range.value = input.value;
      submitParams();
    });
    if (p.help) {
      const help = document.createElement('div');
      help.className = 'help';
      // [ ] includes the bound, ( ) excludes it (gt/lt), as the error messages write them
      const open = p.min == null ? '(' : '[', close = p.max == null ? ')' : ']';
      const bounds = low !== undefined || high !== undefined
        ? ` ${open}${low ?? '−∞'} … ${high ?? '∞'}${close}` : '';
      help.textContent = p.help + bounds;
      div.appendChild(help);
    }
    form.appendChild(div);
    setInput(p, values[p.name]);
  }
}

function niceStep(span) {
  // a round step giving at least 100 slider positions: 0.1 for a span of 49, 1 for 360, ...
  return Math.pow(10, Math.floor(Math.log10(Math.max(span, 1e-9) / 100)));
}

function setInput(p, value) {
  const input = $('params').elements.namedItem(p.name);
  if (!input || value === undefined || document.activeElement === input) return;
  if (p.choices) input.value = JSON.stringify(value);
  else if (p.type === 'bool') input.checked = !!value;
  else if (Array.isArray(value)) input.value = value.join(', ');
  else input.value = value;
  if (input.range) input.range.value = value;
}

function readParams() {
  const out = {};
  for (const input of $('params').elements) {
    const p = input.param;
    if (!p) continue;
    if (p.choices) out[p.name] = JSON.parse(input.value);
    else if (p.type === 'bool') out[p.name] = input.checked;
    else if (p.type === 'int' || p.type === 'float') out[p.name] = Number(input.value);
    else out[p.name] = input.value;
  }
  return out;
}

async function submitParams() {
  if (embed) return;
  setStatus('building', 'building…');
  await fetch('/api/params', {
    method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ values: readParams() }),
  });
}

// ---- state from the server --------------------------------------------------------------------

function setStatus(kind, text) {
  const el = $('status');
  el.dataset.status = kind;
  el.textContent = text;
}

function showError(error) {
  const box = $('error');
  if (!error) { box.hidden = true; return; }
  box.hidden = false;
  $('error-title').textContent = state.version > 0
    ? 'Build failed: showing the last good model' : 'Build failed';
  $('error-where').textContent = error.file
    ? `${error.file}${error.line ? ':' + error.line : ''}` : '';
  $('error-text').textContent = error.error || '';
}

async function loadModel(glb, sceneJson) {
  const gltf = await new GLTFLoader().parseAsync(glb, '');
  if (state.timing) state.timing.parsed = Date.now();
  let mesh = null;
  gltf.scene.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
  const geometry = mesh.geometry; // in the file's mm, Z up (the node matrix is not applied)
  state.meshGeometry = geometry;
  state.scene = sceneJson;
  state.fieldValues = {};
  for (const [name, f] of Object.entries(sceneJson.fields || {})) state.fieldValues[name] = f32(f.values);
  const [lo, hi] = sceneJson.bounds;
  state.diag = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) || 1;
  updateClipping();
  for (const opt of $('colour').options) {
    opt.disabled = opt.value !== 'plain' && !(sceneJson.fields || {})[opt.value];
  }
  if ($('colour').selectedOptions[0].disabled) $('colour').value = 'plain';
  colourGeometry();
  if (state.timing) state.timing.shaded = Date.now();
  // frames, curves and bounds unchanged (a new wall thickness, say): keep the triads, labels
  // and scrubber as they are instead of building them again
  const framesKey = JSON.stringify([sceneJson.frameSets, sceneJson.curves, sceneJson.bounds]);
  if (framesKey !== state.framesKey) {
    state.framesKey = framesKey;
    buildFrames();
    state.framesBuilt = (state.framesBuilt || 0) + 1;
  }
  if (!state.cameraFitted) {
    // a sweep's path runs inside the solid: start see-through so its frames show
    $('xray').checked = (sceneJson.curves || []).length > 0;
    setXray();
    if (!restoreCamera()) fitCamera(sceneJson.bounds);
    state.cameraFitted = true;
  }
  $('info').textContent = `${sceneJson.triangleCount.toLocaleString()} triangles` +
    (state.lastBuildTime != null ? ` · built in ${state.lastBuildTime.toFixed(2)} s` : '');
  requestRender();
}

async function onState(snap) {
  if (snap.seq <= state.seq) return;
  state.seq = snap.seq;
  if (snap.schema) {
    state.schema = snap.schema;
    $('model-name').textContent = snap.schema.name + '.py';
    $('model-description').textContent = snap.schema.description || '';
    document.title = `${snap.schema.name} · dqcad view`;
    buildParams(snap.schema, snap.values || {});
    for (const kind of ['stl', '3mf', 'step']) {
      $('dl-' + kind).href = `/api/download/${snap.schema.name}.${kind}`;
    }
  }
  state.lastBuildTime = snap.buildTime;
  showError(snap.status === 'error' ? snap.error : null);
  if (snap.status === 'building') setStatus('building', 'building…');
  else if (snap.status === 'error') setStatus('error', 'build failed');
  if (snap.version > state.version && snap.status !== 'building') {
    const version = snap.version;
    state.timing = { event: Date.now() };
    const [glb, sceneJson] = await Promise.all([
      fetch(`/api/model.glb?v=${version}`).then((r) => r.arrayBuffer()),
      fetch(`/api/scene.json?v=${version}`).then((r) => r.json()),
    ]);
    if (version <= state.version) return;
    state.timing.fetched = Date.now();
    state.version = version;
    await loadModel(glb, sceneJson);
    state.timing.loaded = Date.now();
    state.pendingVersion = version;
  }
  if (snap.status === 'ready') setStatus('ready', `ready · version ${state.version}`);
  state.status = snap.status;
  state.error = snap.status === 'error' ? snap.error : null;
}

let queue = Promise.resolve();
function connect() {
  const events = new EventSource('/api/events');
  events.addEventListener('state', (e) => {
    const snap = JSON.parse(e.data);
    queue = queue.then(() => onState(snap)).catch((err) => console.error(err));
  });
  events.onerror = () => {
    if (events.readyState !== EventSource.CLOSED) {
      setStatus('error', 'connection to dqcad view lost; retrying…');
      return;
    }
    // refused (not a lost connection, which EventSource retries itself): say why, try later
    const controller = new AbortController();
    fetch('/api/events', { signal: controller.signal }).then(async (r) => {
      const reason = r.ok ? '' : (await r.text()).trim();
      controller.abort();
      setStatus('error', reason || 'dqcad view closed the update stream; reconnecting…');
      setTimeout(connect, r.ok ? 0 : 5000);
    }).catch(() => {
      setStatus('error', 'dqcad view is not running; reload the page once it is');
      setTimeout(connect, 5000);
    });
  };
}

function hideBackLabels() {
  // labels have no depth test: hide those behind the surface. A net's label shows when its
  // frame's Z (the surface normal) faces the camera; a curve's when it is on the near half
  if (!state.labelObjects.length || !state.scene) return;
  const show = $('show-control').checked && $('show-labels').checked;
  const [lo, hi] = state.scene.bounds;
  const centre = new THREE.Vector3(...lo).add(new THREE.Vector3(...hi)).multiplyScalar(0.5);
  const view = centre.clone().sub(camera.position).normalize();
  const p = new THREE.Vector3();
  for (const label of state.labelObjects) {
    const normal = label.userData.normal;
    let front;
    if (normal) front = p.copy(camera.position).sub(label.position).dot(normal) > 0;
    else front = p.copy(label.position).sub(centre).dot(view) < 0;
    label.visible = show && ($('xray').checked || front);
  }
}

// ---- render loop ----------------------------------------------------------------------------

function frame() {
  if (needsRender) {
    needsRender = false;
    renderer.render(scene, camera);
    hideBackLabels();
    labels.render(scene, camera);
    state.lastCalls = renderer.info.render.calls;
    if (state.pendingVersion !== undefined) {
      state.renderedVersion = state.pendingVersion;
      state.renderedAt = Date.now();
      state.pendingVersion = undefined;
    }
  }
  requestAnimationFrame(frame);
}

for (const id of ['show-control', 'show-samples', 'show-labels']) $(id).addEventListener('change', applyToggles);
$('xray').addEventListener('change', setXray);
const fitView = () => { if (state.scene) { fitCamera(state.scene.bounds); saveCamera(); } };
$('fit').addEventListener('click', fitView);
canvas.addEventListener('dblclick', fitView);
$('colour').addEventListener('change', colourGeometry);
$('scrub').addEventListener('input', updateScrubber);

// what tests and the benchmark read (and the bench's 10,000-triad scene)
window.dqcadViewer = {
  THREE, renderer, scene, camera, state,
  info: () => ({
    version: state.version, renderedVersion: state.renderedVersion, renderedAt: state.renderedAt,
    status: state.status, error: state.error, calls: state.lastCalls,
    triangles: state.scene ? state.scene.triangleCount : 0, timing: state.timing,
    framesBuilt: state.framesBuilt || 0,
  }),
  requestRender,
  benchTriads(count) {
    // count random triads in one InstancedMesh, everything else hidden; returns draw calls
    const m = new Float32Array(16 * count);
    const mat = new THREE.Matrix4(), q = new THREE.Quaternion(), e = new THREE.Euler();
    for (let i = 0; i < count; i++) {
      e.set(i * 0.7, i * 1.3, i * 0.11);
      q.setFromEuler(e);
      mat.compose(new THREE.Vector3((i % 100) * 2, Math.floor(i / 100) * 2, 0), q,
        new THREE.Vector3(1, 1, 1));
      mat.toArray(m, 16 * i);
    }
    world.visible = false;
    if (state.triads.bench) scene.remove(state.triads.bench);
    state.triads.bench = makeTriads(m, 1.5, 'bench triads');
    scene.add(state.triads.bench);
    fitCamera([[0, 0, 0], [200, 200, 0]]);
    renderer.render(scene, camera);
    return { calls: renderer.info.render.calls, instances: state.triads.bench.count,
      triangles: renderer.info.render.triangles };
  },
};

resize();
requestAnimationFrame(frame);
if (embed) {
  const bytes = Uint8Array.from(atob(embed.glb), (ch) => ch.charCodeAt(0));
  state.schema = embed.schema;
  $('model-name').textContent = embed.title;
  $('model-description').textContent = embed.description || '';
  $('params-section').hidden = true;
  $('downloads').hidden = true;
  state.version = 1;
  loadModel(bytes.buffer, embed.scene).then(() => {
    setStatus('ready', 'static view (no live reload)');
    state.status = 'ready';
    state.pendingVersion = 1;
  });
} else {
  connect();
}
