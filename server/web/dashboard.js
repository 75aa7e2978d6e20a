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

// A grating grid: "160 × 160", or a line's "240 (1D: along x)".
function samplesText(x, y) { return y ? `${x || 0} × ${y}` : `${x || 0} (1D: along x)`; }

function showDiagnostics(meta, info) {
  const s = meta.sampling || {};
  $('diag-method').textContent = meta.method || '';
  $('diag-reason').textContent = meta.reason || '';
  $('diag-dimension').textContent = `${meta.dimension || ''}: ${meta.dimensionReason || ''}`;
  $('diag-fresnel').textContent = num(meta.fresnelNumber);
  $('diag-angle').textContent = `${num((meta.maxAngle || 0) * 180 / Math.PI, 3)}°`;
  $('diag-error').textContent = num(meta.estimatedError, 3);
  $('diag-basis').textContent = meta.errorBasis || '';
  $('diag-samples').textContent = samplesText(s.gratingSamplesX, s.gratingSamplesY);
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
    `${p.what} by ${p.method} at samplingFactor ${p.samplingFactor}: grating ${samplesText(p.gratingSamplesX, p.gratingSamplesY)}, ${p.wavelengths || 0} wavelength(s), ${num(p.predictedSeconds || 0, 2)} s`));
  listInto('plan-checks', plan.checks || []);
  document.body.dataset.planned = String(Number(document.body.dataset.planned || 0) + 1);
}

async function plan() {
  showError(null);
  let scene;
  try { scene = composeScene(); } catch (e) { showError(e); return; }
  try { showPlan(await unary('Plan', { scene })); } catch (e) { showError(e); }
}

// Shows or hides an element by its hidden attribute (SVG elements have no
// `hidden` property).
function shown(el, on) { el.toggleAttribute('hidden', !on); }

// ---------------------------------------------------------------- figures
// SVG figures: a raster (an image drawn into a canvas) or lines, in a frame
// with ticked axes in the units given (the sensor's mm; the WDF's mm and
// direction u).
const SVGNS = 'http://www.w3.org/2000/svg';
function svgEl(tag, attrs, parent, text) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  if (parent) parent.append(e);
  return e;
}

// About five round ticks over [lo, hi].
function ticks(lo, hi) {
  const span = hi - lo;
  if (!(span > 0)) return [lo];
  let step = Math.pow(10, Math.floor(Math.log10(span / 5)));
  for (const m of [1, 2, 5, 10]) if (span / (step * m) <= 6) { step *= m; break; }
  const out = [];
  for (let t = Math.ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) {
    out.push(Math.abs(t) < step * 1e-9 ? 0 : t);
  }
  return out;
}
const tickText = (t) => String(+t.toPrecision(4));

// Draws into `svg` (cleared): the frame of width x height at the margins,
// x over [x0, x1] to the right, y over [y0, y1] upwards, labelled; then
// calls draw(g, X, Y) with the maps from data to SVG coordinates.
function figure(svg, { width, height, x, y, xLabel, yLabel, draw }) {
  const m = { left: 58, right: 10, top: 8, bottom: 38 };
  svg.innerHTML = '';
  svg.setAttribute('viewBox', `0 0 ${m.left + width + m.right} ${m.top + height + m.bottom}`);
  const X = (v) => m.left + (v - x[0]) / (x[1] - x[0]) * width;
  const Y = (v) => m.top + height - (v - y[0]) / (y[1] - y[0]) * height;
  const plot = { left: m.left, top: m.top, width, height };
  draw(svg, X, Y, plot);
  svgEl('rect', { class: 'frame', x: m.left, y: m.top, width, height }, svg);
  const axis = (values, along) => {
    for (const t of values) {
      if (along === 'x') {
        svgEl('line', { class: 'tick', x1: X(t), x2: X(t), y1: m.top + height, y2: m.top + height + 4 }, svg);
        svgEl('text', { class: 'xtick', x: X(t), y: m.top + height + 15, 'text-anchor': 'middle' }, svg, tickText(t));
      } else {
        svgEl('line', { class: 'tick', x1: m.left - 4, x2: m.left, y1: Y(t), y2: Y(t) }, svg);
        svgEl('text', { class: 'ytick', x: m.left - 6, y: Y(t) + 4, 'text-anchor': 'end' }, svg, tickText(t));
      }
    }
  };
  axis(ticks(Math.min(...x), Math.max(...x)), 'x');
  axis(ticks(Math.min(...y), Math.max(...y)), 'y');
  svgEl('text', { class: 'label xlabel', x: m.left + width / 2, y: m.top + height + 32, 'text-anchor': 'middle' }, svg, xLabel);
  svgEl('text', { class: 'label ylabel', x: 12, y: m.top + height / 2, 'text-anchor': 'middle',
    transform: `rotate(-90 12 ${m.top + height / 2})` }, svg, yLabel);
  shown(svg, true);
  return plot;
}

// ---------------------------------------------------------------- the image
// The last render: its floats (row-major from the top, channel fastest),
// info, metadata, the server's PNG and the scene; the profile's row.
let last = null;
const LOG_DECADES = 4;

// The intensity shown: linear over [0, peak], or log10(v / peak) over
// LOG_DECADES decades, as 0..1.
function shade(v, peak, log) {
  if (!(peak > 0) || !(v > 0)) return 0;
  if (!log) return Math.min(1, v / peak);
  return Math.max(0, 1 + Math.log10(v / peak) / LOG_DECADES);
}
const srgb = (c) => Math.round(255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055));

// The image as RGBA pixels in the #raster canvas: INTENSITY grey, RGB in
// sRGB (scaled by the peak of its channels), SPECTRAL planes summed.
function rasterize(r, log) {
  const { values, info } = r;
  const w = info.width, h = info.height, ch = info.channels, rgb = ch === 3 && info.channelNames.join('') === 'RGB';
  const canvas = $('raster');
  canvas.width = w;
  canvas.height = h;
  const g = canvas.getContext('2d');
  const out = g.createImageData(w, h);
  let peak = 0;
  const level = (i) => {
    if (rgb) return Math.max(values[i * 3], values[i * 3 + 1], values[i * 3 + 2]);
    let sum = 0;
    for (let k = 0; k < ch; ++k) sum += values[i * ch + k];
    return sum;
  };
  for (let i = 0; i < w * h; ++i) peak = Math.max(peak, level(i));
  for (let i = 0; i < w * h; ++i) {
    if (rgb) {
      // The colour as rendered, its brightness on the chosen scale.
      const l = level(i), s = l > 0 ? shade(l, peak, log) / l * peak : 0;
      for (let k = 0; k < 3; ++k) out.data[i * 4 + k] = srgb(Math.min(1, values[i * 3 + k] / peak * s));
    } else {
      const v = srgb(shade(level(i), peak, log));
      out.data[i * 4] = out.data[i * 4 + 1] = out.data[i * 4 + 2] = v;
    }
    out.data[i * 4 + 3] = 255;
  }
  g.putImageData(out, 0, 0);
  return canvas;
}

// The sensor's extent in mm: x over [-W/2, W/2], y over [-H/2, H/2] (row 0 at the top).
function sensorMm(scene, info) {
  const s = scene.sensor || {};
  const wmm = (s.width || 0) * 1e3, hmm = (s.height || 0) * 1e3;
  return { x: [-wmm / 2, wmm / 2], y: [-hmm / 2, hmm / 2], rowMm: (row) => hmm / 2 - (row + 0.5) * hmm / info.height };
}

function showImage() {
  const r = last;
  const log = $('log').checked;
  const oneD = r.info.height <= 1 || !(r.scene.sensor && r.scene.sensor.height);
  $('image').hidden = true;
  if (!r.values) {  // too large to fetch its floats: the server's PNG alone
    shown($('image-fig'), false);
    shown($('profile-fig'), false);
    $('profile-note').textContent = 'the image is too large to fetch its floats here: no axes, log scale or profile';
    if (r.png) { $('image').src = 'data:image/png;base64,' + r.png; $('image').hidden = false; }
    return;
  }
  const axes = sensorMm(r.scene, r.info);
  if (oneD) {
    shown($('image-fig'), false);
  } else {
    r.urls = r.urls || {};
    if (!r.urls[log]) r.urls[log] = rasterize(r, log).toDataURL('image/png');
    const width = 480, height = Math.max(40, Math.min(480, width * (axes.y[1] - axes.y[0]) / (axes.x[1] - axes.x[0])));
    const fig = $('image-fig');
    const plot = figure(fig, {
      width, height, x: axes.x, y: axes.y, xLabel: 'x (mm)', yLabel: 'y (mm)',
      draw: (svg, X, Y, p) => {
        svgEl('image', { href: r.urls[log], x: p.left, y: p.top, width: p.width, height: p.height,
          preserveAspectRatio: 'none' }, svg);
        const y = axes.rowMm(r.row);
        svgEl('line', { class: 'row-mark', x1: p.left, x2: p.left + p.width, y1: Y(y), y2: Y(y) }, svg);
      },
    });
    fig.dataset.pixels = `${r.info.width}x${r.info.height}`;
    fig.dataset.log = String(log);
    fig.onclick = (e) => {
      const box = fig.getBoundingClientRect(), vb = fig.viewBox.baseVal;
      const sy = (e.clientY - box.top) / box.height * vb.height;
      const row = Math.floor((sy - plot.top) / plot.height * r.info.height);
      if (row >= 0 && row < r.info.height) { r.row = row; showImage(); }
    };
  }
  showProfile(axes, oneD, log);
}

// The line through the profile's row (a 1D image's only row): each RGB
// channel in its colour, else the channels summed.
function showProfile(axes, oneD, log) {
  const row = oneD ? 0 : last.row;
  linePlot($('profile-fig'), last.values, last.info, row, axes, log);
  $('profile-note').textContent = oneD ? 'Intensity along x'
    : `Profile through row ${row} (y = ${tickText(axes.rowMm(row))} mm): click the image to move it`;
}

// A row of an image as a line plot in `fig`.
function linePlot(fig, values, info, row, axes, log) {
  const w = info.width, ch = info.channels;
  const rgb = ch === 3 && info.channelNames.join('') === 'RGB';
  const series = rgb ? [[0, '#d32f2f'], [1, '#388e3c'], [2, '#1976d2']] : [[-1, '#1d2430']];
  const at = (i, k) => {
    const base = (row * w + i) * ch;
    if (k >= 0) return values[base + k];
    let sum = 0;
    for (let j = 0; j < ch; ++j) sum += values[base + j];
    return sum;
  };
  let peak = 0;
  for (let i = 0; i < w; ++i) for (const [k] of series) peak = Math.max(peak, at(i, k));
  const y = log ? [-LOG_DECADES, 0] : [0, 1];
  const value = (v) => (log ? Math.max(-LOG_DECADES, Math.log10(Math.max(v, 1e-300) / peak)) : v / peak);
  figure(fig, {
    width: 480, height: 160, x: axes.x, y, xLabel: 'x (mm)',
    yLabel: log ? 'log10 I / peak' : 'I / peak',
    draw: (svg, X, Y) => {
      for (const [k, colour] of series) {
        // Every pixel up to 2048; past that each of 1024 columns' least and
        // most (a long line's peaks kept, its points bounded).
        const pts = [];
        const xOf = (i) => X(axes.x[0] + (i + 0.5) / w * (axes.x[1] - axes.x[0])).toFixed(2);
        if (w <= 2048) {
          for (let i = 0; i < w; ++i) pts.push(`${xOf(i)},${Y(value(at(i, k))).toFixed(2)}`);
        } else {
          for (let c = 0; c < 1024; ++c) {
            const i0 = Math.floor(c * w / 1024), i1 = Math.floor((c + 1) * w / 1024);
            let lo = Infinity, hi = -Infinity;
            for (let i = i0; i < i1; ++i) { const v = at(i, k); lo = Math.min(lo, v); hi = Math.max(hi, v); }
            pts.push(`${xOf(i0)},${Y(value(lo)).toFixed(2)}`, `${xOf(i1 - 1)},${Y(value(hi)).toFixed(2)}`);
          }
        }
        svgEl('polyline', { points: pts.join(' '), fill: 'none', stroke: colour, 'stroke-width': 1.2 }, svg);
      }
    },
  });
  fig.dataset.row = String(row);
}

// ---------------------------------------------------------------- downloads
function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

// An OpenEXR file (scanline, uncompressed, FLOAT channels) of the floats,
// with the sensor's axes as the CLI writes them (fringe:sensorWidth,
// fringe:xFirst, fringe:xPitch, ...: pixel centres, row 0 at the top).
function exrOf(r) {
  const { values, info, scene } = r;
  const w = info.width, h = info.height, ch = info.channels;
  const sensor = scene.sensor || {};
  const px = (sensor.width || 0) / Math.max(1, w), py = h > 1 ? (sensor.height || 0) / h : 0;
  const attributes = {
    'fringe:sensorWidth': sensor.width || 0, 'fringe:sensorHeight': sensor.height || 0,
    'fringe:xFirst': -0.5 * (sensor.width || 0) + 0.5 * px, 'fringe:xPitch': px,
    'fringe:yFirst': h > 1 ? 0.5 * (sensor.height || 0) - 0.5 * py : 0, 'fringe:yPitch': -py,
  };
  const names = info.channelNames.map((n, k) => [n, k]).sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));
  const bytes = [];
  const u8 = (...v) => bytes.push(...v);
  const i32 = (v) => { const b = new Uint8Array(4); new DataView(b.buffer).setInt32(0, v, true); u8(...b); };
  const f32 = (v) => { const b = new Uint8Array(4); new DataView(b.buffer).setFloat32(0, v, true); u8(...b); };
  const f64 = (v) => { const b = new Uint8Array(8); new DataView(b.buffer).setFloat64(0, v, true); u8(...b); };
  const str = (t) => { u8(...new TextEncoder().encode(t), 0); };
  const attr = (name, type, size, write) => { str(name); str(type); i32(size); write(); };
  u8(0x76, 0x2f, 0x31, 0x01);
  i32(2);
  const chlistSize = names.reduce((n, [name]) => n + new TextEncoder().encode(name).length + 1 + 16, 1);
  attr('channels', 'chlist', chlistSize, () => {
    for (const [name] of names) { str(name); i32(2); u8(0, 0, 0, 0); i32(1); i32(1); }
    u8(0);
  });
  attr('compression', 'compression', 1, () => u8(0));
  for (const window of ['dataWindow', 'displayWindow']) {
    attr(window, 'box2i', 16, () => { i32(0); i32(0); i32(w - 1); i32(h - 1); });
  }
  attr('lineOrder', 'lineOrder', 1, () => u8(0));
  attr('pixelAspectRatio', 'float', 4, () => f32(1));
  attr('screenWindowCenter', 'v2f', 8, () => { f32(0); f32(0); });
  attr('screenWindowWidth', 'float', 4, () => f32(1));
  for (const [name, v] of Object.entries(attributes)) attr(name, 'double', 8, () => f64(v));
  u8(0);
  const header = new Uint8Array(bytes);
  const line = 8 + 4 * w * ch;
  const table = 8 * h;
  const out = new Uint8Array(header.length + table + line * h);
  const view = new DataView(out.buffer);
  out.set(header, 0);
  for (let y = 0; y < h; ++y) {
    const at = header.length + table + y * line;
    view.setBigUint64(header.length + 8 * y, BigInt(at), true);
    view.setInt32(at, y, true);
    view.setInt32(at + 4, 4 * w * ch, true);
    let o = at + 8;
    for (const [, k] of names) {
      for (let x = 0; x < w; ++x, o += 4) view.setFloat32(o, values[(y * w + x) * ch + k], true);
    }
  }
  return new Blob([out], { type: 'image/x-exr' });
}

function enableDownloads(on) {
  for (const id of ['download-exr', 'download-png', 'download-json']) $(id).disabled = !on;
  if (on && !last.values) $('download-exr').disabled = true;
  if (on && !last.png) $('download-png').disabled = true;
}

const stem = () => ($('example').value || 'scene');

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
  const fig = $('wdf-fig'), note = $('wdf-note'), title = $('wdf-title');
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
    const picture = new Image();
    if (w) {
      picture.src = 'data:image/png;base64,' + w.png;
      title.textContent = 'Wigner distribution W(x, y, u, v) just after the grating (4D tiles)';
      note.textContent = `4D: ${w.samplesX} × ${w.samplesY} (x, y) cells, each a (u, v) tile of ` +
        `${w.samplesU} × ${w.samplesV}; ${w.metadata.reason}`;
      await picture.decode();
      // The tiles over the grating: a cell's (x, y) at its tile's centre.
      const xs = [w.xOrigin - w.xPitch / 2, w.xOrigin + (w.samplesX - 0.5) * w.xPitch].map((v) => v * 1e3);
      const ys = [w.yOrigin - w.yPitch / 2, w.yOrigin + (w.samplesY - 0.5) * w.yPitch].map((v) => v * 1e3);
      drawWdf(picture, { sx: 0, sy: 0, sw: picture.naturalWidth, sh: picture.naturalHeight },
        xs, ys, 'x (mm), a (u, v) tile per cell', 'y (mm)');
    } else {
      w = await unary('ComputeWdf', { scene, picture: true, samples: 256 });
      picture.src = 'data:image/png;base64,' + w.png;
      title.textContent = 'Wigner distribution (x, u) just after the grating';
      await picture.decode();
      // Zoomed to where W is (a rectangle's support is a thin band of a wide x range).
      const crop = support(picture);
      const zx = picture.naturalWidth / w.samplesX, zu = picture.naturalHeight / w.samplesU;
      const xAt = (px) => (w.xOrigin + (px / zx - 0.5) * w.xPitch) * 1e3;
      const uAt = (py) => (w.uOrigin + (w.samplesU - 0.5 - py / zu) * w.uPitch) * 1e-3;
      drawWdf(picture, crop, [xAt(crop.sx), xAt(crop.sx + crop.sw)], [uAt(crop.sy + crop.sh), uAt(crop.sy)],
        'x (mm)', 'u (cycles/mm)');
      fig.dataset.cropped = String(crop.sw < picture.naturalWidth || crop.sh < picture.naturalHeight);
      note.textContent = `${w.samplesX} × ${w.samplesU} samples` +
        (fig.dataset.cropped === 'true' ? ', shown where W is' : '') + `; ${w.metadata.reason}`;
    }
  } catch (e) {
    shown(fig, false);
    note.textContent = String(e);
  }
}

// The bounding box of the picture's pixels away from its background (its
// corner's colour, white for W = 0), widened by a tenth.
function support(picture) {
  const c = document.createElement('canvas');
  c.width = picture.naturalWidth;
  c.height = picture.naturalHeight;
  const g = c.getContext('2d');
  g.drawImage(picture, 0, 0);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  const bg = [d[0], d[1], d[2]];
  let x0 = c.width, x1 = -1, y0 = c.height, y1 = -1;
  for (let y = 0; y < c.height; ++y) {
    for (let x = 0; x < c.width; ++x) {
      const i = (y * c.width + x) * 4;
      if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 24) {
        x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
    }
  }
  if (x1 < 0) return { sx: 0, sy: 0, sw: c.width, sh: c.height };
  const mx = Math.ceil((x1 - x0 + 1) / 10) + 1, my = Math.ceil((y1 - y0 + 1) / 10) + 1;
  const sx = Math.max(0, x0 - mx), sy = Math.max(0, y0 - my);
  return { sx, sy, sw: Math.min(c.width, x1 + 1 + mx) - sx, sh: Math.min(c.height, y1 + 1 + my) - sy };
}

function drawWdf(picture, crop, x, y, xLabel, yLabel) {
  const c = document.createElement('canvas');
  c.width = crop.sw;
  c.height = crop.sh;
  c.getContext('2d').drawImage(picture, crop.sx, crop.sy, crop.sw, crop.sh, 0, 0, crop.sw, crop.sh);
  const width = 480, height = Math.max(120, Math.min(480, width * crop.sh / crop.sw));
  figure($('wdf-fig'), {
    width, height, x, y, xLabel, yLabel,
    draw: (svg, X, Y, p) => svgEl('image', { href: c.toDataURL('image/png'), x: p.left, y: p.top,
      width: p.width, height: p.height, preserveAspectRatio: 'none' }, svg),
  });
}

// The image's channels: INTENSITY 1, RGB 3, SPECTRAL one per wavelength
// (a band's or illuminant's count; the server's most where unknown).
function channelsOf(scene) {
  if (scene.output === 'RGB') return 3;
  if (scene.output !== 'SPECTRAL') return 1;
  const sp = scene.spectrum || {};
  if (sp.wavelengths) return sp.wavelengths.length;
  const counted = sp.band || sp.illuminant || sp.blackbody;
  return counted && counted.count ? counted.count : 256;
}

// Floats are fetched (for the axes, the log scale, the profile and the EXR)
// up to this many values; a larger image is shown from the server's PNG.
const MAX_FLOATS = 1 << 22;

async function render() {
  showError(null);
  let scene;
  try { scene = composeScene(); } catch (e) { showError(e); return; }
  const s = scene.sensor || {};
  const expected = (s.pixelsX || 0) * (s.pixelsY || 1) * channelsOf(scene);
  abort = new AbortController();
  $('render').disabled = true;
  $('cancel').disabled = false;
  enableDownloads(false);
  const bar = $('progress');
  bar.hidden = false;
  bar.value = 0;
  $('stage').textContent = 'starting…';
  let result = null;
  const parts = [];
  try {
    await stream('Render', { scene, png: true, omitFloats: expected > MAX_FLOATS }, (m) => {
      if (m.progress) {
        bar.value = m.progress.fraction || 0;
        $('stage').textContent = `${m.progress.stage} ${Math.round(100 * (m.progress.fraction || 0))} %`;
      } else if (m.result) {
        result = m.result;
        showDiagnostics(m.result.metadata, m.result.info);
        if (m.result.metadata.plan) showPlan(m.result.metadata.plan);
      } else if (m.chunk && m.chunk.data) {
        parts.push(floatsOf(m.chunk.data));
      }
    }, abort.signal);
    if (result) {
      const info = result.info;
      let values = null;
      if (Number(info.floatCount || 0) > 0) {
        values = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
        let at = 0;
        for (const p of parts) { values.set(p, at); at += p.length; }
      }
      last = { values, info, scene, metadata: result.metadata, png: result.png, row: Math.floor(info.height / 2) };
      $('image-empty').hidden = true;
      showImage();
      enableDownloads(true);
    }
    bar.value = 1;
    $('stage').textContent = 'done';
    document.body.dataset.rendered = String(Number(document.body.dataset.rendered || 0) + 1);
    const oneD = !scene.sensor || !scene.sensor.pixelsY || scene.sensor.pixelsY === 1;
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

// ---------------------------------------------------------------- sweeps
// The last sweep: its scene, axis, info, planes (each its header and
// floats) and summary, and the plane the slider selects.
let sweepLast = null;
const SWEEP_UNITS = {
  DISTANCE: ['distance (mm)', 1e3], ANGLE_X: ['angle x (mrad)', 1e3],
  SOURCE_X: ['source x (mm)', 1e3], WAVELENGTH: ['wavelength (nm)', 1e9],
};

// Sensible first and last values for the chosen parameter, from the scene.
function defaultSweepRange() {
  const p = $('sweep-parameter').value;
  const d = Number($('distance').value) || 0.01;
  const [first, last] = p === 'DISTANCE' ? [d / 10, d] : p === 'WAVELENGTH' ? [450e-9, 650e-9]
    : p === 'ANGLE_X' ? [0, 0.01] : [-1e-3, 1e-3];
  $('sweep-first').value = String(first);
  $('sweep-last').value = String(last);
}

async function sweep() {
  showError(null);
  let scene;
  try { scene = composeScene(); } catch (e) { showError(e); return; }
  const axis = {
    parameter: $('sweep-parameter').value, first: Number($('sweep-first').value),
    last: Number($('sweep-last').value), count: Number($('sweep-count').value),
  };
  abort = new AbortController();
  for (const id of ['render', 'sweep', 'plan']) $(id).disabled = true;
  $('cancel').disabled = false;
  const bar = $('progress');
  bar.hidden = false;
  bar.value = 0;
  $('stage').textContent = 'starting…';
  const planes = [];
  let info = null, summary = null, current = null;
  try {
    await stream('RenderSweep', { scene, axis }, (m) => {
      if (m.progress && !planes.length) {
        $('stage').textContent = `${m.progress.stage} ${Math.round(100 * (m.progress.fraction || 0))} %`;
      } else if (m.info) {
        info = m.info;
      } else if (m.plane) {
        current = { ...m.plane, parts: [] };
        planes.push(current);
        bar.value = planes.length / axis.count;
        $('stage').textContent = `plane ${planes.length} of ${axis.count}`;
      } else if (m.chunk && m.chunk.data && current) {
        current.parts.push(floatsOf(m.chunk.data));
      } else if (m.summary) {
        summary = m.summary;
      }
    }, abort.signal);
    for (const p of planes) {
      p.values = new Float32Array(p.parts.reduce((n, q) => n + q.length, 0));
      let at = 0;
      for (const q of p.parts) { p.values.set(q, at); at += q.length; }
      delete p.parts;
    }
    sweepLast = { scene, axis, info, planes, summary, selected: 0 };
    showSweep();
    $('stage').textContent = `${planes.length} planes, ${info.method} (${num(summary.timings.computeSeconds, 3)} s)`;
    document.body.dataset.swept = String(Number(document.body.dataset.swept || 0) + 1);
  } catch (e) {
    showError(e.name === 'AbortError' ? new RpcError('canceled', 'sweep cancelled') : e);
    $('stage').textContent = '';
  } finally {
    bar.hidden = true;
    for (const id of ['render', 'sweep', 'plan']) $(id).disabled = false;
    $('cancel').disabled = true;
    abort = null;
  }
}

// A line's planes as a carpet (rows the planes, the first at the top) with
// the selected plane marked; a 2D plane as its image. Below: the selected
// plane's profile; its diagnostics in the panel.
function showSweep() {
  const s = sweepLast, n = s.planes.length;
  if (!n) return;
  const log = $('log').checked;
  const first = s.planes[0], w = first.info.width, h = first.info.height;
  const [label, unit] = SWEEP_UNITS[s.axis.parameter] || ['value', 1];
  const values = s.planes.map((p) => (p.value || 0) * unit);
  const slider = $('sweep-slider');
  slider.max = String(n - 1);
  slider.value = String(s.selected);
  $('sweep-title').hidden = false;
  $('sweep-box').hidden = false;
  const axes = sensorMm(s.scene, first.info);
  const p = s.planes[s.selected];
  const fig = $('sweep-fig');
  if (h <= 1) {
    const ch = first.info.channels, carpet = new Float32Array(w * n);
    s.planes.forEach((q, r) => {
      for (let i = 0; i < w; ++i) {
        let sum = 0;
        for (let k = 0; k < ch; ++k) sum += q.values[i * ch + k];
        carpet[r * w + i] = sum;
      }
    });
    const url = rasterize({ values: carpet, info: { width: w, height: n, channels: 1, channelNames: ['Y'] } }, log)
      .toDataURL('image/png');
    const y = n > 1 ? [values[n - 1], values[0]] : [values[0] - 1, values[0] + 1];
    const plot = figure(fig, {
      width: 480, height: 260, x: axes.x, y, xLabel: 'x (mm)', yLabel: label,
      draw: (svg, X, Y, pl) => {
        svgEl('image', { href: url, x: pl.left, y: pl.top, width: pl.width, height: pl.height,
          preserveAspectRatio: 'none' }, svg);
        const row = pl.top + (s.selected + 0.5) / n * pl.height;
        svgEl('line', { class: 'row-mark', x1: pl.left, x2: pl.left + pl.width, y1: row, y2: row }, svg);
      },
    });
    fig.dataset.kind = 'carpet';
    fig.onclick = (e) => {
      const box = fig.getBoundingClientRect(), vb = fig.viewBox.baseVal;
      const sy = (e.clientY - box.top) / box.height * vb.height;
      const row = Math.floor((sy - plot.top) / plot.height * n);
      if (row >= 0 && row < n) { s.selected = row; showSweep(); }
    };
  } else {
    const url = rasterize({ values: p.values, info: p.info }, log).toDataURL('image/png');
    figure(fig, {
      width: 480, height: Math.max(40, Math.min(480, 480 * (axes.y[1] - axes.y[0]) / (axes.x[1] - axes.x[0]))),
      x: axes.x, y: axes.y, xLabel: 'x (mm)', yLabel: 'y (mm)',
      draw: (svg, X, Y, pl) => svgEl('image', { href: url, x: pl.left, y: pl.top, width: pl.width,
        height: pl.height, preserveAspectRatio: 'none' }, svg),
    });
    fig.dataset.kind = 'stack';
    fig.onclick = null;
  }
  fig.dataset.planes = String(n);
  fig.dataset.selected = String(s.selected);
  linePlot($('sweep-profile'), p.values, p.info, Math.floor(h / 2), axes, log);
  $('sweep-note').textContent = `plane ${s.selected + 1} of ${n}: ${label} = ${tickText(values[s.selected])}; ` +
    `${p.metadata.method}, estimated error ${num(p.metadata.estimatedError, 2)}. ${s.info.reason}; ${s.info.reuse}`;
  showDiagnostics(p.metadata, p.info);
}

async function init() {
  $('token').value = sessionStorage.getItem('fringe-token') || '';
  $('token').addEventListener('change', () => {
    sessionStorage.setItem('fringe-token', $('token').value.trim());
    refreshCache();
  });
  $('render').addEventListener('click', render);
  $('plan').addEventListener('click', plan);
  $('sweep').addEventListener('click', sweep);
  $('sweep-parameter').addEventListener('change', defaultSweepRange);
  $('sweep-panel').addEventListener('toggle', () => { if (!$('sweep-first').value) defaultSweepRange(); });
  $('sweep-slider').addEventListener('input', () => {
    if (sweepLast) { sweepLast.selected = Number($('sweep-slider').value); showSweep(); }
  });
  $('cancel').addEventListener('click', () => abort && abort.abort());
  $('cache-refresh').addEventListener('click', refreshCache);
  $('log').addEventListener('change', () => { if (last) showImage(); if (sweepLast) showSweep(); });
  $('download-exr').addEventListener('click', () => download(`${stem()}.exr`, exrOf(last)));
  $('download-png').addEventListener('click', () => download(`${stem()}.png`,
    new Blob([Uint8Array.from(atob(last.png), (c) => c.charCodeAt(0))], { type: 'image/png' })));
  $('download-json').addEventListener('click', () => download(`${stem()}.json`, new Blob(
    [JSON.stringify({ scene: last.scene, info: last.info, metadata: last.metadata }, null, 1)],
    { type: 'application/json' })));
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
