// What the browser end-to-end tests share: the check for chromium and playwright-core (exit 77, which
// CTest reports as skipped, when either is missing), the browser's launch, stopping a server, reading
// the export's CSV files and answering a questionnaire on the study page.
import fs from 'node:fs';

export const SKIP = 77;
const CHROMIUM = '/usr/bin/chromium';

// playwright-core's chromium, or exits 77 saying what is missing.
export async function chromiumOrSkip() {
  if (!fs.existsSync(CHROMIUM)) {
    console.log(`SKIP: ${CHROMIUM} is missing (Debian package chromium; scripts/install-deps installs it)`);
    process.exit(SKIP);
  }
  try {
    return (await import('playwright-core')).chromium;
  } catch (e) {
    console.log('SKIP: playwright-core is not installed (scripts/install-node-deps runs npm ci)');
    process.exit(SKIP);
  }
}

// Debian's chromium, headless, without the network chatter of a desktop browser.
export function launch(chromium) {
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
}

// Stops a spawned `aplnav serve` with SIGTERM and resolves once it has exited.
export function stopProcess(proc) {
  proc.removeAllListeners('exit');
  return new Promise((resolve) => { proc.on('exit', resolve); proc.kill('SIGTERM'); });
}

// The fields of one line of the export's CSV files: quoted fields (text, always quoted by the
// export) unquoted, "" inside them read as "; no line breaks inside fields.
function csvFields(line) {
  const out = [];
  let i = 0;
  while (i <= line.length) {
    if (line[i] === '"') {
      let v = '';
      for (i += 1; i < line.length; i += 1) {
        if (line[i] === '"' && line[i + 1] === '"') { v += '"'; i += 1; } else if (line[i] === '"') break; else v += line[i];
      }
      out.push(v);
      i += 2;  // the closing quote and the comma
    } else {
      const end = line.indexOf(',', i) < 0 ? line.length : line.indexOf(',', i);
      out.push(line.slice(i, end));
      i = end + 1;
    }
  }
  return out;
}

// The rows of one of the export's CSV files as objects keyed by the header (no line breaks in fields).
export function readCsv(file) {
  const [header, ...rows] = fs.readFileSync(file, 'utf8').trim().split('\n');
  const keys = csvFields(header);
  return rows.map((r) => Object.fromEntries(csvFields(r).map((v, i) => [keys[i], v])));
}

// Answers the questionnaire the page shows: {item: value}.
export async function answerQuestionnaire(page, values) {
  await page.waitForSelector('#questionnaire:not([hidden])');
  for (const [key, v] of Object.entries(values)) await page.check(`[data-testid="${key}-${v}"]`);
  await page.click('[data-testid="q-submit"]');
}
