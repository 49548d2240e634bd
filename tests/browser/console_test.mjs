// Browser test of the live console (web/): a real emulated session in headless Chromium.
//
// node console_test.mjs --hilstation BIN --source SRC --out DIR --kind rwa|safe [--update-docs]
// --update-docs also writes the screenshot to docs/console-KIND.png (the operator guide's).
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { once } from 'node:events';

const argv = process.argv.slice(2);
const option = (name) => {
  const i = argv.indexOf(name);
  if (i < 0 || i + 1 >= argv.length) throw new Error(`missing ${name}`);
  return argv[i + 1];
};
const hilstation = path.resolve(option('--hilstation')), source = path.resolve(option('--source'));
const kind = option('--kind');
const out = path.resolve(option('--out'));
const updateDocs = argv.includes('--update-docs');
const { chromium } = createRequire(path.join(source, 'web/package.json'))('playwright-core');
const CONFIG = { rwa: 'config/rwa_orthogonal3.toml', safe: 'config/safe_full.toml' }[kind];
if (!CONFIG) throw new Error(`--kind rwa|safe, not ${kind}`);

const log = (...a) => console.log(`[${kind} ${process.uptime().toFixed(1)} s]`, ...a);
function check(condition, message) {
  if (!condition) throw new Error(`FAILED: ${message}`);
  log('ok:', message);
}
// Polls f until it returns a truthy value (returned) or the time is up (throws with message).
async function until(f, timeout_s, message) {
  const end = Date.now() + timeout_s * 1000;
  for (;;) {
    const value = await f();
    if (value) {
      log('ok:', message);
      return value;
    }
    if (Date.now() > end) throw new Error(`FAILED (${timeout_s} s): ${message}`);
    await new Promise((r) => setTimeout(r, 250));
  }
}

// The session: its pid is killed on every way out of this process.
let daemon = null;
const killDaemon = () => {
  if (daemon && daemon.exitCode === null && daemon.signalCode === null) {
    try { process.kill(daemon.pid, 'SIGKILL'); } catch { /* already gone */ }
  }
};
process.on('exit', killDaemon);
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => { killDaemon(); process.exit(1); });
// Before CTest's own timeout (180 s), which would leave the session to its --duration.
setTimeout(() => { console.error('FAILED: the test took more than 150 s'); process.exit(1); }, 150000).unref();

function startSession(runDir) {
  fs.rmSync(runDir, { recursive: true, force: true });
  const args = ['run', CONFIG, '--emulate', '--listen', '127.0.0.1:0', '--duration', '60',
    '--out', runDir, '--quiet', '--web-root', path.join(source, 'web')];
  log(hilstation, ...args);
  daemon = spawn(hilstation, args, { cwd: source, stdio: ['ignore', 'inherit', 'pipe'] });
  let stderr = '';
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no console URL on stderr in 30 s:\n${stderr}`)), 30000);
    daemon.stderr.on('data', (chunk) => {
      process.stderr.write(chunk);
      stderr += chunk;
      const match = /console: (http:\/\/\S+)/.exec(stderr);
      if (match) { clearTimeout(timer); resolve(match[1]); }
    });
    daemon.on('exit', (code) => reject(new Error(`hilstation exited (${code}) before its console URL:\n${stderr}`)));
  });
}

async function screenshot(page, name) {
  await page.mouse.move(0, 0); // no plot cursor in the picture
  await page.waitForTimeout(300);
  await page.screenshot({ path: path.join(out, name) });
  if (updateDocs) fs.copyFileSync(path.join(out, name), path.join(source, 'docs', name));
  log('screenshot', path.join(out, name));
}

// The timestamp the Euler plot's legend shows for the sample nearest the right edge of the plot.
async function newestPlotTimestamp(page, frame) {
  const canvas = frame.locator('.gl-plot-display-area canvas').first();
  const box = await canvas.boundingBox();
  await page.mouse.move(box.x + box.width - 2 - Math.random(), box.y + box.height / 2);
  const text = await frame.locator('.plot-legend-item').first().locator('td').nth(1).innerText();
  return Date.parse(text.trim().replace(' ', 'T')) || 0;
}

async function rwa(page) {
  const euler = page.locator('.c-fl-frame', { hasText: 'Euler angles (3-2-1)' });
  await euler.locator('.c-plot-legend__view-control').first().click();
  const first = await until(() => newestPlotTimestamp(page, euler), 20, 'the Euler plot shows a sample');
  const later = await until(async () => {
    const t = await newestPlotTimestamp(page, euler);
    return t > first + 1000 && t;
  }, 20, 'the Euler plot receives new samples');
  log(`the newest sample of the Euler plot is ${((later - first) / 1000).toFixed(1)} s newer`);
  await euler.locator('.c-plot-legend__view-control').first().click(); // collapsed again

  await command(page, 'fault', 'wheel1:bias=0.1');
  await until(() => page.locator('.hs-events__item', { hasText: 'wheel1:bias=0.1' }).count(), 10,
    'the fault appears in the event list');
  await until(() => page.locator('.hs-fault', { hasText: 'wheel1' }).count(), 5,
    'the header lists the active fault');
  await page.waitForTimeout(3000); // the voltages react to the bias: let the plots show it
  if (updateDocs) { // the guide's picture: the slew and the bias, then the settled attitude
    await until(async () => parseFloat(await page.locator('.hs-status__field--t .hs-status__value').innerText()) >= 30,
      40, 'the session reaches t = 30 s');
  }
  await screenshot(page, 'console-rwa.png');
}

// Sends a command from the panel and returns the answer it shows.
async function command(page, verb, argument) {
  await page.selectOption('.hs-command__verb', verb);
  await page.fill('.hs-command__argument', argument);
  await page.click('.hs-command__send');
  const answer = await until(async () => {
    const t = await page.locator('.hs-command__answer').innerText();
    return t.startsWith(`✓ ${verb}`) || t.startsWith(`✗ ${verb}`) ? t : false;
  }, 10, `an answer to ${verb} ${argument}`);
  check(answer.startsWith('✓'), `${verb} ${argument} is accepted: ${answer}`);
}

// A new target from the panel: the platform the table view draws moves towards it.
async function safe(page) {
  const pose = async () => {
    const m = /x (-?\d+\.\d+) m\s+y (-?\d+\.\d+) m/.exec(await page.locator('.hs-table__readout').innerText());
    return m && [Number(m[1]), Number(m[2])];
  };
  const a = await until(pose, 20, 'the table view shows a pose');
  await command(page, 'target', '0.3 0.2');
  const b = await until(async () => {
    const p = await pose();
    return p && Math.hypot(p[0] - a[0], p[1] - a[1]) > 0.05 && p;
  }, 40, 'the platform moves 5 cm towards the new target');
  check(Math.hypot(0.3 - b[0], 0.2 - b[1]) < Math.hypot(0.3 - a[0], 0.2 - a[1]),
    `the platform moved from (${a}) to (${b}) m, towards (0.3, 0.2)`);
  check(await page.locator('.hs-table canvas').count() === 1, 'the table view has its canvas');
  await until(() => page.locator('.hs-table__camera img').evaluate((img) => img.naturalWidth > 0), 10,
    'the camera view shows the daemon\'s tracked frame');
  await page.waitForTimeout(4000); // a trail to see
  await screenshot(page, 'console-safe.png');
}

async function stopFromThePage(page, runDir) {
  await page.click('.hs-command__stop');
  await page.click('.hs-command__stop'); // the confirmation
  const answer = await until(async () => {
    const t = await page.locator('.hs-command__answer').innerText();
    return t.startsWith('✓ stop') || t.startsWith('✗ stop') ? t : false;
  }, 10, 'an answer to stop');
  check(answer.startsWith('✓'), `stop is accepted: ${answer}`);
  const [code] = daemon.exitCode !== null ? [daemon.exitCode] : await Promise.race([
    once(daemon, 'exit'),
    new Promise((_, reject) => setTimeout(() => reject(new Error('FAILED: no end 30 s after stop')), 30000)),
  ]);
  check(code === 0, `the session ends with exit code 0 (${code})`);
  const summary = JSON.parse(fs.readFileSync(path.join(runDir, 'summary.json'), 'utf8'));
  check(summary.safe_stop?.reason === 'operator', `safe_stop.reason is operator (${summary.safe_stop?.reason})`);
  check(summary.safe_stop?.acknowledged === true, `safe_stop.acknowledged is true (${summary.safe_stop?.acknowledged})`);
}

async function main() {
  fs.mkdirSync(out, { recursive: true });
  const runDir = path.join(out, `${kind}-run`);
  const url = await startSession(runDir);
  log('console at', url);
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--enable-unsafe-swiftshader'], // WebGL in software for the 3-D view
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    await page.locator('.c-fl-frame').first().waitFor({ timeout: 30000 });
    log('the console layout is open');
    await (kind === 'rwa' ? rwa(page) : safe(page));
    check(errors.length === 0, `no error in the page${errors.length ? `: ${errors.join('; ')}` : ''}`);
    await stopFromThePage(page, runDir);
  } finally {
    await browser.close();
  }
}

main().then(
  () => { log('passed'); process.exit(0); },
  (e) => { console.error(e.message); process.exit(1); },
);
