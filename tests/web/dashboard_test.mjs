// The dashboard in a real browser: Debian's chromium driven by
// playwright-core against a real fringe-server on loopback. Loads the page,
// renders a 2D and a 1D example, checks the image appears and that the
// diagnostics shown match what the gRPC API (the fringe CLI) returns for the
// same scene, triggers bad input and checks the error shown, and writes
// screenshots as test artefacts. Exits non-zero on the first failure.
//
// node dashboard_test.mjs --bin BUILD/bin --examples EXAMPLES_DIR --out ARTEFACT_DIR
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, readFileSync, existsSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const args = Object.fromEntries(
  process.argv.slice(2).reduce((acc, a, i, all) => (a.startsWith('--') ? [...acc, [a.slice(2), all[i + 1]]] : acc), []));
const bin = args.bin, examplesDir = args.examples, out = args.out;
if (!bin || !examplesDir || !out) {
  console.error('usage: node dashboard_test.mjs --bin BUILD/bin --examples DIR --out DIR');
  process.exit(2);
}
mkdirSync(out, { recursive: true });

let failures = 0;
function check(ok, what, detail = '') {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${detail ? ': ' + detail : ''}`);
  if (!ok) failures++;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function waitForFile(path, ms) {
  for (const end = Date.now() + ms; Date.now() < end; await sleep(50)) {
    if (existsSync(path)) return readFileSync(path, 'utf8').trim();
  }
  throw new Error(`${path} did not appear within ${ms} ms`);
}

// An uncompressed scanline EXR's float pixels, interleaved in `order`'s
// channel order (the server's: channel fastest), row 0 first; and its
// channels as the file stores them.
function exrFloats(bytes, order) {
  let at = 8;
  const cstr = () => { const end = bytes.indexOf(0, at); const t = bytes.subarray(at, end).toString(); at = end + 1; return t; };
  let width = 0, height = 0;
  const stored = [];
  for (let name = cstr(); name !== ''; name = cstr()) {
    cstr();
    const size = bytes.readInt32LE(at);
    if (name === 'dataWindow') {
      width = bytes.readInt32LE(at + 12) + 1;
      height = bytes.readInt32LE(at + 16) + 1;
    }
    if (name === 'channels') {
      const save = at;
      at += 4;
      for (let c = cstr(); c !== ''; c = cstr()) { stored.push(c); at += 16; }
      at = save;
    }
    at += 4 + size;
  }
  const ch = stored.length, out = new Float32Array(width * height * ch);
  for (let y = 0; y < height; ++y) {
    const line = Number(bytes.readBigUInt64LE(at + 8 * y));
    stored.forEach((name, s) => {
      const k = order.indexOf(name);
      for (let x = 0; x < width; ++x) out[(y * width + x) * ch + k] = bytes.readFloatLE(line + 8 + 4 * (s * width + x));
    });
  }
  return { values: out, stored };
}

// The floats the CLI writes for a scene (.f32), as the gRPC API gives them.
function cliFloats(grpcAddress, scene) {
  const dir = mkdtempSync(join(tmpdir(), 'fringe-web-f32-'));
  try {
    writeFileSync(join(dir, 'scene.json'), JSON.stringify(scene));
    execFileSync(join(bin, 'fringe'), ['--server', grpcAddress, 'render', join(dir, 'scene.json'), '-o', join(dir, 'out.f32')],
      { stdio: 'ignore' });
    const b = readFileSync(join(dir, 'out.f32'));
    return new Float32Array(b.buffer, b.byteOffset, b.length / 4);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

// The gRPC API's answer for a scene, through the fringe CLI.
function overGrpc(grpcAddress, scene) {
  const dir = mkdtempSync(join(tmpdir(), 'fringe-web-cli-'));
  writeFileSync(join(dir, 'scene.json'), JSON.stringify(scene));
  try {
    const stdout = execFileSync(join(bin, 'fringe'),
      ['--server', grpcAddress, '--json', 'render', join(dir, 'scene.json'), '-o', join(dir, 'out.f32')],
      { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
    return { metadata: JSON.parse(stdout) };
  } catch (e) {
    return { error: String(e.stderr || e.message).trim() };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

const work = mkdtempSync(join(tmpdir(), 'fringe-web-'));
const server = spawn(join(bin, 'fringe-server'),
  ['--listen', '127.0.0.1:0', '--port-file', join(work, 'grpc.port'),
   '--http-listen', '127.0.0.1:0', '--http-port-file', join(work, 'http.port'), '--threads', '2'],
  { stdio: ['ignore', 'inherit', 'inherit'] });
let browser;
try {
  const grpcAddress = `127.0.0.1:${await waitForFile(join(work, 'grpc.port'), 20000)}`;
  const base = `http://127.0.0.1:${await waitForFile(join(work, 'http.port'), 20000)}`;
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--headless', '--disable-gpu', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--no-first-run'],
  });
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));

  await page.goto(base + '/');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 20000 });
  check((await page.textContent('#health')) === 'SERVING', 'health badge says SERVING');
  check((await page.textContent('#server')).startsWith('fringe-server '), 'server version shown');
  const names = await page.$$eval('#example option', (os) => os.map((o) => o.value).filter(Boolean));
  check(names.includes('fig8-rect-psf-mid') && names.includes('double-slit-extended-source'), 'example scenes listed', names.join(' '));

  // The dry run before rendering (issue 18): the plan the Plan RPC gives.
  await page.selectOption('#example', 'fig8-rect-psf-near');
  await page.click('#plan');
  await page.waitForSelector('body[data-planned="1"]', { timeout: 20000 });
  const planned = await page.evaluate(() => ({
    method: document.getElementById('plan-method').textContent,
    time: document.getElementById('plan-time').textContent,
    passes: [...document.querySelectorAll('#plan-passes li')].map((li) => li.textContent),
    budget: document.getElementById('plan-budget').textContent,
  }));
  check(planned.method.startsWith('ANGULAR_SPECTRUM (2D)'), 'plan: the method before rendering', planned.method);
  check(/^[0-9.e+-]+ s \(at most [0-9.e+-]+ s\)/.test(planned.time), 'plan: the predicted time', planned.time);
  check(planned.passes.length === 2 && planned.passes[1].includes('samplingFactor 0.25'),
    'plan: the ladder\'s passes', planned.passes.join(' | '));
  check(planned.budget.includes('checked at render'), 'plan: the error budget by part', planned.budget);
  check((await page.textContent('#diag-method')) === '', 'plan: nothing rendered');

  let rendered = 0;
  async function renderExample(name) {
    await page.selectOption('#example', name);
    await page.click('#render');
    rendered++;
    await page.waitForSelector(`body[data-rendered="${rendered}"]`, { timeout: 60000 });
    await page.waitForFunction(() => document.getElementById('wdf-note').textContent !== 'computing…');
  }

  async function diagnostics() {
    return page.evaluate(() => ({
      method: document.getElementById('diag-method').textContent,
      fresnel: document.getElementById('diag-fresnel').textContent,
      error: document.getElementById('diag-error').textContent,
      warnings: [...document.querySelectorAll('#warnings li.warning b')].map((b) => b.textContent),
      reason: document.getElementById('diag-reason').textContent,
    }));
  }

  function compare(name, shown, scene) {
    const g = overGrpc(grpcAddress, scene);
    if (g.error) return check(false, `${name}: gRPC render`, g.error);
    const m = g.metadata;
    check(shown.method === m.method, `${name}: method matches gRPC`, `${shown.method} vs ${m.method}`);
    check(shown.reason === m.reason, `${name}: reason matches gRPC`);
    check(shown.fresnel === Number(m.fresnelNumber || 0).toPrecision(4),
      `${name}: Fresnel number matches gRPC`, `${shown.fresnel} vs ${m.fresnelNumber}`);
    check(shown.error === Number(m.estimatedError || 0).toPrecision(3),
      `${name}: estimated error matches gRPC`, `${shown.error} vs ${m.estimatedError}`);
    const codes = (m.warnings || []).map((w) => w.code);
    check(JSON.stringify(shown.warnings) === JSON.stringify(codes),
      `${name}: warnings match gRPC`, `${shown.warnings} vs ${codes}`);
  }

  // Tick labels of a figure, as numbers.
  const tickValues = (fig, which) => page.$$eval(`${fig} text.${which}`, (ts) => ts.map((t) => Number(t.textContent)));
  // The mean grey of the image's raster (its pixels as drawn).
  const meanShade = () => page.$eval('#raster', (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let sum = 0;
    for (let i = 0; i < d.length; i += 4) sum += d[i] + d[i + 1] + d[i + 2];
    return sum / (d.length / 4) / 3;
  });
  // A download's file, saved under the artefacts.
  async function downloaded(button) {
    const [d] = await Promise.all([page.waitForEvent('download', { timeout: 20000 }), page.click(button)]);
    const path = join(out, d.suggestedFilename());
    await d.saveAs(path);
    return path;
  }

  // A 2D scene: the image with its axes (issue 20).
  const rect = JSON.parse(readFileSync(join(examplesDir, 'fig8-rect-psf-mid.json'), 'utf8'));
  await renderExample('fig8-rect-psf-mid');
  const fig = await page.$eval('#image-fig', (f) => ({ hidden: f.hasAttribute('hidden'), pixels: f.dataset.pixels,
    images: f.querySelectorAll('image').length }));
  check(!fig.hidden && fig.images === 1 && fig.pixels === `${rect.sensor.pixelsX}x${rect.sensor.pixelsY}`,
    '2D render: the image appears at the sensor size', JSON.stringify(fig));
  const xt = await tickValues('#image-fig', 'xtick'), yt = await tickValues('#image-fig', 'ytick');
  const halfMm = rect.sensor.width * 1e3 / 2;
  check(xt.length >= 3 && Math.min(...xt) >= -halfMm - 1e-9 && Math.max(...xt) <= halfMm + 1e-9 &&
    xt.includes(0) && yt.length >= 3, '2D render: axes ticked in mm over the sensor', `${xt} | ${yt}`);
  check((await page.textContent('#image-fig .xlabel')) === 'x (mm)', '2D render: the x axis labelled');
  // The profile through the middle row, then through the row clicked.
  const rowOf = () => page.$eval('#profile-fig', (f) => Number(f.dataset.row));
  const points = await page.$eval('#profile-fig polyline', (p) => p.getAttribute('points').trim().split(/\s+/).length);
  check(points === rect.sensor.pixelsX && (await rowOf()) === Math.floor(rect.sensor.pixelsY / 2),
    '2D render: a line profile through the middle row', `${points} points, row ${await rowOf()}`);
  const box = await page.$eval('#image-fig', (f) => { const r = f.getBoundingClientRect(); return { x: r.x, y: r.y, w: r.width, h: r.height }; });
  await page.mouse.click(box.x + box.w / 2, box.y + box.h * 0.25);
  const clicked = await rowOf();
  check(clicked < Math.floor(rect.sensor.pixelsY / 2) && clicked > 0, '2D render: clicking moves the profile\'s row',
    `row ${clicked}; ${await page.textContent('#profile-note')}`);
  // Linear, then log: the faint rings lift (a brighter mean), the profile's axis says so.
  const shownImage = () => page.$eval('#image-fig image', (i) => i.getAttribute('href'));
  const linear = await meanShade(), linearImage = await shownImage();
  await page.check('#log');
  const logged = await meanShade();
  check(logged > 2 * linear && (await page.textContent('#profile-fig .ylabel')) === 'log10 I / peak' &&
    (await shownImage()) !== linearImage, '2D render: the log toggle lifts the faint detail',
    `mean ${linear.toFixed(1)} -> ${logged.toFixed(1)}`);
  await page.uncheck('#log');
  check((await shownImage()) === linearImage && (await page.textContent('#profile-fig .ylabel')) === 'I / peak',
    '2D render: and back to linear');
  // Downloads: the EXR with its axes, the server's PNG, the metadata as JSON.
  const exr = await downloaded('#download-exr');
  let exrInfo = '';
  try { exrInfo = execFileSync('oiiotool', ['--info', '-v', exr], { encoding: 'utf8' }); } catch (e) { exrInfo = String(e); }
  check(new RegExp(`${rect.sensor.pixelsX} x +${rect.sensor.pixelsY}, 1 channel, float openexr`).test(exrInfo) && /fringe:xPitch: 7\.8125e-0?6/.test(exrInfo) &&
    exrInfo.includes('fringe:sensorWidth'), 'download: an EXR with the sensor\'s axes', exrInfo.split('\n').slice(0, 3).join(' '));
  const fromPage = exrFloats(readFileSync(exr), ['Y']).values, fromCli = cliFloats(grpcAddress, rect);
  check(fromPage.length === fromCli.length && fromPage.every((v, i) => v === fromCli[i]),
    'download: the EXR\'s floats are the gRPC API\'s, bit for bit', `${fromPage.length} vs ${fromCli.length} values`);
  const png = readFileSync(await downloaded('#download-png'));
  check(png.subarray(1, 4).toString() === 'PNG', 'download: a PNG');
  const meta = JSON.parse(readFileSync(await downloaded('#download-json'), 'utf8'));
  check(meta.metadata && meta.metadata.method === (await page.textContent('#diag-method')) && meta.info.width === rect.sensor.pixelsX,
    'download: the metadata as JSON');
  check(await page.isVisible('#wdf-fig'), '2D render: the WDF picture appears', await page.textContent('#wdf-note'));
  // An RGB image: its EXR stores B, G, R (OpenEXR sorts channels), each the gRPC API's.
  const colour = JSON.parse(readFileSync(join(examplesDir, 'fig10-coded-aperture-colour.json'), 'utf8'));
  await renderExample('fig10-coded-aperture-colour');
  const rgbExr = exrFloats(readFileSync(await downloaded('#download-exr')), ['R', 'G', 'B']);
  const rgbCli = cliFloats(grpcAddress, colour);
  check(rgbExr.stored.join('') === 'BGR' && rgbExr.values.length === rgbCli.length &&
    rgbExr.values.every((v, i) => v === rgbCli[i]), 'download: an RGB EXR, each channel the gRPC API\'s',
    `${rgbExr.stored} ${rgbExr.values.length} vs ${rgbCli.length}`);
  await renderExample('fig8-rect-psf-mid');  // (back: the checks below read the rectangle's)
  // ... as the 4D tiles (issue 17): the note names the grid the server chose.
  const note4d = await page.textContent('#wdf-note');
  check(/^4D: 24 × 24 \(x, y\) cells, each a \(u, v\) tile of \d+ × \d+/.test(note4d) &&
    (await page.textContent('#wdf-title')).includes('W(x, y, u, v)'), '2D render: the WDF shown as 4D tiles', note4d);
  check((await page.$$eval('#cache tbody tr', (rs) => rs.length)) >= 1, 'cache state shown');
  compare('fig8-rect-psf-mid', await diagnostics(), rect);
  check((await page.textContent('#diag-time')).includes('(planned '), 'render: its plan beside the measured time');
  check((await page.textContent('#plan-method')).startsWith(await page.textContent('#diag-method')),
    'render: the plan it began with is shown');
  await page.screenshot({ path: join(out, 'dashboard-2d.png'), fullPage: true });

  // A 1D scene: the line plot.
  const line = JSON.parse(readFileSync(join(examplesDir, 'double-slit-extended-source.json'), 'utf8'));
  await renderExample('double-slit-extended-source');
  check(await page.isVisible('#profile-fig') && !(await page.isVisible('#image-fig')), '1D render: the line plot appears');
  const curve = await page.$eval('#profile-fig polyline', (p) => p.getAttribute('points').trim().split(/\s+/).length);
  check(curve === line.sensor.pixelsX, '1D render: the plot has a curve of every pixel', `${curve} points`);
  const linePasses = await page.$$eval('#plan-passes li', (ls) => ls.map((l) => l.textContent).join(' | '));
  check(!(await page.textContent('#diag-samples')).includes('× 0') && !linePasses.includes('× 0'),
    '1D render: grating samples without "× 0"', `${await page.textContent('#diag-samples')}; ${linePasses}`);
  check((await page.textContent('#wdf-note')).match(/^\d+ × \d+ samples/) !== null &&
    (await page.textContent('#wdf-title')).includes('(x, u)'), '1D render: the (x, u) WDF picture',
    await page.textContent('#wdf-note'));
  const wx = await tickValues('#wdf-fig', 'xtick'), wu = await tickValues('#wdf-fig', 'ytick');
  check(wx.length >= 3 && wu.length >= 3 && (await page.textContent('#wdf-fig .ylabel')).startsWith('u'),
    '1D render: the WDF\'s axes in x (mm) and u', `${wx} | ${wu}`);
  check((await page.$eval('#wdf-fig', (f) => f.dataset.cropped)) === 'true', '1D render: the WDF zoomed to its support');
  compare('double-slit-extended-source', await diagnostics(), line);
  await page.screenshot({ path: join(out, 'dashboard-1d.png'), fullPage: true });

  // A sweep (issue 19): the Talbot grating's carpet over distance, a row a
  // plane on ticked axes, a slider over the planes and the selected plane's
  // profile and diagnostics; a 2D scene's planes as images.
  await page.selectOption('#example', 'talbot-binary-grating');
  await page.click('#sweep-panel summary');
  await page.selectOption('#sweep-parameter', 'DISTANCE');
  await page.fill('#sweep-first', '1e-3');
  await page.fill('#sweep-last', '2e-3');
  await page.fill('#sweep-count', '8');
  await page.click('#sweep');
  await page.waitForSelector('body[data-swept="1"]', { timeout: 60000 });
  const carpet = await page.$eval('#sweep-fig', (f) => ({ ...f.dataset }));
  check(await page.isVisible('#sweep-fig') && carpet.kind === 'carpet' && carpet.planes === '8',
    'sweep: the carpet of 8 planes appears', JSON.stringify(carpet));
  const sy = await tickValues('#sweep-fig', 'ytick');
  check((await page.textContent('#sweep-fig .ylabel')) === 'distance (mm)' && sy.length >= 3 &&
    Math.min(...sy) >= 1 && Math.max(...sy) <= 2, 'sweep: its y axis is the distance in mm', `${sy}`);
  await page.$eval('#sweep-slider', (el) => { el.value = '5'; el.dispatchEvent(new Event('input')); });
  const note = await page.textContent('#sweep-note');
  check((await page.$eval('#sweep-fig', (f) => f.dataset.selected)) === '5' &&
    /^plane 6 of 8: distance \(mm\) = 1\.714/.test(note), 'sweep: the slider selects a plane', note);
  check(await page.isVisible('#sweep-profile') && (await page.textContent('#diag-method')) === 'WDF',
    'sweep: the selected plane\'s profile and diagnostics', await page.textContent('#diag-method'));
  await page.screenshot({ path: join(out, 'dashboard-sweep.png'), fullPage: true });
  await page.fill('#sweep-count', '0');
  await page.click('#sweep');
  await page.waitForSelector('#error:not([hidden])', { timeout: 20000 });
  check((await page.textContent('#error')).includes('axis.count must be 1..4096, got 0'),
    'sweep: a bad count refused naming the field', await page.textContent('#error'));

  // Bad input: the server's error, as gRPC words it.
  await page.fill('#distance', '0');
  await page.click('#render');
  await page.waitForSelector('#error:not([hidden])', { timeout: 20000 });
  const shownError = (await page.textContent('#error')).trim();
  const g = overGrpc(grpcAddress, { ...line, distance: 0 });
  check(Boolean(g.error) && shownError.startsWith('INVALID_ARGUMENT: distance must be > 0'),
    'bad distance: INVALID_ARGUMENT shown', shownError);
  check(Boolean(g.error) && g.error.includes(shownError), 'bad distance: the same message as gRPC',
    `${g.error}`);
  await page.screenshot({ path: join(out, 'dashboard-error.png'), fullPage: true });

  // Bad JSON never leaves the page.
  await page.fill('#grating', '{"slit": ');
  await page.click('#render');
  await page.waitForFunction(() => document.getElementById('error').textContent.includes('grating is not valid JSON'));
  check(true, 'bad grating JSON: refused in the page');

  // (The refused render's HTTP 400 is logged by the browser as a failed resource.)
  check(consoleErrors.filter((e) => !e.includes('status of 400')).length === 0,
    'no script errors on the page', consoleErrors.join(' | '));
} catch (e) {
  check(false, 'dashboard test ran to the end', e.stack || String(e));
} finally {
  if (browser) await browser.close();
  server.kill('SIGTERM');
  const code = await new Promise((r) => server.on('exit', (c) => r(c)));
  check(code === 0, 'server stopped cleanly on SIGTERM', `exit ${code}`);
  rmSync(work, { recursive: true, force: true });
}
console.log(failures ? `${failures} check(s) failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
