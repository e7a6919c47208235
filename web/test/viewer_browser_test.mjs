// End-to-end test of `robohop serve` in headless Chromium (CTest:
// viewer_browser_test). Loads the page on the demo map, clicks two segments,
// checks that the plan panel lists the nodes of `robohop plan --json` (in two
// modes), hovers a segment, takes a screenshot and checks it is not blank,
// plays the replay panel, localizes an upload, on a merged map of two
// sessions checks the session legend, the strip's session colours, the
// cross-session links and a plan across, queries a map with CLIP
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

  // A merged map (issue 26): the demo's frames 0-4 and 3-7 mapped apart
  // (sessions "a" and "b", named after their folders) and `robohop merge`d.
  // The legend names both sessions, the strip colours each frame by its
  // session, the session graph draws the cross-session links, the
  // neighbours of a linked segment show the other session's frame marked
  // cross-session, a plan across says where it changes session, and an
  // upload is localized in a session.
  {
    const dirs = {a: path.join(tmp, 'a'), b: path.join(tmp, 'b')};
    for (const d of Object.values(dirs)) fs.mkdirSync(d);
    for (let i = 0; i < 8; ++i) {
      const name = `frame_00${i}.png`;
      if (i <= 4) fs.copyFileSync(path.join(demo, 'images', name), path.join(dirs.a, name));
      if (i >= 3) fs.copyFileSync(path.join(demo, 'images', name), path.join(dirs.b, name));
    }
    const mapA = path.join(tmp, 'a.db'), mapB = path.join(tmp, 'b.db'), merged = path.join(tmp, 'merged.db');
    for (const [d, m] of [[dirs.a, mapA], [dirs.b, mapB]])
      execFileSync(robohop, ['map', d, '-o', m, '--threads', '1'], {stdio: 'ignore', timeout: 120000});
    robohopJson('merge', mapA, mapB, '-o', merged);
    const info = robohopJson('info', merged);
    check(info.sessions.length === 2 && info.cross_session_edges > 0,
          `merged map: sessions ${info.sessions.map((x) => x.name).join(', ')}, ${info.cross_session_edges} cross-session edges`);
    const server = await serve(merged);
    const mpage = await browser.newPage();
    const merrors = [];
    mpage.on('pageerror', (e) => merrors.push(e.message));
    mpage.on('console', (m) => { if (m.type() === 'error') merrors.push(m.text()); });
    await mpage.setViewport({width: 1500, height: 1000});
    await mpage.goto(server.url);
    await mpage.waitForFunction(() => document.body.dataset.firstFrameMs, {timeout: 30000});
    await mpage.waitForFunction((n) => document.querySelectorAll('#strip figure').length === n, {timeout: 10000},
                                info.frames);

    const legend = await mpage.evaluate(() => [...document.querySelectorAll('#session-legend li')].map((li) => ({
      text: li.querySelector('.session-text').textContent,
      colour: getComputedStyle(li.querySelector('.swatch')).backgroundColor,
    })));
    const want = info.sessions.map((x) => `${x.name}: frames ${x.first_frame}..${x.first_frame + x.frames - 1}`);
    check(legend.length === 2 && legend.every((l, s) => l.text.startsWith(want[s])) &&
          legend[0].colour !== legend[1].colour,
          `legend names the sessions with their frames and two colours (${legend.map((l) => `"${l.text.slice(0, 22)}" ${l.colour}`).join(', ')})`);
    const summary = await mpage.evaluate(() => document.getElementById('session-summary').textContent);
    check(summary.startsWith(`2 sessions, ${info.cross_session_edges} cross-session edges`), `summary panel: "${summary}"`);

    const strip = await mpage.evaluate(() => [...document.querySelectorAll('#strip figure')].map((fig) => ({
      frame: Number(fig.dataset.frame), session: Number(fig.dataset.session),
      colour: getComputedStyle(fig.querySelector('.session-bar')).backgroundColor,
    })));
    const sessionOfFrame = (f) => info.sessions.findIndex((x) => f >= x.first_frame && f < x.first_frame + x.frames);
    const wrong = strip.filter((x) => x.session !== sessionOfFrame(x.frame) || x.colour !== legend[x.session].colour);
    check(wrong.length === 0, `the strip colours each of the ${strip.length} frames by its session, as the legend` +
          (wrong.length ? ` (wrong: ${JSON.stringify(wrong)})` : ''));

    // The session graph: every cross-session edge, by frame pair, drawn.
    await mpage.waitForFunction(() => document.getElementById('session-links').dataset.edges !== undefined,
                                {timeout: 10000});
    const graph = await mpage.evaluate((colours) => {
      const c = document.getElementById('session-graph');
      const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const is = (i, rgb) => px[i] === rgb[0] && px[i + 1] === rgb[1] && px[i + 2] === rgb[2] && px[i + 3] === 255;
      let ticks0 = 0, ticks1 = 0, between = 0;
      for (let y = 0; y < c.height; ++y)
        for (let x = 0; x < c.width; ++x) {
          const i = 4 * (y * c.width + x);
          if (is(i, colours[0])) ++ticks0;
          if (is(i, colours[1])) ++ticks1;
          if (y > 18 && y < 30 && px[i + 3] > 0) ++between;  // between the rows (10 and 38): only links
        }
      const l = document.getElementById('session-links');
      return {edges: Number(l.dataset.edges), pairs: Number(l.dataset.pairs), visible: c.offsetWidth > 0,
              ticks0, ticks1, between, text: l.textContent};
    }, legend.map((l) => l.colour.match(/\d+/g).map(Number)));
    check(graph.visible && graph.edges === info.cross_session_edges && graph.pairs > 0 && graph.ticks0 > 0 &&
          graph.ticks1 > 0 && graph.between > 0,
          `session graph: "${graph.text}", both rows of ticks (${graph.ticks0}, ${graph.ticks1} px), links between them (${graph.between} px)`);

    // A cross-session edge from the edge list; `plan` types the step cross-session.
    const edgelist = path.join(tmp, 'merged.edges');
    execFileSync(robohop, ['export', merged, '-o', edgelist, '--format', 'edgelist'], {stdio: 'ignore'});
    const crossEdge = fs.readFileSync(edgelist, 'utf8').split('\n').map((l) => l.split(' '))
                          .find((f) => f[2] === 'cross-session');
    const [u, v] = [Number(crossEdge[0]), Number(crossEdge[1])];
    const step = robohopJson('plan', merged, '--from', String(u), '--to', String(v));
    check(step.nodes.length === 2 && step.edges[0].type === 'cross-session' && step.sessions.length === 2,
          `plan --json from node ${u} to ${v} is one cross-session step`);
    const [fu, fv] = [step.nodes[0].frame, step.nodes[1].frame];
    await mpage.click(`#strip figure[data-frame="${fu}"]`);
    await mpage.waitForFunction((f) => document.getElementById('frame-id').textContent === String(f), {}, fu);
    const pu = await mpage.evaluate((n) => window.robohopViewer.pointOfNode(n), u);
    check(pu !== null, `node ${u} has a pixel in frame ${fu}`);
    await mpage.mouse.move(pu.x, pu.y);
    await mpage.waitForFunction((f) => [...document.querySelectorAll('#neighbours figure.cross')]
                                    .some((fig) => Number(fig.dataset.frame) === f), {timeout: 5000}, fv);
    const crossCaption = await mpage.evaluate((f) => document.querySelector(`#neighbours figure.cross[data-frame="${f}"] figcaption`).textContent, fv);
    const hoverText = await mpage.evaluate(() => document.getElementById('hover-info').textContent);
    check(crossCaption.includes(`(${info.sessions[1].name}, cross-session)`) && hoverText.includes('cross-session'),
          `hovering node ${u}: frame ${fv} shown as cross-session ("${crossCaption.slice(0, 40)}"), hover "${hoverText.slice(0, 80)}..."`);

    // A plan between the two sessions' ends.
    const lastFrame = info.frames - 1;
    await mpage.keyboard.down('Shift');
    await mpage.click('#strip figure[data-frame="0"]');
    await mpage.click(`#strip figure[data-frame="${lastFrame}"]`);
    await mpage.keyboard.up('Shift');
    await mpage.waitForFunction(() => document.querySelectorAll('#plan-nodes li').length > 0, {timeout: 10000});
    const across = robohopJson('plan', merged, '--from-frame', '0', '--to-frame', String(lastFrame));
    const wantCross = across.edges.map((e, i) => e.type === 'cross-session' ? i + 1 : -1).filter((i) => i >= 0);
    const planShown = await mpage.evaluate(() => ({
      cross: [...document.querySelectorAll('#plan-nodes li')].flatMap((li, i) => li.classList.contains('cross') ? [i] : []),
      nodes: [...document.querySelectorAll('#plan-nodes li')].map((li) => Number(li.dataset.node)),
      status: document.getElementById('plan-status').textContent,
    }));
    check(wantCross.length > 0 && JSON.stringify(planShown.nodes) === JSON.stringify(across.nodes.map((n) => n.node)) &&
          JSON.stringify(planShown.cross) === JSON.stringify(wantCross) &&
          planShown.status.includes(`sessions ${info.sessions[0].name} -> ${info.sessions[1].name}`),
          `plan from frame 0 to ${lastFrame}: the panel marks plan --json's ${wantCross.length} cross-session steps ("${planShown.status}")`);

    // An upload of a frame only session b saw.
    await (await mpage.$('#localize-file')).uploadFile(path.join(demo, 'images', 'frame_007.png'));
    await mpage.waitForFunction(() => /: (frame \d+|not localized)/.test(document.getElementById('localize-status').textContent),
                                {timeout: 30000});
    const locText = await mpage.evaluate(() => document.getElementById('localize-status').textContent);
    check(locText.includes(`in session ${info.sessions[1].name}`),
          `an upload of the demo's frame 7 is localized in session ${info.sessions[1].name}: "${locText}"`);
    if (screenshotPath) await mpage.screenshot({path: screenshotPath.replace(/\.png$/, '_merged.png')});
    check(merrors.length === 0, `no errors in the merged map's page (${merrors.join('; ')})`);
    await mpage.close();
    await stop(server.proc);
  }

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
