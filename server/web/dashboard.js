// The Fringe dashboard: edits a scene, renders it through the server's
// Connect streaming endpoint (progress, then the result), and shows the
// image, the WDF picture, the diagnostics and the cache. Plain browser
// JavaScript, no build step.
'use strict';

const $ = (id) => document.getElementById(id);
const SERVICE = '/fringe.v1.Renderer/';
const GRPC_NAMES = { canceled: 'CANCELLED' };  // Connect spells one code differently
let examples = {};
let abort = null;

// "invalid_argument" -> "INVALID_ARGUMENT", as gRPC names it.
function codeName(code) { return GRPC_NAMES[code] || String(code || 'unknown').toUpperCase(); }

class RpcError extends Error {
  constructor(code, message) { super(message); this.code = code; }
  toString() { return `${codeName(this.code)}: ${this.message}`; }
}

// The request headers: the Connect content type, and the bearer token if one is entered.
function headers(type) {
  const h = { 'Content-Type': type, 'Connect-Protocol-Version': '1' };
  const token = $('token').value.trim();
  if (token) h.Authorization = 'Bearer ' + token;
  return h;
}

async function unary(method, request) {
  const res = await fetch(SERVICE + method, {
    method: 'POST',
    headers: headers('application/json'),
    body: JSON.stringify(request),
  });
  const body = await res.json().catch(() => ({ code: 'unknown', message: `HTTP ${res.status}` }));
  if (!res.ok) throw new RpcError(body.code, body.message);
  return body;
}

function envelope(obj) {
  const payload = new TextEncoder().encode(JSON.stringify(obj));
  const out = new Uint8Array(5 + payload.length);
  new DataView(out.buffer).setUint32(1, payload.length);
  out.set(payload, 5);
  return out;
}

// Calls a server-streaming method; onMessage gets each reply message.
async function stream(method, request, onMessage, signal) {
  const res = await fetch(SERVICE + method, {
    method: 'POST',
    headers: headers('application/connect+json'),
    body: envelope(request),
    signal,
  });
  if (!res.ok) {
    const body = await res.json().catch(() => ({ code: 'unknown', message: `HTTP ${res.status}` }));
    throw new RpcError(body.code, body.message);
  }
  const reader = res.body.getReader();
  let buf = new Uint8Array(0);
  for (;;) {
    const { value, done } = await reader.read();
    if (value) {
      const joined = new Uint8Array(buf.length + value.length);
      joined.set(buf);
      joined.set(value, buf.length);
      buf = joined;
    }
    while (buf.length >= 5) {
      const flags = buf[0];
      const n = new DataView(buf.buffer, buf.byteOffset).getUint32(1);
      if (buf.length < 5 + n) break;
      const msg = JSON.parse(new TextDecoder().decode(buf.subarray(5, 5 + n)));
      buf = buf.slice(5 + n);
      if (flags & 2) {  // end of stream
        if (msg.error) throw new RpcError(msg.error.code, msg.error.message);
        return;
      }
      onMessage(msg);
    }
    if (done) throw new RpcError('unavailable', 'the stream ended without its end message');
  }
}

function pretty(v) { return v === undefined ? '' : JSON.stringify(v, null, 1).replace(/\n\s*/g, ' '); }
function num(v, digits = 4) { return v === undefined || v === null ? '' : Number(v).toPrecision(digits); }

function loadScene(scene) {
  const s = JSON.parse(JSON.stringify(scene));
  $('grating').value = pretty(s.grating);
  $('source').value = s.source ? pretty(s.source) : '';
  $('distance').value = s.distance ?? '';
  $('tolerance').value = s.tolerance ?? 0.01;
  $('method').value = s.method || 'AUTO';
  $('spectrum').value = s.spectrum ? pretty(s.spectrum) : '';
  $('wavelengths').value = s.spectrum && s.spectrum.wavelengths
    ? s.spectrum.wavelengths.map((l) => +(l * 1e9).toPrecision(6)).join(', ') : '';
  for (const k of ['grating', 'source', 'distance', 'tolerance', 'method', 'spectrum']) delete s[k];
  $('rest').value = JSON.stringify(s, null, 1);
}

function parseField(id, what, optional) {
  const text = $(id).value.trim();
  if (!text) {
    if (optional) return undefined;
    throw new RpcError('invalid_argument', `${what}: required`);
  }
  try { return JSON.parse(text); } catch (e) {
    throw new RpcError('invalid_argument', `${what} is not valid JSON: ${e.message}`);
  }
}

// The scene as the form shows it (SCENE.md's format).
function composeScene() {
  const scene = parseField('rest', 'sensor, output and the rest', true) || {};
  scene.grating = parseField('grating', 'grating');
  const source = parseField('source', 'source', true);
  if (source) scene.source = source;
  if ($('distance').value !== '') scene.distance = Number($('distance').value);
  if ($('tolerance').value !== '') scene.tolerance = Number($('tolerance').value);
  scene.method = $('method').value;
  const nm = $('wavelengths').value.trim();
  const spectrum = parseField('spectrum', 'spectrum', true);
  if (nm) {
    scene.spectrum = { wavelengths: nm.split(/[\s,]+/).filter(Boolean).map((v) => Number(v) * 1e-9) };
    if (spectrum && spectrum.weights) scene.spectrum.weights = spectrum.weights;
  } else if (spectrum) {
    scene.spectrum = spectrum;
  }
  return scene;
}

function showError(err) {
  const box = $('error');
  box.textContent = err ? String(err) : '';
  box.hidden = !err;
}

function showDiagnostics(meta, info) {
  const s = meta.sampling || {};
  $('diag-method').textContent = meta.method || '';
  $('diag-reason').textContent = meta.reason || '';
  $('diag-dimension').textContent = `${meta.dimension || ''}: ${meta.dimensionReason || ''}`;
  $('diag-fresnel').textContent = num(meta.fresnelNumber);
  $('diag-angle').textContent = `${num((meta.maxAngle || 0) * 180 / Math.PI, 3)}°`;
  $('diag-error').textContent = num(meta.estimatedError, 3);
  $('diag-basis').textContent = meta.errorBasis || '';
  $('diag-samples').textContent = `${s.gratingSamplesX || 0} × ${s.gratingSamplesY || 0}`;
  $('diag-wavelengths').textContent =
    `${s.wavelengthsRendered || 0} of ${s.wavelengths || 0} rendered${s.wavelengthReason ? ': ' + s.wavelengthReason : ''}`;
  const t = meta.timings || {};
  $('diag-time').textContent = `${num(t.computeSeconds, 3)} s / ${num(t.totalSeconds, 3)} s` +
    (meta.plan ? ` (planned ${num(meta.plan.predictedSeconds, 3)} s)` : '');
  $('diag-request').textContent = `${meta.requestId || ''} (server ${meta.serverVersion || ''}), ${info.width}×${info.height}×${info.channels}`;
  const list = $('warnings');
  list.innerHTML = '';
  for (const w of meta.warnings || []) {
    const li = document.createElement('li');
    li.className = 'warning';
    li.innerHTML = '<b></b> ';
    li.firstChild.textContent = w.code;
    li.append(w.message);
    list.append(li);
  }
  if (!list.children.length) list.innerHTML = '<li class="muted">none</li>';
}

function listInto(id, items) {
  const list = $(id);
  list.innerHTML = '';
  for (const text of items) {
    const li = document.createElement('li');
    li.textContent = text;
    list.append(li);
  }
  if (!list.children.length) list.innerHTML = '<li class="muted">none</li>';
}

// The render's plan (the Plan RPC's reply, or the one a render reports).
function showPlan(plan) {
  const c = plan.choice || {};
  $('plan-method').className = '';
  $('plan-method').textContent = `${c.method || ''} (${c.dimension || ''}): ${c.reason || ''}`;
  $('plan-time').textContent =
    `${num(plan.predictedSeconds, 3)} s (at most ${num(plan.predictedMaxSeconds, 3)} s) on ${plan.threads || 1} thread(s); planned in ${num((plan.planningSeconds || 0) * 1e3, 3)} ms`;
  $('plan-memory').textContent = `${num((plan.memoryBytes || 0) / 1e6, 3)} MB`;
  $('plan-budget').textContent = `${num(plan.errorBudgetTotal || 0, 3)}: ` + (plan.errorBudget || [])
    .map((e) => `${e.part} ${e.measured ? '≤ ' : ''}${num(e.estimate || 0, 2)}`).join(', ');
  listInto('plan-passes', (plan.passes || []).map((p) =>
    `${p.what} by ${p.method} at samplingFactor ${p.samplingFactor}: grating ${p.gratingSamplesX || 0} × ${p.gratingSamplesY || 0}, ${p.wavelengths || 0} wavelength(s), ${num(p.predictedSeconds || 0, 2)} s`));
  listInto('plan-checks', plan.checks || []);
  document.body.dataset.planned = String(Number(document.body.dataset.planned || 0) + 1);
}

async function plan() {
  showError(null);
  let scene;
  try { scene = composeScene(); } catch (e) { showError(e); return; }
  try { showPlan(await unary('Plan', { scene })); } catch (e) { showError(e); }
}

function plotLine(values, info) {
  const c = $('plot'), g = c.getContext('2d');
  const n = info.width, ch = info.channels;
  const series = ch === 3 ? [0, 1, 2] : [-1];
  const colours = ch === 3 ? ['#d32f2f', '#388e3c', '#1976d2'] : ['#1d2430'];
  const at = (i, k) => {
    if (k >= 0) return values[i * ch + k];
    let sum = 0;
    for (let j = 0; j < ch; ++j) sum += values[i * ch + j];
    return sum;
  };
  let peak = 0;
  for (let i = 0; i < n; ++i) for (const k of series) peak = Math.max(peak, at(i, k));
  g.clearRect(0, 0, c.width, c.height);
  series.forEach((k, s) => {
    g.strokeStyle = colours[s];
    g.beginPath();
    for (let i = 0; i < n; ++i) {
      const x = (i + 0.5) / n * c.width, y = c.height - 4 - (peak > 0 ? at(i, k) / peak : 0) * (c.height - 8);
      if (i) g.lineTo(x, y); else g.moveTo(x, y);
    }
    g.stroke();
  });
  c.hidden = false;
}

function floatsOf(base64) {
  const bytes = Uint8Array.from(atob(base64), (ch) => ch.charCodeAt(0));
  return new Float32Array(bytes.buffer, 0, bytes.length / 4);
}

async function refreshCache() {
  try {
    const stats = await unary('GetCacheStats', {});
    const body = $('cache').tBodies[0];
    body.innerHTML = '';
    for (const t of stats.tiers || []) {
      const tr = body.insertRow();
      for (const v of [t.name, t.entries, t.bytes, t.hits, t.misses]) tr.insertCell().textContent = v;
    }
  } catch (e) { showError(e); }
}

// The phase space of the scene's grating: for a 2D scene the paper's
// Figure 7 tiles of W(x, y, u, v) (one (u, v) tile per (x, y) cell), where
// the server gives them (a grating bounded both ways); else the (x, u)
// picture.
async function showWdf(scene, twoD) {
  const img = $('wdf'), note = $('wdf-note'), title = $('wdf-title');
  note.textContent = 'computing…';
  try {
    let w = null;
    if (twoD) {
      try {
        w = await unary('ComputeWdf', { scene, picture: true, fourD: true });
      } catch (e) {
        if (!(e instanceof RpcError) || e.code !== 'invalid_argument') throw e;
      }
    }
    if (w) {
      title.textContent = 'Wigner distribution W(x, y, u, v) just after the grating (4D tiles)';
      note.textContent = `4D: ${w.samplesX} × ${w.samplesY} (x, y) cells, each a (u, v) tile of ` +
        `${w.samplesU} × ${w.samplesV}; ${w.metadata.reason}`;
    } else {
      w = await unary('ComputeWdf', { scene, picture: true, samples: 256 });
      title.textContent = 'Wigner distribution (x, u) just after the grating';
      note.textContent = `${w.samplesX} × ${w.samplesU} samples; ${w.metadata.reason}`;
    }
    img.src = 'data:image/png;base64,' + w.png;
    img.hidden = false;
  } catch (e) {
    img.hidden = true;
    note.textContent = String(e);
  }
}

async function render() {
  showError(null);
  let scene;
  try { scene = composeScene(); } catch (e) { showError(e); return; }
  const oneD = !scene.sensor || !scene.sensor.pixelsY || scene.sensor.pixelsY === 1;
  abort = new AbortController();
  $('render').disabled = true;
  $('cancel').disabled = false;
  const bar = $('progress');
  bar.hidden = false;
  bar.value = 0;
  $('stage').textContent = 'starting…';
  let info = null;
  const parts = [];
  try {
    await stream('Render', { scene, png: true, omitFloats: !oneD }, (m) => {
      if (m.progress) {
        bar.value = m.progress.fraction || 0;
        $('stage').textContent = `${m.progress.stage} ${Math.round(100 * (m.progress.fraction || 0))} %`;
      } else if (m.result) {
        info = m.result.info;
        showDiagnostics(m.result.metadata, info);
        if (m.result.metadata.plan) showPlan(m.result.metadata.plan);
        $('image-empty').hidden = true;
        if (!oneD && m.result.png) {
          $('image').src = 'data:image/png;base64,' + m.result.png;
          $('image').hidden = false;
          $('plot').hidden = true;
        }
      } else if (m.chunk && m.chunk.data) {
        parts.push(floatsOf(m.chunk.data));
      }
    }, abort.signal);
    if (oneD && info) {
      const all = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
      let at = 0;
      for (const p of parts) { all.set(p, at); at += p.length; }
      $('image').hidden = true;
      plotLine(all, info);
    }
    bar.value = 1;
    $('stage').textContent = 'done';
    document.body.dataset.rendered = String(Number(document.body.dataset.rendered || 0) + 1);
    await Promise.all([showWdf(scene, !oneD), refreshCache()]);
  } catch (e) {
    showError(e.name === 'AbortError' ? new RpcError('canceled', 'render cancelled') : e);
    $('stage').textContent = '';
  } finally {
    bar.hidden = true;
    $('render').disabled = false;
    $('cancel').disabled = true;
    abort = null;
  }
}

async function init() {
  $('token').value = sessionStorage.getItem('fringe-token') || '';
  $('token').addEventListener('change', () => {
    sessionStorage.setItem('fringe-token', $('token').value.trim());
    refreshCache();
  });
  $('render').addEventListener('click', render);
  $('plan').addEventListener('click', plan);
  $('cancel').addEventListener('click', () => abort && abort.abort());
  $('cache-refresh').addEventListener('click', refreshCache);
  $('cache-clear').addEventListener('click', async () => {
    try { await unary('ClearCache', { memory: true }); await refreshCache(); } catch (e) { showError(e); }
  });
  $('example').addEventListener('change', () => {
    const name = $('example').value;
    if (examples[name]) loadScene(examples[name]);
  });
  try {
    const info = await unary('GetServerInfo', {});
    $('server').textContent = `fringe-server ${info.version}`;
  } catch (e) { $('server').textContent = String(e); }
  fetch('/healthz').then((r) => r.json()).then((h) => {
    $('health').textContent = h.status;
    $('health').className = 'badge ' + (h.status === 'SERVING' ? 'ok' : 'bad');
  }).catch(() => { $('health').textContent = 'unreachable'; $('health').className = 'badge bad'; });
  examples = await (await fetch('/examples')).json();
  for (const name of Object.keys(examples)) {
    const o = document.createElement('option');
    o.value = o.textContent = name;
    $('example').append(o);
  }
  const first = examples.slit ? 'slit' : Object.keys(examples)[0];
  if (first) { $('example').value = first; loadScene(examples[first]); }
  await refreshCache();
  document.body.dataset.ready = 'true';
}

init();
