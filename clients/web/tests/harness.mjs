// What every browser test needs: a real `easel serve` on a scratch data dir, headless Debian
// Chromium through playwright-core, console/page error collection, and a place for screenshots.
//
// Environment (set by CMake, see clients/web/CMakeLists.txt):
//   EASEL_BIN             the easel binary (for the tests that start their own servers)
//   EASEL_URL             an already running server with the simulated arm (`easel serve --arm
//                         sim`), for the tests that can use one (scripts/e2e, the compose runner)
//   EASEL_E2E_ARTIFACTS   folder for screenshots (created)
//   EASEL_CHROMIUM        the browser (default /usr/bin/chromium)
//   EASEL_PROTOCOL_TRAFFIC a file (JSON lines) where every page records the API responses and
//                         WebSocket frames it receives, for protocol/tests/check_traffic.py
//                         (run-e2e.sh sets it and runs the checker after the test)

import { spawn } from 'node:child_process';
import { appendFileSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const webDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
export const repoDir = path.resolve(webDir, '..', '..');
export const sampleDir = path.join(repoDir, 'assets', 'samples', 'vase');
export const artifactsDir = process.env.EASEL_E2E_ARTIFACTS || path.join(tmpdir(), 'easel-e2e-artifacts');
mkdirSync(artifactsDir, { recursive: true });

const easelBin = process.env.EASEL_BIN;

/** A port that was free a moment ago (for restarting a server on the same one). */
export function freePort() {
  return new Promise((resolve, reject) => {
    const s = createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

export function scratchDir(prefix) {
  const dir = mkdtempSync(path.join(tmpdir(), `easel-e2e-${prefix}-`));
  return { dir, remove: () => rmSync(dir, { recursive: true, force: true }) };
}

/**
 * Starts `easel serve` and resolves once it prints where it listens.
 * @returns {Promise<{url: string, port: number, process: import('node:child_process').ChildProcess, log: string[], stop: (signal?: string) => Promise<void>}>}
 */
export function startServer({ dataDir, port = 0, args = [] }) {
  if (!easelBin) throw new Error('EASEL_BIN is not set: run these tests through ctest (label e2e)');
  const child = spawn(easelBin, ['serve', '--port', String(port), '--data-dir', dataDir, '--web-dir', webDir, ...args], {
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  const log = [];
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`easel serve did not start:\n${log.join('')}`)), 20000);
    child.on('exit', (code, signal) => {
      clearTimeout(timer);
      reject(new Error(`easel serve exited (${code ?? signal}):\n${log.join('')}`));
    });
    let started = false;
    const onData = (chunk) => {
      log.push(chunk.toString());
      // Once: the server's later lines (a job's node, "stopping") must not find the first line
      // again and drop the listener stop() waits on.
      const m = started ? null : log.join('').match(/serving on (http:\/\/[^/\s]+:(\d+))\//);
      if (m) {
        started = true;
        clearTimeout(timer);
        child.removeAllListeners('exit');
        const stop = (signal = 'SIGTERM') => new Promise((done) => {
          if (child.exitCode !== null || child.signalCode !== null) return done();
          child.once('exit', () => done());
          child.kill(signal);
        });
        resolve({ url: m[1], port: Number(m[2]), process: child, log, stop });
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', onData);
  });
}

export async function launchBrowser() {
  return chromium.launch({
    executablePath: process.env.EASEL_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-dev-shm-usage', '--enable-unsafe-swiftshader'],
  });
}

/**
 * A page whose console errors and uncaught exceptions are collected. `allow` lists patterns of
 * console errors a test expects (e.g. refused requests it makes on purpose); `token` is put in
 * the tab's sessionStorage before the page starts, as if typed into the prompt earlier;
 * `beforeGoto(page, context)` runs before the page loads (e.g. to route its WebSockets).
 */
export async function openPage(browser, url, { allow = [], token = null, beforeGoto = null } = {}) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, deviceScaleFactor: 1 });
  if (token) await context.addInitScript((t) => sessionStorage.setItem('easel.token', t), token);
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    const text = m.text();
    if (!allow.some((re) => re.test(text))) errors.push(`console: ${text}`);
  });
  recordTraffic(page);
  if (beforeGoto) await beforeGoto(page, context);
  await page.goto(url);
  await page.waitForFunction(() => window.__ready !== undefined, null, { timeout: 15000 });
  return { page, context, errors };
}

const trafficFile = process.env.EASEL_PROTOCOL_TRAFFIC;
const pngSignature = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
let sockets = 0;

function record(entry) {
  appendFileSync(trafficFile, `${JSON.stringify(entry)}\n`);
}

/** The page's API traffic in check_traffic.py's records: what the dashboard really received. */
function recordTraffic(page) {
  if (!trafficFile) return;
  page.on('response', async (response) => {
    const url = new URL(response.url());
    if (!/^https?:$/.test(url.protocol) || !(url.pathname.startsWith('/v1/') || url.pathname === '/healthz')) return;
    const contentType = response.headers()['content-type'] || '';
    const entry = { kind: 'http', method: response.request().method(), target: url.pathname + url.search, status: response.status(), content_type: contentType };
    if (/json|text|yaml/.test(contentType)) {
      // Chromium hands no body for some responses (a page that navigated on, an artifact opened in
      // a tab of its own): then the record says so, and the rest of it is still checked.
      const body = await response.text().catch(() => '');
      if (body !== '' || response.headers()['content-length'] === '0') entry.body = body;
      else entry.body_unavailable = true;
    }
    record(entry);
  });
  page.on('websocket', (socket) => {
    const url = new URL(socket.url());
    const target = url.pathname + url.search;
    const stream = `${process.pid}-${(sockets += 1)}`;
    socket.on('framereceived', ({ payload }) => {
      if (typeof payload === 'string') record({ kind: 'ws', target, stream, text: payload });
      else record({ kind: 'ws', target, stream, binary_bytes: payload.length, png: payload.subarray(0, 8).equals(pngSignature) });
    });
  });
}

export async function screenshot(page, name, options = {}) {
  const file = path.join(artifactsDir, name);
  await page.screenshot({ path: file, ...options });
  return file;
}

/** Polls `fn` in the page until it returns a truthy value; resolves to it. */
export async function until(page, fn, arg, { timeout = 60000, polling = 50 } = {}) {
  const handle = await page.waitForFunction(fn, arg, { timeout, polling });
  return handle.jsonValue();
}

/** The sample scene's files, as the form's inputs take them. */
export const sampleFiles = {
  left: path.join(sampleDir, 'left.jpg'),
  right: path.join(sampleDir, 'right.jpg'),
  background_left: path.join(sampleDir, 'background_left.jpg'),
  background_right: path.join(sampleDir, 'background_right.jpg'),
  calibration: path.join(sampleDir, 'stereo.yml'),
};

/** POST /v1/jobs with the sample's files from Node (for tests whose subject is not the form). */
export async function submitSample(url, { token, fields = sampleFiles, params = null } = {}) {
  const { readFile } = await import('node:fs/promises');
  const form = new FormData();
  for (const [name, file] of Object.entries(fields)) {
    form.append(name, new Blob([await readFile(file)], { type: file.endsWith('.jpg') ? 'image/jpeg' : 'application/yaml' }), path.basename(file));
  }
  if (params) form.append('params', new Blob([JSON.stringify(params)], { type: 'application/json' }));
  const response = await fetch(`${url}/v1/jobs`, { method: 'POST', body: form, headers: token ? { Authorization: `Bearer ${token}` } : {} });
  const body = await response.json();
  if (response.status !== 202) throw new Error(`submit: ${response.status} ${JSON.stringify(body)}`);
  return body;
}

/**
 * The server a test paints on: EASEL_URL when it is set (a server someone else runs, with
 * `--arm sim`), else a new `easel serve` with `args` on a scratch data dir. `stop` ends only what
 * this function started.
 */
export async function serverFor(prefix, args = []) {
  if (process.env.EASEL_URL) {
    const url = process.env.EASEL_URL.replace(/\/+$/, '');
    const health = await fetch(`${url}/healthz`).catch((e) => { throw new Error(`EASEL_URL ${url}: ${e.message}`); });
    if (!health.ok) throw new Error(`EASEL_URL ${url}/healthz answered ${health.status}`);
    return { url, external: true, stop: async () => {} };
  }
  const scratch = scratchDir(prefix);
  const server = await startServer({ dataDir: scratch.dir, args });
  return { ...server, external: false, stop: async () => { await server.stop(); scratch.remove(); } };
}

/** POST /v1/jobs with the bundled sample (multipart `sample`) and stage parameters. */
export async function submitBundledSample(url, { sample = 'vase', params = null, token } = {}) {
  const form = new FormData();
  form.append('sample', sample);
  if (params) form.append('params', new Blob([JSON.stringify(params)], { type: 'application/json' }));
  const response = await fetch(`${url}/v1/jobs`, { method: 'POST', body: form, headers: token ? { Authorization: `Bearer ${token}` } : {} });
  const body = await response.json();
  if (response.status !== 202) throw new Error(`submit sample: ${response.status} ${JSON.stringify(body)}`);
  return body;
}

/** Polls GET /v1/jobs/{id} until the job is finished; resolves to the job. */
export async function waitForJob(url, id, { timeout = 120000 } = {}) {
  const deadline = Date.now() + timeout;
  for (;;) {
    const job = await (await fetch(`${url}/v1/jobs/${id}`)).json();
    if (['succeeded', 'failed', 'cancelled', 'interrupted'].includes(job.state)) return job;
    if (Date.now() > deadline) throw new Error(`job ${id} still ${job.state} after ${timeout} ms`);
    await new Promise((r) => setTimeout(r, 250));
  }
}
