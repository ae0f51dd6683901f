// The experimenter's view of `aplnav serve` (/admin): lists every participant's phase, iteration,
// condition, time in phase and last activity from /api/admin/participants and refreshes itself every
// few seconds; re-issues a participant's token, withdraws a participant (after a confirmation naming
// them), and starts an export in the background. The experimenter token comes from the address
// (/admin#token=..., as aplnav serve prints it) or the form, and is kept for this tab only
// (sessionStorage), so that a participant later at the same computer does not find it.
'use strict';

const ADMIN_KEY = 'aplnav_admin_token';
const REFRESH_MS = 3000;

const admin = { token: sessionStorage.getItem(ADMIN_KEY), timer: null, busy: false };

// The token of the address, kept for this tab and taken out of the address bar and the history; true
// if there was one.
function takeTokenFromAddress() {
  const m = location.hash.match(/^#token=([0-9a-f]{32})$/);
  if (!m) return false;
  admin.token = m[1];
  sessionStorage.setItem(ADMIN_KEY, m[1]);
  history.replaceState(null, '', location.pathname + location.search);
  return true;
}
takeTokenFromAddress();
// the printed address pasted into a tab that shows this page already
window.addEventListener('hashchange', () => { if (takeTokenFromAddress()) refresh(); });

async function call(method, path, body) {
  const headers = { Authorization: 'Bearer ' + admin.token };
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

// "3 min 05 s" for a number of seconds.
function duration(s) {
  if (s === null || s === undefined) return '';
  s = Math.floor(s);
  if (s < 60) return `${s} s`;
  const m = Math.floor(s / 60);
  if (m < 60) return `${m} min ${String(s % 60).padStart(2, '0')} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

function cell(row, text) {
  const td = document.createElement('td');
  td.textContent = text;
  row.appendChild(td);
  return td;
}

function button(label, testid, onClick) {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = label;
  b.dataset.testid = testid;
  b.addEventListener('click', onClick);
  return b;
}

function renderOverview(data) {
  const d = data.design;
  document.getElementById('design').textContent =
    `World ${data.world}. Assignment ${d.assignment}` + (d.source ? ` (${d.source})` : '') + '. Conditions: ' +
    d.conditions.map((c) => `${c.name} (${c.settings.policy}, ${c.settings.learner}, ` +
      `${c.settings.iterations} iterations; ` +
      (c.scenario ? `${c.world}, lattice ${c.scenario.lattice} m; ` : '') +
      `${c.participants} participant(s))`).join('; ') + '.';

  const body = document.getElementById('participant-rows');
  body.replaceChildren();
  for (const p of data.participants) {
    const tr = document.createElement('tr');
    tr.dataset.participant = p.participant_id;
    cell(tr, p.participant_id);
    cell(tr, p.condition).dataset.testid = 'condition';
    cell(tr, p.phase).dataset.testid = 'phase';
    cell(tr, `${p.answered} of ${p.iterations}`).dataset.testid = 'iteration';
    cell(tr, duration(p.time_in_phase_s));
    cell(tr, `${p.last_activity_at} (${duration(p.idle_s)} ago)`);
    const actions = cell(tr, '');
    actions.appendChild(button('New token', 'reissue', () => reissue(p.participant_id)));
    actions.appendChild(button('Withdraw', 'withdraw', () => withdraw(p.participant_id)));
    body.appendChild(tr);
  }

  const gone = document.getElementById('withdrawn-rows');
  gone.replaceChildren();
  for (const w of data.withdrawn) {
    const tr = document.createElement('tr');
    tr.dataset.participant = w.participant_id;
    for (const v of [w.participant_id, w.condition, w.phase, w.withdrawn_at]) cell(tr, v);
    gone.appendChild(tr);
  }
  renderExport(data.export);
  document.getElementById('updated').textContent = 'updated ' + data.now;
}

function renderExport(e) {
  const status = document.getElementById('export-status');
  document.getElementById('export').disabled = e.state === 'running' || e.state === 'unavailable';
  if (e.state === 'none') status.textContent = 'no export yet';
  else if (e.state === 'unavailable') status.textContent = 'this server has no export folder';
  else if (e.state === 'running') status.textContent = `running since ${e.started_at}: ${e.folder}`;
  else if (e.state === 'done') status.textContent = `done at ${e.finished_at}: ${e.files} file(s) in ${e.folder}`;
  else status.textContent = `failed: ${e.error}`;
  status.dataset.state = e.state;
}

async function refresh() {
  if (admin.busy) return;
  admin.busy = true;
  try {
    const data = await call('GET', '/api/admin/participants');
    document.getElementById('login').hidden = true;
    document.getElementById('overview').hidden = false;
    renderOverview(data);
    showError('');
  } catch (e) {
    if (e.status === 401) {
      sessionStorage.removeItem(ADMIN_KEY);
      admin.token = null;
      document.getElementById('overview').hidden = true;
      document.getElementById('login').hidden = false;
    }
    showError(e.message);
  } finally {
    admin.busy = false;
  }
}

async function reissue(id) {
  if (!confirm(`Give ${id} a new token? The browser they use now will need the new link.`)) return;
  try {
    const r = await call('POST', `/api/admin/participants/${encodeURIComponent(id)}/token`, {});
    const box = document.getElementById('handover');
    box.hidden = false;
    box.replaceChildren();
    box.append(`New link for ${r.participant_id} (open it in their browser; it works once per browser): `);
    const a = document.createElement('a');
    a.href = location.origin + r.link;
    a.textContent = location.origin + r.link;
    a.dataset.testid = 'handover-link';
    box.appendChild(a);
  } catch (e) {
    showError(e.message);
  }
}

async function withdraw(id) {
  const typed = prompt(`Withdraw ${id}? This deletes all of their data from the database and from later ` +
    `exports, and cannot be undone. Type the participant id to confirm.`);
  if (typed === null) return;
  try {
    await call('POST', `/api/admin/participants/${encodeURIComponent(id)}/withdraw`, { confirm: typed });
    await refresh();
  } catch (e) {
    showError(e.message);
  }
}

document.getElementById('login-form').addEventListener('submit', (ev) => {
  ev.preventDefault();
  admin.token = document.getElementById('admin-token').value.trim();
  sessionStorage.setItem(ADMIN_KEY, admin.token);
  refresh();
});

document.getElementById('export').addEventListener('click', async () => {
  try {
    renderExport(await call('POST', '/api/admin/export', {}));
  } catch (e) {
    showError(e.message);
  }
});

if (admin.token) {
  refresh();
} else {
  document.getElementById('login').hidden = false;
}
admin.timer = setInterval(() => { if (admin.token) refresh(); }, REFRESH_MS);
