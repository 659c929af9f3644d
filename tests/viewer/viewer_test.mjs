// Headless check of a page written by `mocapz view`:
//   NODE_PATH=OUT_DIR/node_modules node tests/viewer/viewer_test.mjs PAGE.html POSITIONS.csv FRAME SCREENSHOT.png
// OUT_DIR is src/viewer/build.sh's output folder (playwright-core is resolved from NODE_PATH);
// POSITIONS.csv is `mocapz extract --motion NAME -o x.csv` of the same motion. The browser is
// Debian's Chromium, /usr/bin/chromium, or $CHROMIUM.
// Checks: no console error, page error or network request; mocapzViewer.ready resolves; play,
// pause and speed move the frame; FRAME shows and is screenshotted, with the skeleton drawn
// (enough pixels off the background, some in the joints' own colours); positions("decoded", f)
// equals the CSV to 1e-3 cm on every frame; with an original, errors(FRAME) is the distance
// between the two skeletons' points, without one errors() is null and the page says so.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { pathToFileURL } from 'node:url';

const TOLERANCE_CM = 1e-3;
const NO_ORIGINAL_NOTE = 'no original: error colours need --against';

const [pagePath, csvPath, frameArg, shotPath] = process.argv.slice(2);
if (!shotPath || !/^\d+$/.test(frameArg)) {
  console.error('usage: NODE_PATH=OUT_DIR/node_modules node viewer_test.mjs PAGE.html POSITIONS.csv FRAME SCREENSHOT.png');
  process.exit(2);
}
const FRAME = Number(frameArg);
const problems = [];
const fail = (msg) => { problems.push(msg); };

// The data as the page carries it: the test knows point names and whether an original is there.
function pageData(html) {
  const m = html.match(/<script id="mocapz-data" type="application\/json">([\s\S]*?)<\/script>/);
  if (!m) throw new Error(`${pagePath}: no <script id="mocapz-data"> element`);
  return JSON.parse(m[1]);
}

// frame,joint,x,y,z rows → per frame, flat [x,y,z,...] in point order (names checked).
function readCsv(text, names) {
  const lines = text.split(/\r?\n/).filter((l) => l !== '');
  if (lines[0] !== 'frame,joint,x,y,z') throw new Error(`${csvPath}: header is "${lines[0]}", expected frame,joint,x,y,z`);
  const frames = [];
  lines.slice(1).forEach((line, i) => {
    const cells = line.split(',');
    const f = Number(cells[0]), joint = cells.slice(1, -3).join(','), xyz = cells.slice(-3).map(Number);
    if (cells.length < 5 || !Number.isInteger(f) || xyz.some((v) => !Number.isFinite(v)))
      throw new Error(`${csvPath}:${i + 2}: cannot read "${line}"`);
    if (f === frames.length) frames.push([]);
    const row = frames[f];
    if (f !== frames.length - 1 || row.length / 3 >= names.length) throw new Error(`${csvPath}:${i + 2}: frame ${f} out of order`);
    if (joint !== names[row.length / 3]) throw new Error(`${csvPath}:${i + 2}: joint "${joint}", the page's point ${row.length / 3} is "${names[row.length / 3]}"`);
    row.push(...xyz);
  });
  if (frames.some((row) => row.length !== names.length * 3)) throw new Error(`${csvPath}: a frame lacks points`);
  return frames;
}

// Pixel statistics of the screenshot inside the canvas: decoded in the page itself.
async function pixelStats(page, png, rect, colors) {
  return page.evaluate(async ({ b64, rect, colors }) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = new OffscreenCanvas(rect.width, rect.height), ctx = c.getContext('2d');
    ctx.drawImage(img, -rect.x, -rect.y);
    const px = ctx.getImageData(0, 0, rect.width, rect.height).data;
    const counts = new Map();
    for (let i = 0; i < px.length; i += 4) {
      const key = (px[i] << 16) | (px[i + 1] << 8) | px[i + 2];
      counts.set(key, (counts.get(key) || 0) + 1);
    }
    const bgKey = [...counts].sort((a, b) => b[1] - a[1])[0][0];
    const bg = [bgKey >> 16, (bgKey >> 8) & 255, bgKey & 255];
    let off = 0, joint = 0;
    for (let i = 0; i < px.length; i += 4) {
      const p = [px[i], px[i + 1], px[i + 2]];
      if (p.reduce((s, v, q) => s + Math.abs(v - bg[q]), 0) > 30) off++;
      if (colors.some((col) => col.every((v, q) => Math.abs(v - p[q]) <= 8))) joint++;
    }
    return { total: px.length / 4, background: bg, off, joint };
  }, { b64: png.toString('base64'), rect, colors });
}

async function check(browser, data, csv) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const url = pathToFileURL(path.resolve(pagePath)).href;
  page.on('console', (m) => { if (m.type() === 'error') fail(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => fail(`page error: ${e.message}`));
  page.on('request', (r) => { if (r.url() !== url && !r.url().startsWith('data:')) fail(`the page fetched ${r.url()}`); });
  await page.goto(url);
  await page.waitForFunction(() => window.mocapzViewer, null, { timeout: 30000 });
  await page.evaluate(() => window.mocapzViewer.ready);
  const frames = await page.evaluate(() => window.mocapzViewer.frames);
  if (frames !== data.frames || frames !== csv.length) fail(`frames: page ${frames}, data ${data.frames}, CSV ${csv.length}`);

  // Playback: the frame moves while playing, and stays once paused.
  // Software GL on a busy machine may take a while per frame: allow seconds.
  const before = await page.evaluate(() => { window.mocapzViewer.setSpeed(0.5); window.mocapzViewer.play(); return window.mocapzViewer.frame(); });
  if (frames > 1) {
    await page.waitForFunction((f) => window.mocapzViewer.frame() !== f, before, { timeout: 10000 })
      .catch(() => fail(`play(): the frame stayed at ${before} for 10 s`));
  }
  await page.evaluate(() => window.mocapzViewer.pause());
  const paused = await page.evaluate(() => window.mocapzViewer.frame());
  await page.waitForTimeout(300);
  if ((await page.evaluate(() => window.mocapzViewer.frame())) !== paused) fail('pause(): the frame still moves');

  if (data.original) await page.evaluate(() => { window.mocapzViewer.setMode('over'); window.mocapzViewer.setMode('beside'); });
  await page.evaluate((f) => window.mocapzViewer.setFrame(f), FRAME);
  const shown = await page.evaluate(() => window.mocapzViewer.frame());
  if (shown !== FRAME) fail(`setFrame(${FRAME}): frame() is ${shown}`);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const png = await page.screenshot({ path: shotPath });

  const rect = await page.evaluate(() => {
    const r = document.querySelector('#view canvas').getBoundingClientRect();
    return { x: Math.round(r.x), y: Math.round(r.y), width: Math.round(r.width), height: Math.round(r.height) };
  });
  const colors = await page.evaluate((f) => window.mocapzViewer.colors(f), FRAME);
  const px = await pixelStats(page, png, rect, colors);
  const points = data.skeleton.points.length;
  if (px.off < px.total * 0.005) fail(`screenshot: only ${px.off} of ${px.total} canvas pixels differ from the background ${px.background}`);
  if (px.joint < points * 4) fail(`screenshot: only ${px.joint} pixels in the joint colours (${points} points)`);

  // Forward kinematics against the CSV, in batches to keep each message small.
  let worst = { d: 0 };
  for (let a = 0; a < frames; a += 200) {
    const batch = await page.evaluate(([a, b]) => {
      const out = [];
      for (let f = a; f < b; ++f) out.push(window.mocapzViewer.positions('decoded', f));
      return out;
    }, [a, Math.min(a + 200, frames)]);
    batch.forEach((pos, i) => pos.forEach((v, j) => {
      const d = Math.abs(v - csv[a + i][j]);
      if (!(d <= worst.d)) worst = { d, f: a + i, p: Math.floor(j / 3), page: v, csv: csv[a + i][j] };
    }));
  }
  if (!(worst.d <= TOLERANCE_CM))
    fail(`positions: frame ${worst.f} point ${worst.p} (${data.skeleton.points[worst.p].name}) is ${worst.page} cm in the page, ${worst.csv} in the CSV`);

  const [errors, dec, orig, body] = await page.evaluate((f) => [window.mocapzViewer.errors(f),
    window.mocapzViewer.positions('decoded', f), window.mocapzViewer.positions('original', f), document.body.innerText], FRAME);
  let errorNote = 'no original';
  if (data.original) {
    if (!Array.isArray(errors) || errors.length !== points) fail(`errors(${FRAME}): ${JSON.stringify(errors)?.slice(0, 80)}`);
    else {
      const bad = errors.findIndex((e, p) => !(Math.abs(e - Math.hypot(dec[p * 3] - orig[p * 3],
        dec[p * 3 + 1] - orig[p * 3 + 1], dec[p * 3 + 2] - orig[p * 3 + 2])) <= 1e-9));
      if (bad >= 0) fail(`errors(${FRAME})[${bad}] = ${errors[bad]} is not the distance between the decoded and original point`);
      errorNote = `errors(${FRAME}) max ${Math.max(...errors).toFixed(4)} cm`;
    }
  } else {
    if (errors !== null || orig !== null) fail('errors() and positions("original") must be null without an original');
    if (!body.includes(NO_ORIGINAL_NOTE)) fail(`the page does not say "${NO_ORIGINAL_NOTE}"`);
  }
  return `${frames} frames x ${points} points match the CSV (max ${worst.d.toExponential(1)} cm), ` +
    `${px.joint} joint pixels, ${px.off} drawn pixels of ${px.total}, ${errorNote}, screenshot ${shotPath}`;
}

function loadPlaywright() {
  try {
    return createRequire(import.meta.url)('playwright-core');
  } catch {
    throw new Error('playwright-core not found: run with NODE_PATH=OUT_DIR/node_modules (OUT_DIR of src/viewer/build.sh)');
  }
}

async function main() {
  let browser;
  try {
    const data = pageData(fs.readFileSync(pagePath, 'utf8'));
    const csv = readCsv(fs.readFileSync(csvPath, 'utf8'), data.skeleton.points.map((p) => p.name));
    if (FRAME >= data.frames) throw new Error(`FRAME ${FRAME} is past the last frame ${data.frames - 1}`);
    browser = await loadPlaywright().chromium.launch({
      executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
      args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
    });
    const summary = await check(browser, data, csv);
    if (problems.length === 0) {
      console.log(`viewer_test: ok: ${data.name}: ${summary}`);
      return 0;
    }
  } catch (e) {
    fail(e.message);
  } finally {
    await browser?.close();
  }
  console.error(`viewer_test: FAILED: ${pagePath}\n  ${problems.join('\n  ')}`);
  return 1;
}

process.exit(await main());
