// End-to-end test of the study interface in Debian's chromium, driven by playwright-core: a
// participant registers, answers the trust question, draws, edits and deletes rules on the map,
// finishes the specification, answers queries (the page is never told which path is the learner's
// alternative), the server dies while an answer is in flight after committing it and is started
// again, and the page carries on to the next query without a reload, then the questionnaires and
// the SUS; the rows are checked through `aplnav study export`.
// It also measures (prints, never asserts) how long the next query takes to appear after an answer.
//
// usage: node study_e2e.mjs APLNAV_BINARY SOURCE_DIR [WORLD]
// Exit 77 (CTest: skipped) when chromium or playwright-core is missing.
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import readline from 'node:readline';
import assert from 'node:assert/strict';

import { answerQuestionnaire, chromiumOrSkip, launch, readCsv, SKIP, stopProcess } from './e2e_util.mjs';

const [aplnav, sourceDir, worldArg] = process.argv.slice(2);
if (!aplnav || !sourceDir) {
  console.error('usage: node study_e2e.mjs APLNAV_BINARY SOURCE_DIR [WORLD]');
  process.exit(2);
}
const chromium = await chromiumOrSkip();

const world = worldArg || path.join(sourceDir, 'worlds/tiny');
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'aplnav-e2e-'));
const db = path.join(tmp, 'study.db');
const ITERATIONS = 3;
let server = null;
let server0Port = 0;
let browser = null;

// Starts `aplnav serve` and resolves with its port once it prints where it listens.
function startServer(port) {
  return new Promise((resolve, reject) => {
    const proc = spawn(aplnav, ['serve', '--world', world, '--db', db, '--port', String(port),
      '--iterations', String(ITERATIONS)], { stdio: ['ignore', 'pipe', 'pipe'] });
    let stderr = '';
    proc.stderr.on('data', (d) => { stderr += d; });
    proc.on('exit', (code) => reject(new Error(`aplnav serve exited with ${code}: ${stderr}`)));
    const timer = setTimeout(() => reject(new Error('aplnav serve did not start within 60 s: ' + stderr)), 60000);
    readline.createInterface({ input: proc.stdout }).on('line', (line) => {
      const m = line.match(/listening on http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) {
        clearTimeout(timer);
        resolve({ proc, port: Number(m[1]) });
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

// Screen position of a map point [m] on an SVG map of the page.
async function screenPoint(page, selector, p) {
  return page.evaluate(([sel, x, y]) => {
    const svg = document.querySelector(sel);
    const box = svg.viewBox.baseVal;
    // the page's mapping: y up in the world, down in the SVG (app.js toSvg)
    const w = window.__world;
    const pt = svg.createSVGPoint();
    pt.x = x - w.origin[0];
    pt.y = w.origin[1] + box.height - y;
    const s = pt.matrixTransform(svg.getScreenCTM());
    return { x: s.x, y: s.y };
  }, [selector, p[0], p[1]]);
}

async function clickMap(page, p) {
  const s = await screenPoint(page, '#spec-map', p);
  await page.mouse.click(s.x, s.y);
}

async function waitSaved(page) {
  await page.waitForFunction(() => /saved \(revision \d+\)/.test(document.querySelector('#save-status').textContent));
}



const T0 = Date.now();
const step = (m) => { if (process.env.APLNAV_E2E_DEBUG) console.log(`${((Date.now() - T0) / 1000).toFixed(1)} s: ${m}`); };
const latencies = [];
const chosen = [];
const pageErrors = [];

// The page's query as the API gives it to the browser.
async function pageQuery(page) {
  const state = await page.evaluate(() => fetch('/api/state', {
    headers: { Authorization: 'Bearer ' + localStorage.getItem('aplnav_token') },
  }).then((r) => r.json()));
  return state.query;
}

// Answers query k with `choice`. With `crash`, the answer reaches the server and is committed, then
// the server is stopped before the page gets the reply, and started again: the page must carry on
// to the next query by itself, without a reload.
let violationsSeen = 0;  // broken rules listed over the queries shown
async function answerQuery(page, k, choice, crash = false) {
  // the query is shown once its image has loaded
  await page.waitForSelector(`#interaction[data-shown="${k}"]`);
  // the browser learns nothing of which side is the learner's alternative
  const q = await pageQuery(page);
  assert.equal(q.iteration, k);
  assert.equal(q.alternative, undefined);
  assert.equal(q.time_saving_s, undefined);
  chosen.push(choice);
  assert.equal(await page.textContent('[data-testid="iteration"]'), `(${k} of at most ${ITERATIONS})`);
  // the task in the areas' display names (the tiny world's), never their ids
  const names = { west: 'West storage', east: 'East dock', north: 'North work area' };
  assert.equal(await page.textContent('[data-testid="task"]'), `${names[q.from]} → ${names[q.to]}`);
  for (const label of ['A', 'B']) {
    assert.match(await page.textContent(`[data-testid="time-${label}"]`), /\d/);
    // each broken rule with how much of it (metres inside, against the road, or seconds over a limit)
    const items = await page.$$eval(`[data-testid="violated-${label}"] li`, (lis) => lis.map((li) => li.textContent));
    assert.equal(items.length, Math.max(1, q.paths[label].violated.length));
    if (q.paths[label].violated.length) {
      violationsSeen += items.length;
      for (const text of items) assert.match(text, /: \d+\.\d (m inside|m against its direction|s above the limit)/);
    }
  }
  await page.check(`[data-testid="choose-${choice}"]`);
  await page.check('[data-testid="rating_a-2"]');
  await page.check('[data-testid="rating_b-4"]');
  if (await page.isVisible('[data-testid="reason"]')) {
    await page.fill('[data-testid="reason"]', `reason for answer ${k}`);
  }
  if (crash) {
    let crashed = null;
    await page.route('**/api/answer', async (route) => {
      crashed = (async () => {
        const reply = await route.fetch();  // the server commits the answer and replies ...
        assert.equal(reply.status(), 200);
        await stopServer();                 // ... and dies before the page gets the reply
        await route.abort('connectionreset');
        server = await startServer(server0Port);
      })();
      await crashed;
    }, { times: 1 });
    await page.click('[data-testid="submit-answer"]');
    // the page reads the state again once the server is back, and shows the next query
    await page.waitForSelector(`#interaction[data-shown="${k + 1}"]`, { timeout: 90000 });
    await crashed;
    await page.unroute('**/api/answer');
    return;
  }
  const t0 = Date.now();
  await page.click('[data-testid="submit-answer"]');
  if (k < ITERATIONS) {
    await page.waitForSelector(`#interaction[data-shown="${k + 1}"]`);
    const inPage = await page.getAttribute('#interaction', 'data-wait-ms');
    latencies.push(`${Date.now() - t0} ms (in the page: ${inPage} ms)`);
  }
}

async function main() {
  server = await startServer(0);
  const port = server.port;
  server0Port = port;
  const base = `http://127.0.0.1:${port}/`;
  browser = await launch(chromium);
  // a fresh profile per run: a new browser context
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  const page = await context.newPage();
  page.on('pageerror', (e) => pageErrors.push(e));
  const worldInfo = await (await fetch(base + 'api/world')).json();
  await page.addInitScript((w) => { window.__world = w; }, worldInfo);
  await page.goto(base);

  step('participant id an');
  // participant id and consent: the server's text, paragraph by paragraph
  await page.waitForFunction(() => document.querySelectorAll('#consent-text p').length === 2);
  assert.match(await page.textContent('[data-testid="consent-text"]'), /You may stop at any time/);
  await page.fill('[data-testid="participant-id"]', 'E2E01');
  await page.check('[data-testid="consent"]');
  await page.click('[data-testid="start"]');
  await answerQuestionnaire(page, { trust: 7 });

  step('specification: an');
  // specification: an avoid zone, a one-way road with its direction, a speed zone that is then deleted
  await page.waitForSelector('#specification:not([hidden])');
  // the tools are the server's kinds of rule, in its order
  const tools = await page.$$eval('[data-tool]:not([data-tool="select"])', (bs) => bs.map((b) => b.dataset.tool));
  assert.deepEqual(tools, worldInfo.rule_kinds.map((k) => k.type));
  const W = worldInfo.width_m, H = worldInfo.height_m, [ox, oy] = worldInfo.origin;
  const at = (fx, fy) => [ox + fx * W, oy + fy * H];
  await page.click('[data-testid="tool-avoid"]');
  for (const p of [at(0.40, 0.35), at(0.55, 0.35), at(0.55, 0.60), at(0.40, 0.60)]) await clickMap(page, p);
  await page.keyboard.press('Enter');
  await waitSaved(page);
  await page.click('[data-testid="tool-one_way_road"]');
  for (const p of [at(0.25, 0.05), at(0.75, 0.05), at(0.75, 0.22), at(0.25, 0.22)]) await clickMap(page, p);
  await clickMap(page, at(0.25, 0.05));  // clicking the first corner closes the polygon
  await clickMap(page, at(0.28, 0.13));
  await clickMap(page, at(0.72, 0.13));
  await waitSaved(page);
  await page.click('[data-testid="tool-speed_limit"]');
  for (const p of [at(0.05, 0.70), at(0.20, 0.70), at(0.12, 0.90)]) await clickMap(page, p);
  await page.keyboard.press('Enter');
  await waitSaved(page);
  assert.equal(await page.locator('#rule-list li').count(), 3);
  // a kind with a factor is listed with the server's label and default factor
  const slow = worldInfo.rule_kinds.find((k) => k.type === 'speed_limit');
  assert.equal(await page.textContent('#rule-list li[data-rule="speed_limit1"]'),
    `speed_limit1: ${slow.label} (${slow.factor.default} × speed)`);
  step('edit: select the ');
  // edit: select the avoid zone, drag a corner, reverse the road, delete the speed zone
  await page.click('[data-testid="tool-select"]');
  await page.click('#rule-list li[data-rule="avoid1"]');
  const corner = await screenPoint(page, '#spec-map', at(0.55, 0.60));
  await page.mouse.move(corner.x, corner.y);
  await page.mouse.down();
  const moved = await screenPoint(page, '#spec-map', at(0.58, 0.65));
  await page.mouse.move(moved.x, moved.y, { steps: 5 });
  await page.mouse.up();
  await waitSaved(page);
  await page.click('#rule-list li[data-rule="one_way_road1"]');
  await page.click('[data-testid="reverse"]');
  await waitSaved(page);
  await page.click('#rule-list li[data-rule="speed_limit1"]');
  await page.click('[data-testid="delete-rule"]');
  await waitSaved(page);
  assert.equal(await page.locator('#rule-list li').count(), 2);
  step('an off-map or bro');
  // an off-map or broken shape is refused by the server with a message (a self-crossing polygon)
  await page.click('[data-testid="tool-avoid"]');
  for (const p of [at(0.05, 0.05), at(0.30, 0.40), at(0.30, 0.05), at(0.05, 0.40)]) await clickMap(page, p);
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => document.querySelector('#save-status').textContent === 'not saved');
  assert.match(await page.textContent('[data-testid="error"]'), /polygon/);
  await page.click('[data-testid="tool-select"]');
  await page.click('#rule-list li[data-rule="avoid2"]');
  await page.click('[data-testid="delete-rule"]');
  await waitSaved(page);
  step('the preview shows');
  // the preview shows the initial-specification paths of the checked tasks
  await page.waitForFunction(() => /→/.test(document.querySelector('#preview-status').textContent));
  // tasks and area labels in display names, no raw id
  assert.match(await page.textContent('#preview-status'), /(West storage|East dock|North work area) → /);
  assert.doesNotMatch(await page.textContent('#preview-tasks'), /->|\b(west|east|north)\b/);
  const labels = await page.locator('#spec-map .area-label').allTextContents();
  assert.ok(labels.includes('West storage') && labels.includes('Walkway'), labels.join(', '));
  assert.ok(await page.locator('#spec-map .preview-path').count() >= 1);
  await page.screenshot({ path: path.join(tmp, 'specification.png') });
  await page.click('[data-testid="finish-spec"]');
  await answerQuestionnaire(page, { how_well: 7, confidence: 8 });

  step('interaction: two ');
  // interaction: two answers, a restart, the rest; a server built without the learner says so
  await page.waitForSelector('#interaction:not([hidden])');
  await page.waitForSelector('#interaction[data-shown="1"], #error:not([hidden])');
  const error = await page.textContent('[data-testid="error"]');
  if (/cannot go on/.test(error)) {
    console.log(`SKIP: the drawing phase passed, but ${error}`);
    process.exitCode = SKIP;
    return;
  }
  await answerQuery(page, 1, 'A');
  await page.screenshot({ path: path.join(tmp, 'interaction.png') });
  await answerQuery(page, 2, 'B', true);
  await answerQuery(page, 3, 'B');
  await answerQuestionnaire(page, { how_well: 6, confidence: 7 });
  const sus = {};
  for (let i = 1; i <= 10; i++) sus[`sus_${i}`] = i % 2 ? 4 : 2;
  await answerQuestionnaire(page, sus);
  await page.waitForSelector('#done:not([hidden])');
  // the participant's own SUS score is not shown: this server was started without --show-sus-score
  assert.equal(await page.textContent('[data-testid="sus-score"]'), '');

  step('the next participant on the same computer');
  // finished: the browser holds no token, a reload shows the welcome page, and so does the button
  assert.equal(await page.evaluate(() => localStorage.getItem('aplnav_token')), null);
  await page.click('[data-testid="next-participant"]');
  await page.waitForSelector('#consent:not([hidden])');
  assert.equal(await page.inputValue('[data-testid="participant-id"]'), '');
  assert.equal(await page.isChecked('[data-testid="consent"]'), false);
  await page.reload();
  await page.waitForSelector('#consent:not([hidden])');

  step('the rows, through');
  // the rows, through the export
  const out = path.join(tmp, 'export');
  // the database keeps the study's scenario: no --world needed
  execFileSync(aplnav, ['study', 'export', '--db', db, '--out', out]);
  const study = readCsv(path.join(out, 'participants.csv'));  // the synthetic study's format
  assert.equal(study.length, 1);
  assert.equal(study[0].n_rules, '2');
  assert.equal(study[0].iterations, String(ITERATIONS));
  const answersShown = readCsv(path.join(out, 'answers.csv'));
  const taken = answersShown.filter((a) => a.choice === a.alternative).length;
  assert.equal(study[0].accepted, String(taken));
  assert.ok(Math.abs(Number(study[0].alpha_all) - taken / ITERATIONS) < 1e-6);
  assert.match(fs.readFileSync(path.join(out, 'results.txt'), 'utf8'), /1 participant/);
  const participants = readCsv(path.join(out, 'responses.csv'));
  assert.equal(participants.length, 1);
  assert.equal(participants[0].participant_id, 'E2E01');
  assert.equal(participants[0].phase, 'done');
  assert.equal(participants[0].rules, '2');
  assert.equal(participants[0].answers, String(ITERATIONS));
  assert.equal(participants[0]['trust.trust'], '7');
  assert.equal(participants[0].sus_score, '75.0');
  // the consent, with the version of the text shown, and that text
  assert.equal(participants[0].consent_version, worldInfo.consent.version);
  assert.equal(fs.readFileSync(path.join(out, 'consent', worldInfo.consent.version + '.txt'), 'utf8'),
    worldInfo.consent.text + '\n');
  const answers = readCsv(path.join(out, 'answers.csv'));
  assert.deepEqual(answers.map((a) => a.choice), chosen);
  // one answer each, the crashed one kept once
  assert.deepEqual(answers.map((a) => a.iteration), ['1', '2', '3']);
  assert.deepEqual(answers.map((a) => a.chose_alternative), answers.map((a) => (a.choice === a.alternative ? '1' : '0')));
  assert.deepEqual(answers.map((a) => a.rating_b), ['4', '4', '4']);
  assert.equal(answers[2].reason, 'reason for answer 3');
  const rules = fs.readFileSync(path.join(out, 'rules', 'E2E01.yaml'), 'utf8');
  assert.match(rules, /id: avoid1\n {4}type: avoid/);
  assert.match(rules, /id: one_way_road1\n {4}type: one_way_road/);

  assert.ok(violationsSeen > 0, 'no query showed a broken rule');
  console.log(`next-query latency after an answer (click to image shown), world ${path.basename(world)}: ` +
    latencies.join(', '));
  assert.deepEqual(pageErrors, []);
}

try {
  await main();
  if (!process.exitCode) console.log('e2e: the study interface passed');
} catch (e) {
  console.error(e);
  console.error(`e2e: failed; database and screenshots kept in ${tmp}`);
  process.exitCode = 1;
} finally {
  step('closing the browser');
  if (browser) await browser.close();
  step('stopping the server');
  await stopServer();
  step('stopped');
  if (process.exitCode !== 1 && !process.env.APLNAV_E2E_KEEP) fs.rmSync(tmp, { recursive: true, force: true });
}
