// End-to-end test of `robohop serve` in headless Chromium (CTest:
// viewer_browser_test). Loads the page on the demo map, clicks two segments,
// checks that the plan panel lists the nodes of `robohop plan --json` (in two
// modes), hovers a segment, takes a screenshot and checks it is not blank,
// plays the replay panel, localizes an upload, queries a map with CLIP
// vectors when the tiny test CLIP model was built, and
// measures page load to first frame drawn (also on the Gardens Point map
// when ../shared has it; the 1 s target is enforced with
// ROBOHOP_TIMING_STRICT=1 only).
//
// usage: node viewer_browser_test.mjs ROBOHOP [--screenshot PNG] [--models DIR] [--shared DIR]
// Exit code 77 (CTest's skip) when node_modules or Chromium is missing; a
// Chromium that is there but cannot start fails, as does a page error.
import {spawn, execFileSync} from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const SKIP = 77;
const here = path.dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const robohop = path.resolve(args[0] || '');
const option = (name) => { const i = args.indexOf(name); return i > 0 ? args[i + 1] : undefined; };
const screenshotPath = option('--screenshot');
const modelsDir = option('--models');  // the tiny test models (ROBOHOP_TEST_MODELS_DIR), optional
const sharedDir = option('--shared') || process.env.ROBOHOP_SHARED_DIR || path.join(here, '..', '..', '..', 'shared');

function skip(why) {
  console.log(`SKIP: ${why}`);
  process.exit(SKIP);
}
function check(ok, what) {
  if (!ok) throw new Error(`check failed: ${what}`);
  console.log(`ok: ${what}`);
}

let puppeteer;
try {
  puppeteer = (await import('puppeteer-core')).default;
} catch (e) {
  skip(`puppeteer-core is not installed (run: npm ci --prefix web/test): ${e.message.split('\n')[0]}`);
}
const chromium = ['/usr/bin/chromium', '/usr/bin/chromium-browser', '/usr/bin/google-chrome']
    .find((p) => fs.existsSync(p));
if (!chromium) skip('no Chromium found (Debian: apt-get install chromium)');
if (!fs.existsSync(robohop)) throw new Error(`no robohop binary at ${robohop}`);

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'robohop_browser_test_'));
const children = [];

function robohopJson(...a) {
  return JSON.parse(execFileSync(robohop, [...a, '--json'], {encoding: 'utf8', timeout: 120000}));
}

// `robohop serve MAP --port 0`; resolves to {url, proc} once it prints its address.
function serve(map, ...extra) {
  return new Promise((resolve, reject) => {
    const proc = spawn(robohop, ['serve', map, '--port', '0', ...extra], {stdio: ['ignore', 'pipe', 'pipe']});
    children.push(proc);
    let out = '', err = '';
    proc.stderr.on('data', (d) => { err += d; });
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) resolve({url: `http://127.0.0.1:${m[1]}/`, proc});
    });
    proc.on('exit', (code) => reject(new Error(`serve exited (${code}): ${err}`)));
    setTimeout(() => reject(new Error('serve printed no address in 60 s')), 60000);
  });
}

async function stop(proc) {
  if (proc.exitCode !== null) return;
  const done = new Promise((r) => proc.once('exit', r));
  proc.kill('SIGTERM');
  await done;
}

// Milliseconds from navigation start to the first frame drawn (viewer.js
// stamps performance.now() on <body data-first-frame-ms>), cache off.
// A page error (or no time) fails the test: a NaN time used to pass.
async function firstFrameMs(browser, url) {
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.setCacheEnabled(false);
  await page.setViewport({width: 1500, height: 1000});
  await page.goto(url);
  await page.waitForFunction(() => document.body.dataset.firstFrameMs || document.body.dataset.error,
                             {timeout: 30000});
  const [ms, error] = await page.evaluate(() => [Number(document.body.dataset.firstFrameMs),
                                                 document.body.dataset.error || '']);
  await page.close();
  if (error) errors.unshift(error);
  check(errors.length === 0 && Number.isFinite(ms),
        `page load of ${url} drew its first frame (${Number.isFinite(ms) ? `${ms.toFixed(0)} ms` : 'no time'}` +
        `${errors.length ? `; errors: ${errors.join('; ')}` : ''})`);
  return ms;
}

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

let browser;
try {
  // Chromium and puppeteer-core are there (checked above): a failure to
  // start is a failure, not a skip (scripts/install_deps.sh installs both).
  try {
    browser = await puppeteer.launch({executablePath: chromium, headless: true,
                                      args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage']});
  } catch (e) {
    throw new Error(`Chromium (${chromium}) is installed but cannot start: ${e.message.split('\n')[0]}`);
  }
  // The demo map.
  const demo = path.join(tmp, 'demo');
  // The demo's own plan: from an object in the first frame to another in the last.
  const demoPlan = robohopJson('demo', '-o', demo, '--frames', '8').plan.nodes;
  const map = path.join(demo, 'demo.db');
  // A short recorded run on it, for the replay panel.
  const record = path.join(tmp, 'run');
  execFileSync(robohop, ['navigate', map, '--images', path.join(demo, 'images'), '--goal-node',
                         String(demoPlan[demoPlan.length - 1].node), '--max-steps', '4', '--record', record],
               {stdio: 'ignore', timeout: 120000});
  const run = JSON.parse(fs.readFileSync(path.join(record, 'run.json'), 'utf8'));
  const {url, proc} = await serve(map, '--replay', record);
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.setViewport({width: 1500, height: 1000});
  await page.goto(url);
  await page.waitForFunction(() => document.body.dataset.firstFrameMs, {timeout: 30000});
  const demoMs = await page.evaluate(() => Number(document.body.dataset.firstFrameMs));
  check(Number.isFinite(demoMs) && errors.length === 0,
        `demo map: page load to first frame drawn ${demoMs.toFixed(0)} ms (${errors.join('; ') || 'no page errors'})`);

  const a = demoPlan[0].node, b = demoPlan[demoPlan.length - 1].node;
  const first = demoPlan[0].frame, last = demoPlan[demoPlan.length - 1].frame;
  if (first !== 0) await page.click(`#strip figure[data-frame="${first}"]`);
  const clickNode = async (node) => {
    const p = await page.evaluate((n) => window.robohopViewer.pointOfNode(n), node);
    check(p !== null, `node ${node} has a pixel in the frame view`);
    await page.mouse.click(p.x, p.y);
    return p;
  };
  await clickNode(a);
  await page.click(`#strip figure[data-frame="${last}"]`);
  await page.waitForFunction((f) => document.getElementById('frame-id').textContent === String(f), {}, last);
  const pb = await clickNode(b);
  await page.waitForFunction(() => document.querySelectorAll('#plan-nodes li').length > 0, {timeout: 10000});
  const listed = () => page.evaluate(() => [...document.querySelectorAll('#plan-nodes li')].map((li) => Number(li.dataset.node)));
  const want = robohopJson('plan', map, '--from', String(a), '--to', String(b)).nodes.map((n) => n.node);
  check(JSON.stringify(await listed()) === JSON.stringify(want),
        `plan panel lists the nodes of plan --json (${want.length} nodes from ${a} to ${b})`);

  // Mode switch: Intra-All.
  await page.select('#mode', 'intra-all');
  await page.waitForFunction(() => document.getElementById('plan-status').textContent.startsWith('intra-all'),
                             {timeout: 10000});
  const wantAll = robohopJson('plan', map, '--from', String(a), '--to', String(b), '--mode', 'intra-all')
                      .nodes.map((n) => n.node);
  check(JSON.stringify(await listed()) === JSON.stringify(wantAll), 'intra-all plan matches plan --mode intra-all --json');
  await page.waitForFunction(() => document.getElementById('plan-figure').complete &&
                                   document.getElementById('plan-figure').naturalWidth > 0, {timeout: 10000});

  await page.select('#mode', 'intra-dt');
  await page.waitForFunction(() => document.getElementById('plan-status').textContent.startsWith('intra-dt'),
                             {timeout: 10000});
  check(JSON.stringify(await listed()) === JSON.stringify(want), 'back in intra-dt, the same plan again');
  await page.waitForFunction(() => {
    const img = document.getElementById('plan-figure');
    return img.src.includes('mode=intra-dt') && img.complete && img.naturalWidth > 0;
  }, {timeout: 10000});

  // Frames as endpoints: shift-click two thumbnails.
  await page.click('#strip figure[data-frame="0"]', {});
  await page.keyboard.down('Shift');
  await page.click('#strip figure[data-frame="0"]');
  await page.click(`#strip figure[data-frame="${last}"]`);
  await page.keyboard.up('Shift');
  await page.waitForFunction(() => document.getElementById('plan-endpoints').textContent.includes('to frame'),
                             {timeout: 10000});
  await page.waitForFunction(() => document.querySelectorAll('#plan-nodes li').length > 0, {timeout: 10000});
  const wantFrames = robohopJson('plan', map, '--from-frame', '0', '--to-frame', String(last)).nodes.map((n) => n.node);
  check(JSON.stringify(await listed()) === JSON.stringify(wantFrames),
        `shift-clicking frames 0 and ${last} plans as plan --from-frame 0 --to-frame ${last} --json`);
  // Back to the two segments for the picture.
  await page.click('#strip figure[data-frame="0"]');
  await page.waitForFunction(() => document.getElementById('frame-id').textContent === '0');
  await clickNode(a);
  await page.click(`#strip figure[data-frame="${last}"]`);
  await page.waitForFunction((f) => document.getElementById('frame-id').textContent === String(f), {}, last);
  await clickNode(b);
  await page.waitForFunction((n) => document.getElementById('plan-endpoints').textContent === `from node ${n[0]} to node ${n[1]}` &&
                                    document.getElementById('plan-status').textContent.startsWith('intra-dt'),
                             {timeout: 10000}, [a, b]);
  await page.waitForFunction((w) => JSON.stringify([...document.querySelectorAll('#plan-nodes li')]
                                        .map((li) => Number(li.dataset.node))) === w, {timeout: 10000},
                             JSON.stringify(want));
  await page.waitForFunction(() => {
    const img = document.getElementById('plan-figure');
    return img.src.includes('mode=intra-dt') && img.complete && img.naturalWidth > 0;
  }, {timeout: 10000});

  // Hover: the segment's id and its inter-image neighbours.
  await page.mouse.move(pb.x, pb.y);
  await page.waitForFunction((n) => document.getElementById('hover-info').textContent.startsWith(`node ${n} `),
                             {timeout: 5000}, b);
  const hover = await page.evaluate(() => document.getElementById('hover-info').textContent);
  check(/area \d+ px, degree \d+/.test(hover), `hover shows id, area and degree: "${hover.slice(0, 90)}..."`);
  await page.waitForFunction(() => document.querySelectorAll('#neighbours canvas').length > 0, {timeout: 5000});

  // Query box: this map has no CLIP vectors, so it says why.
  const queryState = await page.evaluate(() => document.getElementById('query-text').disabled);
  check(queryState === true, 'query box is off on a map without CLIP vectors');

  // Screenshot, not blank: many distinct colours, some spread.
  const shot = await page.screenshot({encoding: 'base64', fullPage: false});
  if (screenshotPath) fs.writeFileSync(screenshotPath, Buffer.from(shot, 'base64'));
  const stats = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = new OffscreenCanvas(img.width, img.height);
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const px = ctx.getImageData(0, 0, img.width, img.height).data;
    const colours = new Set();
    let sum = 0, sum2 = 0;
    for (let i = 0; i < px.length; i += 4 * 7) {
      colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
      const g = (px[i] + px[i + 1] + px[i + 2]) / 3;
      sum += g; sum2 += g * g;
    }
    const n = px.length / (4 * 7);
    return {width: img.width, height: img.height, colours: colours.size, sd: Math.sqrt(sum2 / n - (sum / n) ** 2)};
  }, shot);
  check(stats.colours > 500 && stats.sd > 10,
        `screenshot ${stats.width}x${stats.height} is not blank (${stats.colours} colours, sd ${stats.sd.toFixed(1)})`);

  // The replay panel: the recorded frames and their commands.
  await page.waitForFunction(() => !document.getElementById('replay-panel').classList.contains('hidden') &&
                                   document.getElementById('replay-image').naturalWidth > 0, {timeout: 10000});
  const replay = await page.evaluate(() => [document.getElementById('replay-step').max,
                                            document.getElementById('replay-command').textContent]);
  check(Number(replay[0]) === run.frames - 1 && replay[1].startsWith(`state ${run.commands[0].state}`),
        `replay panel plays the ${run.frames} recorded frames with their commands ("${replay[1].slice(0, 40)}...")`);

  // Localize: upload one of the map's own images.
  const input = await page.$('#localize-file');
  await input.uploadFile(path.join(demo, 'images', 'frame_003.png'));
  await page.waitForFunction(() => /: (frame \d+|not localized)/.test(document.getElementById('localize-status').textContent),
                             {timeout: 30000});
  const located = await page.evaluate(() => document.getElementById('localize-status').textContent);
  const m = located.match(/: frame (\d+)/);
  check(m && Math.abs(Number(m[1]) - 3) <= 1, `an upload of frame 3 is localized: "${located}"`);
  await page.waitForFunction((f) => document.getElementById('frame-id').textContent === f, {timeout: 5000}, m[1]);
  check(errors.length === 0, `no errors in the page (${errors.join('; ')})`);
  await page.close();
  await stop(proc);

  // The query box on a map with CLIP vectors (the tiny test CLIP model).
  const clip = modelsDir ? path.join(modelsDir, 'clip_tiny') : '';
  if (!clip || !fs.existsSync(clip) || fs.existsSync(path.join(modelsDir, 'SKIPPED'))) {
    console.log(`SKIP (part): no test CLIP model (${clip || 'no --models'}); the query box is not tried`);
  } else {
    const clipMap = path.join(tmp, 'clip.db');
    execFileSync(robohop, ['map', path.join(demo, 'images'), '-o', clipMap, '--clip-model', clip, '--threads', '1'],
                 {stdio: 'ignore', timeout: 300000});
    const server = await serve(clipMap);
    const qpage = await browser.newPage();
    await qpage.setViewport({width: 1500, height: 1000});
    await qpage.goto(server.url);
    await qpage.waitForFunction(() => document.body.dataset.firstFrameMs, {timeout: 30000});
    await qpage.type('#query-text', 'red');
    await qpage.click('#query-button');
    await qpage.waitForFunction(() => document.querySelectorAll('#query-results li').length > 0, {timeout: 30000});
    const shown = await qpage.evaluate(() => [...document.querySelectorAll('#query-results li')].map((li) => li.textContent));
    const wantQ = robohopJson('query', clipMap, 'red', '--top', '10').results;
    check(shown.length === wantQ.length && shown.every((t, i) => t.startsWith(`node ${wantQ[i].node} `)),
          `query box lists query --json's ${wantQ.length} segments for "red"`);
    await qpage.close();
    await stop(server.proc);
  }

  // Page load on the Gardens Point map.
  const gp = path.join(sharedDir, 'data', 'gardens_point', 'day_left');
  if (!fs.existsSync(gp)) {
    console.log(`SKIP (part): no Gardens Point images at ${gp}; page load not measured on it`);
  } else {
    const gpMap = path.join(tmp, 'gp.db');
    execFileSync(robohop, ['map', gp, '-o', gpMap], {stdio: 'ignore', timeout: 300000});
    // A fresh server per load (nothing cached: every PNG is encoded on
    // request), after one warm-up load for Chromium's own start-up.
    const times = [];
    for (let i = 0; i < 6; ++i) {
      const server = await serve(gpMap);
      const ms = await firstFrameMs(browser, server.url);
      if (i > 0) times.push(ms);
      await stop(server.proc);
    }
    console.log(`Gardens Point day_left (200 frames): page load to first frame drawn, 5 loads, each on a fresh server: ` +
                `${times.map((t) => t.toFixed(0)).join(', ')} ms, median ${median(times).toFixed(0)} ms`);
    // A speed target, not a behaviour: reported, and failing the test only
    // with ROBOHOP_TIMING_STRICT=1 (a loaded CI machine is no measurement).
    const met = median(times) < 1000;
    if (process.env.ROBOHOP_TIMING_STRICT === '1') check(met, 'Gardens Point: page load to first frame drawn under 1 s');
    else console.log(`target (median under 1 s): ${met ? 'met' : 'MISSED'} (set ROBOHOP_TIMING_STRICT=1 to enforce)`);
  }
  console.log('PASS');
} finally {
  if (browser) await browser.close();
  for (const c of children) if (c.exitCode === null) c.kill('SIGKILL');
  fs.rmSync(tmp, {recursive: true, force: true});
}
