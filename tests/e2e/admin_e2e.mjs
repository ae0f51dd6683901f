// End-to-end test of the experimenter's view in Debian's chromium, driven by playwright-core: a study
// of two conditions (`aplnav serve --design`, Latin-square assignment), two participants in their own
// browser contexts, and the experimenter's /admin page opened from the address aplnav serve prints.
// The page lists each participant's condition, phase and iteration as they go; it re-issues a
// participant's token (the link continues their session in a new browser, the old browser is sent
// back to the welcome page); it withdraws a participant (their rows leave the database, the export
// lists them as withdrawn only, and their id cannot register again); and it runs an export in the
// background whose per-condition tables are checked.
//
// usage: node admin_e2e.mjs APLNAV_BINARY SOURCE_DIR
// Exit 77 (CTest: skipped) when chromium or playwright-core is missing.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import readline from 'node:readline';
import assert from 'node:assert/strict';

import { answerQuestionnaire, chromiumOrSkip, launch, readCsv, stopProcess } from './e2e_util.mjs';

const [aplnav, sourceDir] = process.argv.slice(2);
if (!aplnav || !sourceDir) {
  console.error('usage: node admin_e2e.mjs APLNAV_BINARY SOURCE_DIR');
  process.exit(2);
}
const chromium = await chromiumOrSkip();

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'aplnav-admin-e2e-'));
const db = path.join(tmp, 'study.db');
const design = path.join(tmp, 'design.yaml');
fs.writeFileSync(design, [
  'conditions:',
  '  - name: paper',
  '    policy: minvertex',
  '    iterations: 2',
  '  - name: random',
  '    policy: random',
  '    iterations: 3',
  '    seed: condition',
  '    lattice: 0.5',  // its own scenario: a finer graph of the same map
  'assignment: latin_square',
  '',
].join('\n'));
let server = null;
let browser = null;

// Starts `aplnav serve` with the design; resolves with its port and the experimenter's address.
function startServer() {
  return new Promise((resolve, reject) => {
    const proc = spawn(aplnav, ['serve', '--world', path.join(sourceDir, 'worlds/tiny'), '--db', db, '--port', '0',
      '--design', design, '--export-dir', path.join(tmp, 'exports')], { stdio: ['ignore', 'pipe', 'pipe'] });
    let stderr = '';
    let adminUrl = null;
    proc.stderr.on('data', (d) => { stderr += d; });
    proc.on('exit', (code) => reject(new Error(`aplnav serve exited with ${code}: ${stderr}`)));
    const timer = setTimeout(() => reject(new Error('aplnav serve did not start within 60 s: ' + stderr)), 60000);
    readline.createInterface({ input: proc.stdout }).on('line', (line) => {
      const a = line.match(/experimenter's view (http:\/\/\S+\/admin#token=[0-9a-f]{32})/);
      if (a) adminUrl = a[1];
      const m = line.match(/listening on http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) {
        clearTimeout(timer);
        resolve({ proc, port: Number(m[1]), adminUrl });
      }
    });
  });
}

async function stopServer() {
  if (!server) return;
  const { proc } = server;
  server = null;
  await stopProcess(proc);
}



// A participant in a browser context of their own: registered on the page, the trust question
// answered, three rules stored (through the page's own API from the browser, to keep the test short;
// drawing is study_e2e.mjs's), the specification finished and assessed on the page.
async function participantToInteraction(context, base, id) {
  const page = await context.newPage();
  await page.goto(base);
  await page.waitForSelector('#consent:not([hidden])');
  await page.fill('[data-testid="participant-id"]', id);
  await page.check('[data-testid="consent"]');
  await page.click('[data-testid="start"]');
  await answerQuestionnaire(page, { trust: 5 });
  await page.waitForSelector('#specification:not([hidden])');
  const status = await page.evaluate(async () => {
    const r = await fetch('/api/rules', {
      method: 'PUT',
      headers: { Authorization: 'Bearer ' + localStorage.getItem('aplnav_token'), 'Content-Type': 'application/json' },
      // tiny's own rules (worlds/tiny/rules.yaml) but its two-way road, as the page sends them
      body: JSON.stringify({ rules: [
        { id: 'south_road', type: 'one_way_road', polygon: [[2.5, 0.5], [9.5, 0.5], [9.5, 2.5], [2.5, 2.5]],
          direction: [[2.5, 1.5], [9.5, 1.5]] },
        { id: 'walkway_avoid', type: 'avoid', polygon: [[7.0, 0.3], [8.0, 0.3], [8.0, 2.0], [7.0, 2.0]] },
        { id: 'dock_slow', type: 'speed_limit', polygon: [[9.5, 0.5], [11.5, 0.5], [11.5, 5.5], [9.5, 5.5]], factor: 0.5 },
      ] }),
    });
    return r.status;
  });
  assert.equal(status, 200);
  await page.reload();
  await page.waitForSelector('#specification:not([hidden])');
  assert.equal(await page.locator('#rule-list li').count(), 3);
  await page.click('[data-testid="finish-spec"]');
  await answerQuestionnaire(page, { how_well: 6, confidence: 6 });
  await page.waitForSelector('#interaction[data-shown="1"]');
  return page;
}

async function answerQuery(page, k, budget) {
  await page.waitForSelector(`#interaction[data-shown="${k}"]`);
  assert.equal(await page.textContent('[data-testid="iteration"]'), `(${k} of at most ${budget})`);
  await page.check('[data-testid="choose-A"]');
  await page.check('[data-testid="rating_a-3"]');
  await page.check('[data-testid="rating_b-3"]');
  if (await page.isVisible('[data-testid="reason"]')) await page.fill('[data-testid="reason"]', `reason ${k}`);
  await page.click('[data-testid="submit-answer"]');
}

// The experimenter page's row of a participant, once it shows `want` (a partial row).
async function waitRow(admin, id, want) {
  const sel = `[data-testid="participants"] tr[data-participant="${id}"]`;
  await admin.waitForFunction(([s, w]) => {
    const tr = document.querySelector(s);
    if (!tr) return false;
    const get = (t) => tr.querySelector(`[data-testid="${t}"]`).textContent;
    return Object.entries(w).every(([k, v]) => get(k) === v);
  }, [sel, want], { timeout: 30000 });
}

async function main() {
  server = await startServer();
  const base = `http://127.0.0.1:${server.port}/`;
  assert.ok(server.adminUrl, 'aplnav serve printed no experimenter address');
  browser = await launch(chromium);
  const pageErrors = [];
  const newPageIn = async (context) => {
    const p = await context.newPage();
    p.on('pageerror', (e) => pageErrors.push(e));
    return p;
  };

  // the experimenter's view: without the token it asks for one; from the printed address it opens
  const experimenter = await browser.newContext({ viewport: { width: 1400, height: 900 } });
  const admin = await newPageIn(experimenter);
  await admin.goto(base + 'admin');
  await admin.waitForSelector('#login:not([hidden])');
  await admin.goto(server.adminUrl);
  await admin.waitForSelector('#overview:not([hidden])');
  assert.equal(new URL(admin.url()).hash, '', 'the token stays in the address bar');
  assert.match(await admin.textContent('[data-testid="design"]'), /latin_square/);
  assert.match(await admin.textContent('[data-testid="design"]'), /paper \(minvertex, feasible, 2 iterations/);
  assert.match(await admin.textContent('[data-testid="design"]'), /random \(random, feasible, 3 iterations; tiny, lattice 0\.5 m/);
  assert.equal(await admin.locator('#participant-rows tr').count(), 0);

  // two participants: the Latin square's first block puts them in paper, then random
  const c1 = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  const c2 = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  for (const c of [c1, c2]) c.on('page', (p) => p.on('pageerror', (e) => pageErrors.push(e)));
  const p1 = await participantToInteraction(c1, base, 'A01');
  await waitRow(admin, 'A01', { condition: 'paper', phase: 'interaction', iteration: '0 of 2' });
  const p2 = await participantToInteraction(c2, base, 'a02');
  await waitRow(admin, 'A02', { condition: 'random', phase: 'interaction', iteration: '0 of 3' });

  // the first participant's budget is their condition's: two queries, then the next questionnaire
  await answerQuery(p1, 1, 2);
  await waitRow(admin, 'A01', { iteration: '1 of 2' });
  await answerQuery(p1, 2, 2);
  await p1.waitForSelector('#questionnaire:not([hidden])');
  await waitRow(admin, 'A01', { phase: 'interaction_assessment', iteration: '2 of 2' });
  await answerQuery(p2, 1, 3);
  await waitRow(admin, 'A02', { iteration: '1 of 3' });

  // a new token for A02: the link continues their session in another browser; the old one is sent
  // back to the welcome page at its next request
  admin.once('dialog', (d) => d.accept());
  await admin.click('[data-testid="participants"] tr[data-participant="A02"] [data-testid="reissue"]');
  await admin.waitForSelector('[data-testid="handover-link"]');
  const link = await admin.getAttribute('[data-testid="handover-link"]', 'href');
  assert.match(link, /^http:\/\/127\.0\.0\.1:\d+\/#token=[0-9a-f]{32}$/);
  const c3 = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  const p3 = await newPageIn(c3);
  await p3.goto(link);
  await p3.waitForSelector('#interaction[data-shown="2"]');
  assert.equal(new URL(p3.url()).hash, '', 'the participant token stays in the address bar');
  await p2.reload();
  await p2.waitForSelector('#consent:not([hidden])');
  await answerQuery(p3, 2, 3);
  await waitRow(admin, 'A02', { iteration: '2 of 3' });

  // withdrawal: confirmed by typing the id; the row moves to the withdrawn table
  admin.once('dialog', (d) => d.accept('A02'));
  await admin.click('[data-testid="participants"] tr[data-participant="A02"] [data-testid="withdraw"]');
  await admin.waitForSelector('[data-testid="withdrawn"] tr[data-participant="A02"]');
  assert.equal(await admin.locator('[data-testid="participants"] tr[data-participant="A02"]').count(), 0);
  // their browser is back at the welcome page, and the id cannot register again
  await p3.reload();
  await p3.waitForSelector('#consent:not([hidden])');
  await p3.fill('[data-testid="participant-id"]', 'A02');
  await p3.check('[data-testid="consent"]');
  await p3.click('[data-testid="start"]');
  await p3.waitForFunction(() => /withdrew/.test(document.querySelector('[data-testid="error"]').textContent));

  // an export in the background, started from the page
  await admin.click('[data-testid="export"]');
  await admin.waitForSelector('[data-testid="export-status"][data-state="done"]', { timeout: 120000 });
  const status = await admin.textContent('[data-testid="export-status"]');
  const folder = status.slice(status.indexOf(' in ') + 4);
  assert.ok(fs.existsSync(path.join(folder, 'responses.csv')), `no export in ${folder}`);
  const responses = readCsv(path.join(folder, 'responses.csv'));
  assert.deepEqual(responses.map((r) => [r.participant_id, r.condition]), [['A01', 'paper']]);
  const withdrawn = readCsv(path.join(folder, 'withdrawals.csv'));
  assert.deepEqual(withdrawn.map((w) => [w.participant_id, w.condition, w.phase]), [['A02', 'random', 'interaction']]);
  const answers = readCsv(path.join(folder, 'answers.csv'));
  assert.deepEqual(answers.map((a) => [a.participant_id, a.condition, a.iteration]), [['A01', 'paper', '1'], ['A01', 'paper', '2']]);
  const paper = readCsv(path.join(folder, 'conditions', 'paper', 'participants.csv'));
  assert.deepEqual(paper.map((r) => [r.participant_id, r.iterations]), [['A01', '2']]);
  const random = readCsv(path.join(folder, 'conditions', 'random', 'participants.csv'));
  assert.equal(random.length, 0);
  const conditions = readCsv(path.join(folder, 'conditions.csv')).map((c) => c.condition);
  assert.deepEqual(conditions, ['paper', 'random']);
  assert.ok(!fs.readFileSync(path.join(folder, 'answers.csv'), 'utf8').includes('A02'));

  assert.deepEqual(pageErrors, []);
}

try {
  await main();
  if (!process.exitCode) console.log('e2e: the experimenter\'s view passed');
} catch (e) {
  console.error(e);
  console.error(`e2e: failed; database kept in ${tmp}`);
  process.exitCode = 1;
} finally {
  if (browser) await browser.close();
  await stopServer();
  if (process.exitCode !== 1) fs.rmSync(tmp, { recursive: true, force: true });
}
