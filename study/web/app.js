// The aplnav study page: talks to the JSON API of `aplnav serve` (study/api.h) and shows the
// phase the participant is in. Plain browser JavaScript, no build step. The server is the authority on
// the phase and validates everything; the page keeps only the token (localStorage) and the rules being
// drawn, which it saves as a new revision after every change. What kinds of rule there are (their
// labels, whether they have a direction or a speed factor, their colours) it learns from the server's
// "rule_kinds" (worlds/rules.h) and knows nothing else of them.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const TOKEN_KEY = 'aplnav_token';
const PREVIEW_COLOURS = ['#6a1b9a', '#00838f', '#ad1457', '#4e342e', '#283593'];

// A token handed over in the address (the experimenter's view re-issues one as /#token=...): kept like
// a registration's, and taken out of the address bar and the history at once.
(function takeTokenFromAddress() {
  const m = location.hash.match(/^#token=([0-9a-f]{32})$/);
  if (!m) return;
  localStorage.setItem(TOKEN_KEY, m[1]);
  history.replaceState(null, '', location.pathname + location.search);
})();

const app = {
  world: null,
  token: localStorage.getItem(TOKEN_KEY),
  state: null,
  rules: [],            // the rules being drawn (specification phase)
  tool: null,           // a rule type, 'select', or null
  draft: null,          // {type, points, direction: [from?], stage: 'polygon'|'direction'}
  selected: null,       // id of the selected rule
  drag: null,           // {rule, index} while a corner is dragged
  saveTimer: null,
  saveSeq: 0,
  previewTasks: [],
  queryChoice: null,
  imageUrl: null,
  resyncing: null,      // the running resync(), if any
};

// --- talking to the server

async function api(method, path, body) {
  const headers = {};
  if (app.token) headers.Authorization = 'Bearer ' + app.token;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const res = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  let data = null;
  try { data = await res.json(); } catch (e) { data = null; }
  if (!res.ok) {
    const err = new Error((data && data.error) || ('request failed with status ' + res.status));
    err.status = res.status;
    throw err;
  }
  return data;
}

function showError(message) {
  const box = document.getElementById('error');
  box.textContent = message || '';
  box.hidden = !message;
}

// Where the page is: the phase and the open query.
function viewKey(state) { return state ? `${state.phase}:${state.query ? state.query.iteration : ''}` : ''; }

// After any failed request: shows the message, reads the server's state again (retrying while the
// server cannot be reached, e.g. during a restart) and, when the server has moved on (an answer
// committed whose reply was lost, a step taken in another tab), shows where it is. When the page is
// still where the server is, what the participant entered stays as it is.
async function resync(message) {
  showError(message);
  if (app.resyncing) return app.resyncing;
  app.resyncing = (async () => {
    for (let attempt = 0; attempt < 120; attempt++) {
      try {
        const state = await api('GET', '/api/state');
        if (viewKey(state) !== viewKey(app.state)) {
          render(state);
          showError('');
        } else if (attempt > 0) {
          showError(message + ' The connection is back; please try again.');
        }
        return;
      } catch (e) {
        if (e.status === 401) {
          localStorage.removeItem(TOKEN_KEY);
          app.token = null;
          show('consent');
          return;
        }
        if (e.status) return;  // the server answered: the message stands
        showError(message + ' (the study server cannot be reached; trying again…)');
        await new Promise((resolve) => { setTimeout(resolve, Math.min(250 * 2 ** attempt, 4000)); });
      }
    }
  })();
  try { await app.resyncing; } finally { app.resyncing = null; }
  return undefined;
}

// --- the kinds of rule, as the server describes them

function ruleKind(type) { return app.world.rule_kinds.find((k) => k.type === type) || null; }
function kindLabel(type) { const k = ruleKind(type); return k ? k.label : type; }
// a colour '#rrggbb' with each channel scaled by f (the outlines: darker than the fill)
function shade(hex, f) {
  const n = parseInt(hex.slice(1), 16);
  return '#' + [n >> 16, (n >> 8) & 255, n & 255].map((v) => Math.round(v * f).toString(16).padStart(2, '0')).join('');
}

// --- map coordinates: SVG user units are metres along the map image's axes (the image as drawn, turned
// by the map's yaw in the map frame), y up in the world, down on screen; points sent and received are
// in the map frame

function toSvg(p) {
  const w = app.world;
  const yaw = w.yaw_rad || 0, c = Math.cos(yaw), s = Math.sin(yaw);
  const dx = p[0] - w.origin[0], dy = p[1] - w.origin[1];
  const gx = yaw ? c * dx + s * dy : dx, gy = yaw ? -s * dx + c * dy : dy;
  return [gx, w.height_m - gy];
}
function fromSvg(x, y) {
  const w = app.world;
  const yaw = w.yaw_rad || 0, c = Math.cos(yaw), s = Math.sin(yaw);
  const gx = x, gy = w.height_m - y;
  const mx = yaw ? c * gx - s * gy : gx, my = yaw ? s * gx + c * gy : gy;
  return [round2(mx + w.origin[0]), round2(my + w.origin[1])];
}
// a length that looks the same on any map: 1/70 of its longer side [m]
function mapUnit() { return Math.max(app.world.width_m, app.world.height_m) / 70; }
function round2(v) { return Math.round(v * 100) / 100; }
function pointsAttr(points) { return points.map((p) => toSvg(p).join(',')).join(' '); }

function el(name, attrs, parent) {
  const e = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function eventPoint(svg, ev) {
  const pt = svg.createSVGPoint();
  pt.x = ev.clientX; pt.y = ev.clientY;
  const p = pt.matrixTransform(svg.getScreenCTM().inverse());
  const w = app.world;
  return fromSvg(Math.min(Math.max(p.x, 0), w.width_m), Math.min(Math.max(p.y, 0), w.height_m));
}

// What a participant reads for an area or a task: the display names the server gives ("South dock",
// "South dock -> Storage B"); ids ("dock_south", "dock_south->storage_b") stay the server's and the logs'.
function areaName(id) {
  const a = app.world.areas.find((x) => x.id === id);
  return a ? a.name || a.id : id;
}
function taskName(task) {
  const name = (app.world.task_names || {})[task];
  if (name) return name.replace(' -> ', ' → ');
  const [from, to] = task.split('->');
  return to === undefined ? task : `${areaName(from)} → ${areaName(to)}`;
}

// The map image and the labelled areas, as the base layer of an SVG.
function drawBase(svg) {
  const w = app.world;
  svg.innerHTML = '';
  svg.setAttribute('viewBox', `0 0 ${w.width_m} ${w.height_m}`);
  // text, corner handles and arrow heads in proportion to the map, strokes in pixels (style.css)
  svg.style.fontSize = `${Math.max(w.width_m, w.height_m) / 70}px`;
  el('image', { href: w.map_url || '/api/world/map.png', x: 0, y: 0, width: w.width_m, height: w.height_m,
    preserveAspectRatio: 'none' }, svg);
  const areas = el('g', { class: 'areas' }, svg);
  const colours = { high_pedestrian_traffic: '#8e24aa', loading_dock: '#fdd835', storage: '#fb8c00',
    robot_parking_charging: '#43a047', human_work_area: '#1e3a8a', human_break_area: '#1e3a8a',
    assembly_line: '#4fc3f7' };
  for (const a of w.areas) {
    el('polygon', { class: 'area', points: pointsAttr(a.polygon), fill: colours[a.kind] || '#999',
      stroke: colours[a.kind] || '#999' }, areas);
    const [x, y] = toSvg(a.poi);
    const t = el('text', { class: 'area-label', x, y }, areas);
    t.textContent = a.name || a.id;
  }
  return { rules: el('g', { class: 'rules' }, svg), overlay: el('g', { class: 'overlay' }, svg) };
}

function drawRule(layer, rule, classes) {
  const kind = ruleKind(rule.type);
  const g = el('g', { 'data-rule': rule.id }, layer);
  const attrs = { class: `rule ${rule.type} ${classes || ''}`, points: pointsAttr(rule.polygon), 'data-rule': rule.id };
  if (kind) Object.assign(attrs, { fill: kind.colour, stroke: shade(kind.colour, 0.7) });
  el('polygon', attrs, g);
  if (rule.direction) drawArrow(g, rule.direction, !!(kind && kind.both_ways), kind ? shade(kind.colour, 0.6) : '#333');
  return g;
}

function drawArrow(layer, dir, twoWay, colour) {
  const [a, b] = [toSvg(dir[0]), toSvg(dir[1])];
  const dx = b[0] - a[0], dy = b[1] - a[1];
  const len = Math.hypot(dx, dy) || 1;
  const ux = dx / len, uy = dy / len, h = Math.min(1.5 * mapUnit(), len / 3);
  const head = (p, sx, sy) => `M${p[0] - h * sx + h * 0.5 * sy},${p[1] - h * sy - h * 0.5 * sx} L${p[0]},${p[1]} ` +
    `L${p[0] - h * sx - h * 0.5 * sy},${p[1] - h * sy + h * 0.5 * sx}`;
  let d = `M${a[0]},${a[1]} L${b[0]},${b[1]} ` + head(b, ux, uy);
  if (twoWay) d += ' ' + head(a, -ux, -uy);
  el('path', { class: 'arrow', d, stroke: colour }, layer);
}

// How much a path breaks a rule: metres inside an avoid zone or against a road's direction, seconds
// above a speed limit (the length and time of its edges in the rule's penalty constraints).
function violationExtent(type, v) {
  if (type === 'speed_limit') return `${v.time_s.toFixed(1)} s above the limit (${v.length_m.toFixed(1)} m)`;
  if (type === 'avoid') return `${v.length_m.toFixed(1)} m inside`;
  return `${v.length_m.toFixed(1)} m against its direction`;
}

// --- phases

function show(id) {
  for (const s of document.querySelectorAll('section')) s.hidden = s.id !== id;
}

function render(state) {
  app.state = state;
  document.getElementById('status').textContent =
    `participant ${state.participant_id} · ${state.phase.replace(/_/g, ' ')}`;
  const q = app.world.questionnaires;
  switch (state.phase) {
    case 'trust': return showQuestionnaire(q.trust);
    case 'specification': return showSpecification(state);
    case 'specification_assessment': return showQuestionnaire(q.specification_assessment);
    case 'interaction': return showInteraction(state);
    case 'interaction_assessment': return showQuestionnaire(q.interaction_assessment);
    case 'sus': return showQuestionnaire(q.sus);
    case 'done':
      // finished: this browser forgets the participant, so that a reload or the next person on a
      // shared computer gets the welcome page (the answers are on the server)
      localStorage.removeItem(TOKEN_KEY);
      app.token = null;
      show('done');
      document.getElementById('sus-score').textContent =
        state.sus_score !== undefined ? `Your System Usability Scale score: ${state.sus_score}` : '';
      return undefined;
    default:
      return showError('unknown phase ' + state.phase);
  }
}

async function refresh() {
  try {
    render(await api('GET', '/api/state'));
  } catch (e) {
    if (e.status === 401) {
      localStorage.removeItem(TOKEN_KEY);
      app.token = null;
      show('consent');
    } else {
      await resync(e.message);
    }
  }
}

// the next participant on this computer: a fresh welcome page
document.getElementById('next-participant').addEventListener('click', () => {
  localStorage.removeItem(TOKEN_KEY);
  app.token = null;
  app.state = null;
  document.getElementById('consent-form').reset();
  document.getElementById('status').textContent = '';
  showError('');
  show('consent');
});

// participant id and consent
document.getElementById('consent-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  showError('');
  try {
    const res = await api('POST', '/api/participants', {
      participant_id: document.getElementById('participant-id').value.trim(),
      consent: document.getElementById('consent-check').checked,
      consent_version: app.world.consent.version,  // the text shown
    });
    app.token = res.token;
    localStorage.setItem(TOKEN_KEY, res.token);
    // the world of the participant's condition (a study's conditions may run on different maps)
    app.world = await api('GET', '/api/world');
    render(res.state);
  } catch (e) { showError(e.message); }
});

// a scale of radio buttons min..max with labelled ends
function scale(container, name, min, max, minLabel, maxLabel) {
  container.innerHTML = '';
  if (minLabel) container.append(minLabel);
  for (let v = min; v <= max; v++) {
    const label = document.createElement('label');
    const input = document.createElement('input');
    Object.assign(input, { type: 'radio', name, value: String(v), required: true });
    input.dataset.testid = `${name}-${v}`;
    label.append(input, String(v));
    container.append(label);
  }
  if (maxLabel) container.append(maxLabel);
}

function showQuestionnaire(q) {
  show('questionnaire');
  document.getElementById('q-title').textContent = q.title;
  const items = document.getElementById('q-items');
  items.innerHTML = '';
  const form = document.getElementById('q-form');
  form.dataset.name = q.name;
  q.items.forEach((it, i) => {
    const div = document.createElement('div');
    div.className = 'q-item';
    const p = document.createElement('p');
    p.textContent = (q.items.length > 1 ? `${i + 1}. ` : '') + it.text;
    const s = document.createElement('div');
    s.className = 'scale';
    scale(s, it.key, it.min, it.max, it.min_label, it.max_label);
    div.append(p, s);
    items.append(div);
  });
}

document.getElementById('q-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  showError('');
  const form = ev.target;
  const q = app.world.questionnaires[form.dataset.name];
  const answers = {};
  for (const it of q.items) {
    const checked = form.querySelector(`input[name="${it.key}"]:checked`);
    if (checked) answers[it.key] = Number(checked.value);
  }
  try {
    render(await api('POST', '/api/questionnaire/' + q.name, { answers }));
  } catch (e) { await resync(e.message); }
});

// --- specification: drawing, editing and deleting rules

let specLayers = null;

function showSpecification(state) {
  show('specification');
  if (!specLayers) {
    specLayers = drawBase(document.getElementById('spec-map'));
    app.rules = state.rules || [];
    const box = document.getElementById('preview-tasks');
    box.innerHTML = '';
    if (!app.world.preview_available) {
      document.getElementById('preview-status').textContent =
        'Path preview is not available in this version of the study server.';
    }
    app.world.preview_tasks.forEach((t, i) => {
      const label = document.createElement('label');
      const input = document.createElement('input');
      Object.assign(input, { type: 'checkbox', value: t, checked: i < 3 });
      input.addEventListener('change', () => schedulePreview());
      label.append(input, ' ' + taskName(t));
      label.style.color = PREVIEW_COLOURS[i % PREVIEW_COLOURS.length];
      box.append(label);
    });
    schedulePreview();
  }
  drawRules();
}

function ruleById(id) { return app.rules.find((r) => r.id === id); }

// the kind's type name and the first free number: avoid1, one_way_road2, ...
function nextId(type) {
  let n = 1;
  while (ruleById(`${type}${n}`)) n++;
  return `${type}${n}`;
}

function drawRules() {
  const layer = specLayers.rules;
  layer.innerHTML = '';
  for (const r of app.rules) drawRule(layer, r, r.id === app.selected ? 'selected' : '');
  // corner handles of the selected rule
  const sel = ruleById(app.selected);
  if (sel && app.tool === 'select') {
    sel.polygon.forEach((p, i) => {
      const [x, y] = toSvg(p);
      el('circle', { class: 'vertex', cx: x, cy: y, r: mapUnit() * 0.7, 'data-vertex': i }, layer);
    });
  }
  // the rule being drawn
  const o = specLayers.overlay;
  o.querySelectorAll('.draft, .draft-arrow').forEach((n) => n.remove());
  if (app.draft) {
    const pts = app.draft.points;
    if (pts.length) el('polyline', { class: 'draft', points: pointsAttr(pts.concat(app.draft.stage === 'direction' ? [pts[0]] : [])) }, o);
    if (app.draft.direction.length === 1) {
      const [x, y] = toSvg(app.draft.direction[0]);
      el('circle', { class: 'draft', cx: x, cy: y, r: mapUnit() * 0.5 }, o);
    }
  }
  // the list
  const list = document.getElementById('rule-list');
  list.innerHTML = '';
  for (const r of app.rules) {
    const li = document.createElement('li');
    const kind = ruleKind(r.type);
    li.textContent = `${r.id}: ${kindLabel(r.type)}` +
      (kind && kind.factor ? ` (${r.factor ?? kind.factor.default} × speed)` : '');
    li.dataset.rule = r.id;
    if (r.id === app.selected) li.className = 'selected';
    li.addEventListener('click', () => { setTool('select'); select(r.id); });
    list.append(li);
  }
  // the editor of the selected rule
  const editor = document.getElementById('rule-editor');
  editor.hidden = !sel;
  if (sel) {
    const kind = ruleKind(sel.type);
    document.getElementById('edit-id').textContent = `${sel.id} (${kindLabel(sel.type)})`;
    document.getElementById('reverse').hidden = !sel.direction;
    document.getElementById('factor-label').hidden = !(kind && kind.factor);
    if (kind && kind.factor) {
      // the spinner stays inside the kind's range; what is typed goes to the server, which checks it
      const input = document.getElementById('factor');
      const step = Number(input.step) || 0.1;
      input.min = String(Math.round(Math.max(kind.factor.min_exclusive + step, kind.factor.min || 0) * 1e6) / 1e6);
      input.max = String(Math.round((kind.factor.max_exclusive - step) * 1e6) / 1e6);
      input.value = sel.factor ?? kind.factor.default;
    }
  }
}

function setTool(tool) {
  app.tool = tool;
  app.draft = tool && tool !== 'select' ? { type: tool, points: [], direction: [], stage: 'polygon' } : null;
  if (tool !== 'select') app.selected = null;
  for (const b of document.querySelectorAll('[data-tool]')) b.classList.toggle('active', b.dataset.tool === tool);
  const hint = {
    select: 'Click a rule to select it; drag its corners to reshape it.',
  }[tool];
  if (hint) document.getElementById('spec-hint').textContent = hint;
  drawRules();
}

function select(id) {
  app.selected = id;
  drawRules();
}

// the tools: one per kind of rule the server lists, before "Select and edit"
function buildTools() {
  const selectTool = document.querySelector('[data-tool="select"]');
  for (const k of app.world.rule_kinds) {
    const b = document.createElement('button');
    b.dataset.tool = k.type;
    b.dataset.testid = `tool-${k.type}`;
    b.textContent = k.label.charAt(0).toUpperCase() + k.label.slice(1);
    selectTool.before(b);
  }
  for (const b of document.querySelectorAll('[data-tool]')) {
    b.addEventListener('click', () => setTool(b.dataset.tool));
  }
}

function closePolygon() {
  const d = app.draft;
  if (!d || d.stage !== 'polygon' || d.points.length < 3) return;
  const kind = ruleKind(d.type);
  if (kind && kind.direction) {
    d.stage = 'direction';
    document.getElementById('save-status').textContent = 'Now click where the road starts, then where it ends.';
    drawRules();
  } else {
    finishDraft();
  }
}

function finishDraft() {
  const d = app.draft;
  const rule = { id: nextId(d.type), type: d.type, polygon: d.points };
  if (d.direction.length === 2) rule.direction = d.direction;
  const kind = ruleKind(d.type);
  if (kind && kind.factor) rule.factor = kind.factor.default;
  app.rules.push(rule);
  app.draft = { type: d.type, points: [], direction: [], stage: 'polygon' };
  drawRules();
  scheduleSave();
}

const specMap = document.getElementById('spec-map');
specMap.addEventListener('pointerdown', (ev) => {
  if (!app.world) return;
  const p = eventPoint(specMap, ev);
  if (app.tool === 'select') {
    const vertex = ev.target.dataset && ev.target.dataset.vertex;
    if (vertex !== undefined && app.selected) {
      app.drag = { rule: app.selected, index: Number(vertex) };
      specMap.setPointerCapture(ev.pointerId);
      return;
    }
    const id = ev.target.dataset && ev.target.dataset.rule;
    select(id || null);
    return;
  }
  const d = app.draft;
  if (!d) return;
  if (d.stage === 'polygon') {
    // clicking near the first corner closes the polygon
    if (d.points.length >= 3) {
      const first = toSvg(d.points[0]), here = toSvg(p);
      const closeRadius = 10 / specMap.getScreenCTM().a;  // 10 pixels, in metres
      if (Math.hypot(first[0] - here[0], first[1] - here[1]) < closeRadius) return closePolygon();
    }
    d.points.push(p);
  } else {
    d.direction.push(p);
    if (d.direction.length === 2) {
      if (Math.hypot(d.direction[1][0] - d.direction[0][0], d.direction[1][1] - d.direction[0][1]) < 0.05) {
        d.direction.pop();
        return;
      }
      document.getElementById('save-status').textContent = '';
      return finishDraft();
    }
  }
  drawRules();
  return undefined;
});

specMap.addEventListener('pointermove', (ev) => {
  if (!app.drag) return;
  const r = ruleById(app.drag.rule);
  if (!r) return;
  r.polygon[app.drag.index] = eventPoint(specMap, ev);
  drawRules();
});

specMap.addEventListener('pointerup', () => {
  if (!app.drag) return;
  app.drag = null;
  scheduleSave();
});

document.addEventListener('keydown', (ev) => {
  if (document.getElementById('specification').hidden) return;
  if (ev.target.tagName === 'INPUT' || ev.target.tagName === 'TEXTAREA') return;
  if (ev.key === 'Enter' && app.draft) {
    ev.preventDefault();  // not a click on the focused tool button
    closePolygon();
  }
  if (ev.key === 'Escape') setTool(app.tool);
  if ((ev.key === 'Delete' || ev.key === 'Backspace') && app.selected) deleteSelected();
});

function deleteSelected() {
  app.rules = app.rules.filter((r) => r.id !== app.selected);
  app.selected = null;
  drawRules();
  scheduleSave();
}

document.getElementById('delete-rule').addEventListener('click', deleteSelected);
document.getElementById('reverse').addEventListener('click', () => {
  const r = ruleById(app.selected);
  if (r && r.direction) r.direction = [r.direction[1], r.direction[0]];
  drawRules();
  scheduleSave();
});
document.getElementById('factor').addEventListener('change', (ev) => {
  const r = ruleById(app.selected);
  if (r) r.factor = Number(ev.target.value);
  drawRules();
  scheduleSave();
});

// every change is saved as a new revision on the server, which checks it
function scheduleSave() {
  clearTimeout(app.saveTimer);
  document.getElementById('save-status').textContent = 'saving…';
  app.saveTimer = setTimeout(save, 250);
}

async function save() {
  const seq = ++app.saveSeq;
  try {
    const res = await api('PUT', '/api/rules', { rules: app.rules });
    if (seq !== app.saveSeq) return;
    document.getElementById('save-status').textContent = `saved (revision ${res.revision})`;
    showError('');
    schedulePreview();
  } catch (e) {
    if (seq !== app.saveSeq) return;
    document.getElementById('save-status').textContent = 'not saved';
    await resync('Your rules could not be saved: ' + e.message);
  }
}

function schedulePreview() {
  clearTimeout(app.previewTimer);
  app.previewTimer = setTimeout(preview, 150);
}

async function preview() {
  if (!app.world.preview_available || !specLayers) return;
  const tasks = [...document.querySelectorAll('#preview-tasks input:checked')].map((i) => i.value);
  const status = document.getElementById('preview-status');
  const layer = specLayers.overlay;
  try {
    const res = await api('POST', '/api/preview', { rules: app.rules, tasks });
    layer.querySelectorAll('.preview-path').forEach((n) => n.remove());
    const lines = [];
    res.tasks.forEach((t) => {
      const i = app.world.preview_tasks.indexOf(t.task);
      el('polyline', { class: 'preview-path', points: pointsAttr(t.points),
        stroke: PREVIEW_COLOURS[i % PREVIEW_COLOURS.length] }, layer);
      lines.push(`${taskName(t.task)}: ${t.time_s.toFixed(1)} s (${t.base_time_s.toFixed(1)} s without rules)` +
        (t.violated.length ? `, breaks ${t.violated.join(', ')}` : ''));
    });
    status.textContent = lines.join(' · ');
  } catch (e) {
    status.textContent = 'No preview: ' + e.message;
  }
}

document.getElementById('finish-spec').addEventListener('click', async () => {
  showError('');
  try {
    clearTimeout(app.saveTimer);
    await api('PUT', '/api/rules', { rules: app.rules });
    render(await api('POST', '/api/specification/submit', {}));
  } catch (e) { await resync(e.message); }
});

// --- interaction: two paths, the choice, both ratings, sometimes a reason

function formatTime(s) {
  const m = Math.floor(s / 60);
  return m ? `${m} min ${(s - 60 * m).toFixed(0)} s` : `${s.toFixed(1)} s`;
}

async function showInteraction(state) {
  show('interaction');
  // data-shown names the iteration whose query is completely shown (image included)
  const section = document.getElementById('interaction');
  section.dataset.shown = '';
  const q = state.query;
  if (!q) {
    showError(state.unavailable ? 'The study cannot go on here: ' + state.unavailable : 'No query is open.');
    return undefined;
  }
  document.getElementById('iteration').textContent = `(${q.iteration} of at most ${state.iterations})`;
  document.getElementById('task').textContent = `${areaName(q.from)} → ${areaName(q.to)}`;
  app.queryChoice = null;
  const form = document.getElementById('answer-form');
  form.reset();
  form.dataset.iteration = q.iteration;
  for (const label of ['A', 'B']) {
    const path = q.paths[label];
    document.querySelector(`[data-testid="time-${label}"]`).textContent = formatTime(path.time_s);
    const ul = document.querySelector(`[data-testid="violated-${label}"]`);
    ul.innerHTML = '';
    if (!path.violated.length) ul.innerHTML = '<li>none</li>';
    for (const id of path.violated) {
      const li = document.createElement('li');
      const r = (state.rules || []).find((x) => x.id === id);
      // how much of it, as the learner counts it
      const v = (path.violations || []).find((x) => x.rule === id);
      li.textContent = (r ? `${id} (${kindLabel(r.type)})` : id) + (v && r ? ': ' + violationExtent(r.type, v) : '');
      li.addEventListener('mouseenter', () => highlight([id]));
      li.addEventListener('mouseleave', () => highlight(null));
      ul.append(li);
    }
    const r = app.world.rating;
    scale(document.querySelector(`.scale[data-rating="rating_${label.toLowerCase()}"]`), `rating_${label.toLowerCase()}`,
      r.min, r.max, 'not acceptable', 'fully acceptable');
  }
  document.querySelectorAll('fieldset.path').forEach((f) => f.classList.remove('chosen'));
  document.getElementById('reason-label').hidden = !q.reason_asked;
  document.getElementById('reason').required = !!q.reason_asked;
  // the rendered image, fetched with the token while the small map is drawn
  const imageRequest = q.image === false ? null
    : fetch(`/api/query/${q.iteration}/image`, { headers: { Authorization: 'Bearer ' + app.token } });
  drawQueryMap(state, q);
  const img = document.getElementById('query-image');
  img.removeAttribute('src');
  img.dataset.iteration = '';
  const note = document.getElementById('image-note');
  note.hidden = q.image !== false;
  if (q.image === false) {
    // this server renders no images: the paths are on the map below, and the page says so
    img.hidden = true;
    section.dataset.shown = String(q.iteration);
    return undefined;
  }
  img.hidden = false;
  let res = null;
  try { res = await imageRequest; } catch (e) { res = null; }
  if (res && res.ok) {
    if (app.imageUrl) URL.revokeObjectURL(app.imageUrl);
    app.imageUrl = URL.createObjectURL(await res.blob());
    img.onload = () => {
      img.dataset.iteration = String(q.iteration);
      // how long the participant waited from their answer until this query was on screen [ms]
      if (app.answeredAt) section.dataset.waitMs = String(Math.round(performance.now() - app.answeredAt));
      section.dataset.shown = String(q.iteration);
    };
    img.src = app.imageUrl;
  } else {
    showError('The query image could not be loaded.');
  }
  return undefined;
}

// The small map beside the image: the map and the rules are drawn once, the paths for each query.
let queryLayers = null;
function drawQueryMap(state, q) {
  if (!queryLayers) {
    queryLayers = drawBase(document.getElementById('query-map'));
    for (const r of state.rules || []) drawRule(queryLayers.rules, r, '');
  }
  const layers = queryLayers;
  layers.overlay.innerHTML = '';
  for (const p of document.querySelectorAll('#query-map polygon.rule')) p.classList.remove('highlight');
  for (const label of ['A', 'B']) {
    el('polyline', { class: `query-path ${label}`, points: pointsAttr(q.paths[label].points),
      'data-path': label }, layers.overlay);
  }
  const ends = q.paths.A.points;
  if (ends.length) {
    for (const [p, text] of [[ends[0], 'start'], [ends[ends.length - 1], 'goal']]) {
      const [x, y] = toSvg(p);
      el('circle', { cx: x, cy: y, r: mapUnit() * 0.6, fill: '#000' }, layers.overlay);
      el('text', { class: 'endpoint', x: x + mapUnit(), y: y - mapUnit() }, layers.overlay).textContent = text;
    }
  }
}

// marks the perimeters of the given rules (or those the chosen path breaks) on the small map
function highlight(ids) {
  const q = app.state && app.state.query;
  if (!q) return;
  const show = ids || (app.queryChoice ? q.paths[app.queryChoice].violated : []);
  for (const p of document.querySelectorAll('#query-map polygon.rule')) {
    p.classList.toggle('highlight', show.includes(p.dataset.rule));
  }
}

for (const input of document.querySelectorAll('input[name="choice"]')) {
  input.addEventListener('change', () => {
    app.queryChoice = input.value;
    document.querySelectorAll('fieldset.path').forEach((f) => f.classList.toggle('chosen', f.dataset.path === input.value));
    document.querySelectorAll('#query-map .query-path').forEach((p) => p.classList.toggle('chosen', p.dataset.path === input.value));
    highlight(null);
  });
}

document.getElementById('answer-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  showError('');
  const form = ev.target;
  const value = (name) => { const c = form.querySelector(`input[name="${name}"]:checked`); return c ? c.value : null; };
  const body = {
    iteration: Number(form.dataset.iteration),
    choice: value('choice'),
    rating_a: Number(value('rating_a')),
    rating_b: Number(value('rating_b')),
  };
  if (!document.getElementById('reason-label').hidden) body.reason = document.getElementById('reason').value;
  app.answeredAt = performance.now();
  try {
    render(await api('POST', '/api/answer', body));
  } catch (e) { await resync(e.message); }
});

// --- start: the world (with a token, the participant's condition's), then wherever the participant is

(async function start() {
  try {
    app.world = await api('GET', '/api/world');
  } catch (e) {
    showError('The study server cannot be reached: ' + e.message);
    return;
  }
  // the consent text as plain text, a paragraph per blank-line-separated block
  const consent = document.getElementById('consent-text');
  for (const para of app.world.consent.text.split(/\n\s*\n/)) {
    const p = document.createElement('p');
    p.textContent = para;
    consent.append(p);
  }
  buildTools();
  if (app.token) await refresh();
  else show('consent');
}());
