// robohop map viewer: talks to the JSON API of `robohop serve` (see
// src/robohop/server/viewer_api.h). Plain JS, no libraries, no network
// beyond the server that sent it.
'use strict';

const $ = (id) => document.getElementById(id);

const state = {
  info: null,
  frame: 0,
  frames: new Map(),      // frame id -> Promise of {json, image, labels, width, height}
  hover: null,            // node id under the mouse
  from: null, to: null,   // plan endpoints: {kind: 'node'|'frame', id}
  plan: null,             // the last /api/plan answer
  planNodes: new Map(),   // node -> {step, track}
  highlights: new Map(),  // node -> [r, g, b] (query, localization)
  scale: 2,
  firstFrameDrawnMs: null,
};
window.robohopViewer = state;  // for tests and the console

const TRACK_COLOURS = [[255, 80, 80], [80, 200, 255], [255, 200, 40], [160, 110, 255], [60, 220, 120],
                       [255, 120, 220], [255, 150, 60], [120, 255, 240]];
// One colour per session of a merged map (issue 26), by session index: the
// strip, the legend, the session graph, neighbours from other sessions.
const SESSION_COLOURS = [[66, 165, 245], [255, 112, 67], [102, 187, 106], [186, 104, 200], [255, 213, 79],
                         [38, 198, 218], [240, 98, 146], [161, 136, 127]];
const sessionColour = (s) => SESSION_COLOURS[s % SESSION_COLOURS.length];
const rgb = (c, a) => a === undefined ? `rgb(${c[0]}, ${c[1]}, ${c[2]})` : `rgba(${c[0]}, ${c[1]}, ${c[2]}, ${a})`;
// The session of frame f (an index into info.sessions; 0 for old maps).
const sessionOf = (f) => state.info.frame_list[f]?.session ?? 0;
function sessionName(s) {
  const r = state.info.sessions[s];
  return r && r.name ? r.name : `session ${s}`;
}
const multiSession = () => state.info.sessions.length > 1;

// Golden-angle hues per segment label, as the PNG figures use.
function labelColour(label) {
  const h = (label * 137.508) % 360, s = 0.7, l = 0.55;
  const k = (n) => (n + h / 30) % 12, a = s * Math.min(l, 1 - l);
  const f = (n) => l - a * Math.max(-1, Math.min(k(n) - 3, Math.min(9 - k(n), 1)));
  return [255 * f(0), 255 * f(8), 255 * f(4)];
}

async function getJson(url, options) {
  const r = await fetch(url, options);
  let body;
  try { body = await r.json(); } catch (e) { throw new Error(`${url}: HTTP ${r.status}, not JSON`); }
  if (!r.ok) throw new Error(body.error || `HTTP ${r.status}`);
  return body;
}

async function getBitmap(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  // Labels are exact numbers: no colour management, no premultiplication.
  return createImageBitmap(await r.blob(), {colorSpaceConversion: 'none', premultiplyAlpha: 'none'});
}

// Frame data, fetched once: the segments' JSON, the image, the label image
// decoded to one segment index (+1) per pixel.
function frameData(f) {
  if (!state.frames.has(f)) {
    const p = Promise.all([getJson(`/api/frames/${f}`), getBitmap(`/api/frames/${f}/image.png`),
                           getBitmap(`/api/frames/${f}/labels.png`)]).then(([json, image, labelsBitmap]) => {
      const w = labelsBitmap.width, h = labelsBitmap.height;
      const c = new OffscreenCanvas(w, h);
      const ctx = c.getContext('2d', {willReadFrequently: true});
      ctx.drawImage(labelsBitmap, 0, 0);
      const px = ctx.getImageData(0, 0, w, h).data;
      const labels = new Uint16Array(w * h);
      for (let i = 0; i < w * h; ++i) labels[i] = px[4 * i] + 256 * px[4 * i + 1];
      const byNode = new Map(json.segments.map((s) => [s.node, s]));
      const neighbours = new Map();
      for (const e of json.inter_edges) {
        if (!neighbours.has(e.node)) neighbours.set(e.node, []);
        neighbours.get(e.node).push(e);
      }
      return {json, image, labels, width: w, height: h, byNode, neighbours};
    });
    p.catch(() => state.frames.delete(f));
    state.frames.set(f, p);
  }
  return state.frames.get(f);
}

// The overlay of a frame at its native size: segments filled translucent,
// outlines, and the given emphasis (node -> [r, g, b, alpha]).
function overlay(d, emphasis) {
  const {width: w, height: h, labels, json} = d;
  const img = new ImageData(w, h);
  const px = img.data;
  const first = json.first_node;
  const colours = [null];
  for (let l = 1; l <= json.segments.length; ++l) colours.push(labelColour(l));
  for (let y = 0; y < h; ++y) {
    for (let x = 0; x < w; ++x) {
      const i = y * w + x, l = labels[i];
      if (l === 0) continue;
      const edge = (x + 1 < w && labels[i + 1] !== l) || (y + 1 < h && labels[i + w] !== l) ||
                   (x > 0 && labels[i - 1] !== l) || (y > 0 && labels[i - w] !== l);
      const em = emphasis.get(first + l - 1);
      const c = em || colours[l];
      px[4 * i] = c[0]; px[4 * i + 1] = c[1]; px[4 * i + 2] = c[2];
      px[4 * i + 3] = edge ? 255 : em ? (em[3] ?? 150) : 50;
    }
  }
  const c = new OffscreenCanvas(w, h);
  c.getContext('2d').putImageData(img, 0, 0);
  return c;
}

function emphasisFor(f) {
  const em = new Map();
  for (const [node, c] of state.highlights) em.set(node, [...c, 140]);
  for (const [node, p] of state.planNodes) em.set(node, [...TRACK_COLOURS[p.track % TRACK_COLOURS.length], 170]);
  for (const end of [state.from, state.to])
    if (end && end.kind === 'node') em.set(end.id, [255, 255, 255, 170]);
  if (state.hover !== null) em.set(state.hover, [255, 255, 0, 190]);
  return em;
}

function arrow(ctx, x0, y0, x1, y1) {
  const a = Math.atan2(y1 - y0, x1 - x0), s = 8;
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1, y1);
  ctx.lineTo(x1 - s * Math.cos(a - 0.4), y1 - s * Math.sin(a - 0.4));
  ctx.moveTo(x1, y1);
  ctx.lineTo(x1 - s * Math.cos(a + 0.4), y1 - s * Math.sin(a + 0.4));
  ctx.stroke();
}

async function drawMain() {
  const f = state.frame;
  const d = await frameData(f);
  if (f !== state.frame) return;  // another frame was chosen meanwhile
  const canvas = $('frame-canvas');
  const s = state.scale = Math.max(1, Math.min(4, 720 / d.width));
  canvas.width = Math.round(d.width * s);
  canvas.height = Math.round(d.height * s);
  const ctx = canvas.getContext('2d');
  ctx.imageSmoothingEnabled = true;
  ctx.drawImage(d.image, 0, 0, canvas.width, canvas.height);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(overlay(d, emphasisFor(f)), 0, 0, canvas.width, canvas.height);
  // Intra edges and centroids.
  ctx.lineWidth = 1;
  ctx.strokeStyle = 'rgba(255,255,255,0.55)';
  ctx.beginPath();
  for (const [a, b] of d.json.intra_edges) {
    const sa = d.byNode.get(a), sb = d.byNode.get(b);
    ctx.moveTo(sa.x * s, sa.y * s);
    ctx.lineTo(sb.x * s, sb.y * s);
  }
  ctx.stroke();
  ctx.fillStyle = '#ffffff';
  for (const seg of d.json.segments) ctx.fillRect(seg.x * s - 2, seg.y * s - 2, 4, 4);
  // Segments linked to another session: a dashed ring in that session's
  // colour (the first one linked).
  ctx.lineWidth = 2;
  ctx.setLineDash([3, 2]);
  for (const seg of d.json.segments) {
    const cross = (d.neighbours.get(seg.node) || []).find((e) => e.type === 'cross-session');
    if (!cross) continue;
    ctx.strokeStyle = rgb(sessionColour(cross.session));
    ctx.beginPath();
    ctx.arc(seg.x * s, seg.y * s, 7, 0, 2 * Math.PI);
    ctx.stroke();
  }
  ctx.setLineDash([]);
  // The plan in this frame: hops as arrows, tracks leaving to other frames marked.
  if (state.plan && state.plan.status === 'found') {
    const nodes = state.plan.nodes;
    ctx.lineWidth = 3;
    for (let i = 0; i + 1 < nodes.length; ++i) {
      const a = nodes[i], b = nodes[i + 1];
      if (a.frame === f && b.frame === f) {
        ctx.strokeStyle = '#ffb74a';
        arrow(ctx, a.x * s, a.y * s, b.x * s, b.y * s);
      }
    }
    for (const n of nodes)
      if (n.frame === f) {
        ctx.beginPath();
        ctx.fillStyle = '#000';
        ctx.arc(n.x * s, n.y * s, 5, 0, 2 * Math.PI);
        ctx.fill();
        ctx.fillStyle = '#fff';
        ctx.fillText(String(state.planNodes.get(n.node).step), n.x * s + 6, n.y * s - 6);
      }
  }
  $('frame-id').textContent = f;
  $('frame-session').textContent = multiSession() ? `session ${sessionName(sessionOf(f))}` : '';
  $('frame-session').style.color = rgb(sessionColour(sessionOf(f)));
  for (const fig of document.querySelectorAll('#strip figure'))
    fig.classList.toggle('current', Number(fig.dataset.frame) === f);
  drawSessionGraph();
  if (state.firstFrameDrawnMs === null) {
    state.firstFrameDrawnMs = -1;
    // Stamped when the browser is about to paint the drawn frame.
    requestAnimationFrame(() => {
      state.firstFrameDrawnMs = performance.now();
      document.body.dataset.firstFrameMs = state.firstFrameDrawnMs.toFixed(1);
    });
  }
  drawNeighbours(d);
}

// The frames holding the hovered segment's inter-image neighbours (else the
// frames before and after), each neighbour filled.
async function drawNeighbours(d) {
  const box = $('neighbours');
  const f = state.frame, hover = state.hover;
  const edges = hover !== null ? (d.neighbours.get(hover) || []) : [];
  let frames = [...new Set(edges.map((e) => e.frame))].sort((a, b) => a - b).slice(0, 6);
  if (frames.length === 0) frames = [f - 1, f + 1].filter((g) => g >= 0 && g < state.info.frames);
  const datas = await Promise.all(frames.map(frameData));
  if (f !== state.frame || hover !== state.hover) return;
  box.replaceChildren();
  datas.forEach((nd, k) => {
    const em = new Map();
    for (const e of edges) if (e.frame === frames[k]) em.set(e.neighbor, [255, 255, 0, 190]);
    for (const [node, p] of state.planNodes)
      if (!em.has(node)) em.set(node, [...TRACK_COLOURS[p.track % TRACK_COLOURS.length], 170]);
    const s = 240 / nd.width;
    const c = document.createElement('canvas');
    c.width = Math.round(nd.width * s);
    c.height = Math.round(nd.height * s);
    const ctx = c.getContext('2d');
    ctx.drawImage(nd.image, 0, 0, c.width, c.height);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(overlay(nd, em), 0, 0, c.width, c.height);
    c.addEventListener('click', () => showFrame(frames[k]));
    const fig = document.createElement('figure');
    const cap = document.createElement('figcaption');
    const sims = edges.filter((e) => e.frame === frames[k]).map((e) => `${e.neighbor} (${e.similarity.toFixed(3)})`);
    // A frame of another session, joined by cross-session edges: framed in
    // its session's colour, dashed, and said so.
    const other = sessionOf(frames[k]);
    const cross = other !== sessionOf(f) && edges.some((e) => e.frame === frames[k] && e.type === 'cross-session');
    fig.dataset.frame = frames[k];
    fig.dataset.session = other;
    if (other !== sessionOf(f)) c.style.outline = `3px ${cross ? 'dashed' : 'solid'} ${rgb(sessionColour(other))}`;
    if (cross) fig.classList.add('cross');
    cap.textContent = `frame ${frames[k]}` + (cross ? ` (${sessionName(other)}, cross-session)` : '') +
        (sims.length ? `: ${sims.join(', ')}` : '');
    fig.append(c, cap);
    box.append(fig);
  });
}

// The node under a mouse event on the main canvas, or null.
function nodeAt(d, ev) {
  const canvas = $('frame-canvas');
  const r = canvas.getBoundingClientRect();
  const x = Math.floor((ev.clientX - r.left) * (canvas.width / r.width) / state.scale);
  const y = Math.floor((ev.clientY - r.top) * (canvas.height / r.height) / state.scale);
  if (x < 0 || y < 0 || x >= d.width || y >= d.height) return null;
  const l = d.labels[y * d.width + x];
  return l === 0 ? null : d.json.first_node + l - 1;
}

// Page coordinates of a pixel of `node` in the current frame (the one
// nearest its centroid), for tests and scripted clicks; null when absent.
state.pointOfNode = async function (node) {
  const d = await frameData(state.frame);
  const seg = d.byNode.get(node);
  if (!seg) return null;
  const l = node - d.json.first_node + 1;
  let best = null, bestD = Infinity;
  for (let y = 0; y < d.height; ++y)
    for (let x = 0; x < d.width; ++x)
      if (d.labels[y * d.width + x] === l) {
        const dd = (x - seg.x) ** 2 + (y - seg.y) ** 2;
        if (dd < bestD) { bestD = dd; best = [x, y]; }
      }
  if (!best) return null;
  const r = $('frame-canvas').getBoundingClientRect();
  const k = r.width / $('frame-canvas').width;
  return {x: r.left + (best[0] + 0.5) * state.scale * k, y: r.top + (best[1] + 0.5) * state.scale * k};
};

function showHover(d, node) {
  if (node === null) {
    $('hover-info').textContent = 'hover a segment';
    return;
  }
  const s = d.byNode.get(node);
  const inter = d.neighbours.get(node) || [];
  const cross = s.cross_session_degree || 0;
  $('hover-info').textContent =
      `node ${node} (frame ${state.frame}, segment ${s.segment}` +
      (multiSession() ? `, session ${sessionName(sessionOf(state.frame))} index ${s.key.index}` : '') + `): ` +
      `area ${s.area} px, degree ${s.intra_degree + s.inter_degree + cross} (${s.intra_degree} intra, ` +
      `${s.inter_degree} inter` + (cross ? `, ${cross} cross-session` : '') + ')' +
      (inter.length ? `; inter neighbours: ${inter.map((e) => `${e.neighbor} in frame ${e.frame}` +
                                                           (e.type === 'cross-session' ? ` (${sessionName(e.session)})` : ''))
                                                  .join(', ')}` : '');
}

function endpointText(e) { return e ? `${e.kind} ${e.id}` : '?'; }

function setEndpoint(e) {
  if (state.from === null || state.to !== null) {
    state.from = e;
    state.to = null;
    state.plan = null;
    state.planNodes = new Map();
    renderPlan();
  } else {
    state.to = e;
    requestPlan();
  }
  $('plan-endpoints').textContent = `from ${endpointText(state.from)} to ${endpointText(state.to)}`;
  markStripEndpoints();
  drawMain();
}

function planQuery() {
  const q = new URLSearchParams();
  q.set(state.from.kind === 'node' ? 'from' : 'from_frame', state.from.id);
  q.set(state.to.kind === 'node' ? 'to' : 'to_frame', state.to.id);
  q.set('mode', $('mode').value);
  return q.toString();
}

async function requestPlan() {
  if (!state.from || !state.to) return;
  const query = planQuery();
  $('plan-status').textContent = 'planning...';
  try {
    const plan = await getJson(`/api/plan?${query}`);
    if (query !== planQuery()) return;  // endpoints or mode changed meanwhile
    state.plan = plan;
    state.planNodes = new Map();
    plan.tracks.forEach((t, k) => {
      for (let i = t.first_step; i <= t.last_step; ++i) state.planNodes.set(plan.nodes[i].node, {step: i, track: k});
    });
    renderPlan(query);
  } catch (e) {
    state.plan = null;
    state.planNodes = new Map();
    renderPlan();
    $('plan-status').textContent = e.message;
    $('plan-status').className = 'error';
  }
  drawMain();
}

function renderPlan(query) {
  const list = $('plan-nodes');
  list.replaceChildren();
  const fig = $('plan-figure');
  const p = state.plan;
  $('plan-status').className = '';
  if (!p) {
    $('plan-status').textContent = '';
    fig.removeAttribute('src');
    return;
  }
  if (p.status !== 'found') {
    $('plan-status').textContent = `${p.mode}: no path (unreachable)`;
    fig.removeAttribute('src');
    return;
  }
  const sessions = p.sessions || [];
  const crossSteps = p.edges.filter((e) => e.type === 'cross-session').length;
  $('plan-status').textContent =
      `${p.mode}: cost ${p.cost} (${p.hops} hops), ${p.nodes.length} nodes in ${p.tracks.length} tracks, ` +
      `${p.frames.length} frames` +
      (sessions.length > 1 ? `; sessions ${sessions.map((x) => sessionName(x.index)).join(' -> ')} ` +
                             `(${crossSteps} cross-session steps)` : '');
  p.nodes.forEach((n, i) => {
    const li = document.createElement('li');
    li.dataset.node = n.node;
    li.dataset.session = n.session ?? 0;
    const type = i > 0 ? p.edges[i - 1].type : '';
    const hop = type === 'intra', cross = type === 'cross-session';
    li.className = hop ? 'hop' : cross ? 'cross' : '';
    if (multiSession()) li.style.borderLeft = `4px solid ${rgb(sessionColour(n.session ?? 0))}`;
    li.textContent = `node ${n.node} (frame ${n.frame}, segment ${n.segment})` + (hop ? ' - hop' : '') +
        (cross ? ` - cross-session to ${sessionName(n.session)}` : '');
    li.addEventListener('click', () => showFrame(n.frame));
    list.append(li);
  });
  fig.src = `/api/plan.png?${query}`;
}

function markStripEndpoints() {
  const frames = new Set([state.from, state.to].filter((e) => e && e.kind === 'frame').map((e) => e.id));
  for (const fig of document.querySelectorAll('#strip figure'))
    fig.classList.toggle('endpoint', frames.has(Number(fig.dataset.frame)));
}

function showFrame(f) {
  if (!state.info || f < 0 || f >= state.info.frames) return;
  state.frame = f;
  state.hover = null;
  drawMain();
  const fig = document.querySelector(`#strip figure[data-frame="${f}"]`);
  if (fig) fig.scrollIntoView({block: 'nearest', inline: 'nearest'});
}

function buildStrip() {
  const strip = $('strip');
  for (let f = 0; f < state.info.frames; ++f) {
    const fig = document.createElement('figure');
    fig.dataset.frame = f;
    if (f === state.frame) fig.classList.add('current');
    const img = document.createElement('img');
    img.loading = 'lazy';
    img.alt = `frame ${f}`;
    img.src = `/api/frames/${f}/image.png`;
    // The session's colour as a bar under the thumbnail (issue 26).
    const session = sessionOf(f);
    fig.dataset.session = session;
    const bar = document.createElement('div');
    bar.className = 'session-bar';
    bar.style.background = rgb(sessionColour(session));
    bar.title = sessionName(session);
    const cap = document.createElement('figcaption');
    cap.textContent = f;
    fig.append(img, bar, cap);
    fig.addEventListener('click', (ev) => {
      if (ev.shiftKey) setEndpoint({kind: 'frame', id: f});
      else showFrame(f);
    });
    strip.append(fig);
  }
}

async function runQuery(text) {
  $('query-status').className = 'muted';
  $('query-status').textContent = 'querying...';
  $('query-results').replaceChildren();
  state.highlights = new Map();
  try {
    const r = await getJson(`/api/query?${new URLSearchParams({text, top: '10'})}`);
    const list = $('query-results');
    const add = (x, what, colour) => {
      state.highlights.set(x.node, colour);
      const li = document.createElement('li');
      li.textContent = `${what}node ${x.node} (frame ${x.frame}) score ${x.score.toFixed(3)}`;
      li.addEventListener('click', () => showFrame(x.frame));
      list.append(li);
    };
    if (r.kind === 'text') {
      $('query-status').textContent = `"${r.query}": ${r.results.length} best matching segments`;
      r.results.forEach((x) => add(x, '', [60, 220, 120]));
      if (r.results.length) showFrame(r.results[0].frame);
    } else {
      $('query-status').textContent = `relational (${r.parser}): target "${r.target}", reference "${r.reference}"` +
          (r.found ? `; chosen target ${r.chosen.target.node}, path cost ${r.path_cost}` : '; no pair is connected');
      r.reference_candidates.forEach((x) => add(x, 'reference ', [255, 150, 40]));
      r.target_candidates.forEach((x) => add(x, 'target ', [60, 220, 120]));
      if (r.found) {
        state.highlights.set(r.chosen.target.node, [255, 0, 255]);
        showFrame(r.chosen.target.frame);
      }
    }
  } catch (e) {
    $('query-status').className = 'error';
    $('query-status').textContent = e.message;
  }
  drawMain();
}

async function localize(file) {
  $('localize-status').className = 'muted';
  $('localize-status').textContent = `localizing ${file.name}...`;
  try {
    const r = await getJson('/api/localize', {method: 'POST', body: file,
                                              headers: {'Content-Type': 'application/octet-stream'}});
    state.highlights = new Map(r.matches.map((m) => [m.node, [0, 230, 255]]));
    $('localize-status').textContent = r.frame === null
        ? `${file.name}: not localized (0 of ${r.segments} segments matched)`
        : `${file.name}: frame ${r.frame}` + (r.session && multiSession() ? ` in session ${sessionName(r.session.index)}` : '') +
          ` (${r.votes} votes; ${r.matches.length} of ${r.segments} segments matched)`;
    if (r.frame !== null) showFrame(r.frame);
    else drawMain();
  } catch (e) {
    $('localize-status').className = 'error';
    $('localize-status').textContent = e.message;
  }
}

async function setupReplay() {
  if (!state.info.replay_steps) return;
  const r = await getJson('/api/replay');
  $('replay-panel').classList.remove('hidden');
  $('replay-summary').textContent =
      `${r.steps} frames` + (r.final_state ? `, final state ${r.final_state}` : '') +
      (r.reason && r.reason !== 'none' ? ` (${r.reason})` : '') +
      (r.goal_node !== undefined ? `, goal node ${r.goal_node}` : '');
  const slider = $('replay-step');
  slider.max = Math.max(0, r.steps - 1);
  const show = (k) => {
    $('replay-image').src = `/api/replay/${k}.png`;
    $('replay-index').textContent = `${k} / ${r.steps - 1}`;
    const c = r.commands[k];
    $('replay-command').textContent = c
        ? `state ${c.state}  v ${Number(c.v).toFixed(2)}  omega ${Number(c.omega).toFixed(2)}  ` +
          `matches ${c.matches}  path length ${c.path_length}` +
          (c.localized_frame !== undefined ? `  localized in frame ${c.localized_frame}` : '') +
          (c.reason && c.reason !== 'none' ? `  stop: ${c.reason}` : '')
        : '(no command recorded: the folder has no run.json)';
  };
  slider.addEventListener('input', () => show(Number(slider.value)));
  let timer = null;
  $('replay-play').addEventListener('click', () => {
    if (timer) { clearInterval(timer); timer = null; $('replay-play').textContent = 'play'; return; }
    $('replay-play').textContent = 'pause';
    timer = setInterval(() => {
      const k = (Number(slider.value) + 1) % r.steps;
      slider.value = k;
      show(k);
    }, 200);
  });
  if (r.topdown) {
    $('replay-topdown').src = '/api/replay/topdown.png';
    $('replay-topdown').classList.remove('hidden');
  }
  show(0);
}

// The summary panel: one legend row per session (its colour, name, id,
// frames, nodes), the map's cross-session edges and stale nodes, and on a
// map of several sessions the session graph.
function buildSessionsPanel() {
  const info = state.info;
  const list = $('session-legend');
  list.replaceChildren();
  info.sessions.forEach((x, s) => {
    const li = document.createElement('li');
    li.dataset.session = s;
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = rgb(sessionColour(s));
    const text = document.createElement('span');
    text.className = 'session-text';
    const last = x.first_frame + x.frames - 1;
    text.textContent = `${sessionName(s)}: frames ${x.first_frame}..${last} (${x.frames}), ${x.nodes} nodes` +
        (x.id ? `, id ${x.id.slice(0, 8)}` : '') + (x.created ? `, ${x.created}` : '');
    text.title = [x.id, x.source, x.descriptor_name].filter(Boolean).join('  ');
    li.append(sw, text);
    li.addEventListener('click', () => showFrame(x.first_frame));
    list.append(li);
  });
  $('session-summary').textContent = `${info.sessions.length} session${info.sessions.length > 1 ? 's' : ''}, ` +
      `${info.cross_session_edges ?? 0} cross-session edges, ${info.stale_nodes ?? 0} stale nodes`;
}

// The session graph (a map of several sessions): one row per session, its
// frames as ticks in its colour, the frame pairs joined by cross-session
// edges as lines between the rows (wider for more edges), the current
// frame marked. Click a tick to show that frame.
// Rows 28 px apart, closer (at least 6) when many sessions would make the
// graph taller than about 300 px.
const sessionRowHeight = () => Math.max(6, Math.min(28, 300 / Math.max(1, state.info.sessions.length - 1)));
function frameXY(f, width) {
  const info = state.info, s = sessionOf(f), x = info.sessions[s];
  const rowH = sessionRowHeight(), pad = 10;
  const k = x.frames > 1 ? (f - x.first_frame) / (x.frames - 1) : 0.5;
  return [pad + k * (width - 2 * pad), pad + s * rowH];
}

function drawSessionGraph() {
  const links = state.sessionLinks;
  const canvas = $('session-graph');
  if (!links || !multiSession()) return;
  const info = state.info, width = canvas.width;
  const rowH = sessionRowHeight(), tick = Math.min(6, rowH / 2 - 1);
  canvas.height = Math.ceil(20 + rowH * (info.sessions.length - 1));
  const ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, width, canvas.height);
  const most = Math.max(1, ...links.pairs.map((p) => p.edges));
  ctx.setLineDash([4, 3]);
  for (const p of links.pairs) {
    const [xa, ya] = frameXY(p.a, width), [xb, yb] = frameXY(p.b, width);
    ctx.strokeStyle = 'rgba(255, 255, 255, 0.55)';
    ctx.lineWidth = 1 + 2 * p.edges / most;
    ctx.beginPath();
    ctx.moveTo(xa, ya);
    ctx.lineTo(xb, yb);
    ctx.stroke();
  }
  ctx.setLineDash([]);
  for (let f = 0; f < info.frames; ++f) {
    const [x, y] = frameXY(f, width);
    ctx.fillStyle = rgb(sessionColour(sessionOf(f)));
    ctx.fillRect(x - 1.5, y - tick, 3, 2 * tick);
  }
  const [cx, cy] = frameXY(state.frame, width);
  ctx.strokeStyle = '#ffd54a';
  ctx.lineWidth = 2;
  ctx.strokeRect(cx - 4, cy - tick - 3, 8, 2 * tick + 6);
}

async function setupSessionGraph() {
  if (!multiSession()) return;
  const links = await getJson('/api/session_links');
  state.sessionLinks = links;
  $('session-graph').classList.remove('hidden');
  $('session-links').textContent = `${links.edges} cross-session edges join ${links.pairs.length} frame pairs`;
  $('session-links').dataset.edges = links.edges;
  $('session-links').dataset.pairs = links.pairs.length;
  $('session-graph').addEventListener('click', (ev) => {
    const c = $('session-graph'), r = c.getBoundingClientRect();
    const x = (ev.clientX - r.left) * (c.width / r.width), y = (ev.clientY - r.top) * (c.height / r.height);
    let best = null, bestD = Infinity;
    for (let f = 0; f < state.info.frames; ++f) {
      const [fx, fy] = frameXY(f, c.width);
      const dd = (fx - x) ** 2 + 4 * (fy - y) ** 2;
      if (dd < bestD) { bestD = dd; best = f; }
    }
    if (best !== null) showFrame(best);
  });
  drawSessionGraph();
}

async function main() {
  state.info = await getJson('/api/info');
  const info = state.info;
  $('map-name').textContent = info.map;
  if (!info.sessions || info.sessions.length === 0)  // a server before sessions: one
    info.sessions = [{name: '', id: '', first_frame: 0, frames: info.frames, nodes: info.nodes}];
  $('map-stats').textContent = `${info.frames} frames, ${info.nodes} nodes, ${info.intra_edges} intra and ` +
      `${info.inter_edges} inter edges` +
      (info.sessions.length > 1 ? `, ${info.sessions.length} sessions, ${info.cross_session_edges} cross-session edges`
                                : '') + `, ${info.descriptor_name}`;
  buildSessionsPanel();
  $('frame-count').textContent = info.frames - 1;
  if (info.frames === 0) return;
  // The first frame before the strip: its thumbnails would queue up ahead.
  const first = drawMain().then(buildStrip);
  if (!info.query) {
    $('query-text').disabled = $('query-button').disabled = true;
    $('query-text').placeholder = 'queries are off: ' + info.query_unavailable;
    $('query-status').textContent = info.query_unavailable;
  }
  if (!info.localize) $('localize-file').disabled = true;
  const canvas = $('frame-canvas');
  canvas.addEventListener('mousemove', async (ev) => {
    const d = await frameData(state.frame);
    const node = nodeAt(d, ev);
    if (node === state.hover) return;
    state.hover = node;
    showHover(d, node);
    drawMain();
  });
  canvas.addEventListener('mouseleave', () => { state.hover = null; drawMain(); });
  canvas.addEventListener('click', async (ev) => {
    const node = nodeAt(await frameData(state.frame), ev);
    if (node !== null) setEndpoint({kind: 'node', id: node});
  });
  $('prev').addEventListener('click', () => showFrame(state.frame - 1));
  $('next').addEventListener('click', () => showFrame(state.frame + 1));
  document.addEventListener('keydown', (ev) => {
    if (ev.target.tagName === 'INPUT') return;
    if (ev.key === 'ArrowLeft') showFrame(state.frame - 1);
    if (ev.key === 'ArrowRight') showFrame(state.frame + 1);
  });
  $('mode').addEventListener('change', requestPlan);
  $('query-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    const text = $('query-text').value.trim();
    if (text) runQuery(text);
  });
  $('localize-file').addEventListener('change', () => {
    const file = $('localize-file').files[0];
    if (file) localize(file);
  });
  await first;
  await setupSessionGraph();
  await setupReplay();
}

main().catch((e) => {
  document.body.dataset.error = e.message;
  $('map-stats').textContent = 'error: ' + e.message;
  $('map-stats').className = 'error';
});
