// Two servers on one PostgreSQL job store, through one dashboard: the Servers view lists both with
// their arms; the New job page offers the arms and servers and a job sent to the other server runs
// there, the job page and the Servers view saying so while it paints, the dashboard's server
// following its events live and cancelling it. Skipped without PostgreSQL (easel-test-postgres, 77).

import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, scratchDir, screenshot, startServer, until, waitForJob } from './harness.mjs';

// One feedback round: the second server's simulated arm waits for a photo of its canvas
// (`canvas=posted`), so the job is still on that server when the Servers view looks.
const JOB = { paint: { rounds: 1 }, plan: { radii_mm: [6.0] }, colours: { k: 8 } };

let postgres;
let first;
let second;
let browser;
let scratch;
let skip = null;

/** easel-test-postgres: prints a fresh database's URI, keeps the server until stdin closes. */
function startPostgres() {
  const helper = process.env.EASEL_TEST_POSTGRES;
  if (!helper) return Promise.resolve({ skip: 'EASEL_TEST_POSTGRES is not set (run through ctest)' });
  const child = spawn(helper, [], { stdio: ['pipe', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    const lines = createInterface({ input: child.stdout });
    lines.once('line', (uri) => resolve({ uri: uri.trim(), child }));
    child.once('exit', (code) => (code === 77 ? resolve({ skip: 'no PostgreSQL installed (scripts/install-deps)' }) : reject(new Error(`easel-test-postgres exited with ${code}`))));
  });
}

before(async () => {
  postgres = await startPostgres();
  if (postgres.skip) {
    skip = postgres.skip;
    return;
  }
  scratch = scratchDir('fleet');
  const shared = ['--store', postgres.uri, '--jobs-dir', path.join(scratch.dir, 'jobs')];
  first = await startServer({ dataDir: path.join(scratch.dir, 'first'), args: [...shared, '--node', 'first'] });
  second = await startServer({ dataDir: path.join(scratch.dir, 'second'), args: [...shared, '--node', 'second', '--arm', 'sim?canvas=posted'] });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await first?.stop();
  await second?.stop();
  postgres?.child?.stdin.end();
  scratch?.remove();
});

test('the dashboard lists the servers, sends a job to the one chosen and follows it there', async (t) => {
  if (skip) return t.skip(skip);
  const { page, errors } = await openPage(browser, `${first.url}/#/nodes`);
  const nodes = await until(page, () => window.__easel.nodes.length === 2 && window.__easel.nodes, null, { timeout: 20000 });
  assert.deepEqual(nodes.map((n) => [n.name, n.arm, n.self]), [['first', 'model', true], ['second', 'sim', false]]);
  assert.equal(await page.locator('tr[data-node=second] td').nth(1).textContent(), 'simulated arm');

  await page.goto(`${first.url}/#/new`);
  await page.waitForSelector('[data-role=where]:not([hidden])');
  const arms = await page.locator('select[name=arm] option').evaluateAll((os) => os.map((o) => o.value));
  assert.deepEqual(arms, ['', 'model', 'sim']);
  await page.selectOption('select[name=node]', 'second');
  await page.fill('textarea[name=params]', JSON.stringify(JOB));
  await page.click('[data-role=sample]');
  const id = await until(page, () => window.__easel.submit?.job, null, { timeout: 20000 });

  // The job page, served by the first server, names the second and follows its events live.
  await page.waitForSelector('[data-role=job-node]', { timeout: 30000 });
  assert.equal(await page.locator('[data-role=job-node]').textContent(), 'second');
  // The other server's events, through this server's socket, up to the canvas it asks for.
  await until(page, () => window.__easel.job?.ws.state === 'open' && window.__easel.job?.state === 'awaiting-canvas', null, { timeout: 90000 });
  assert.ok(await page.evaluate(() => window.__easel.job.lastSeq > 0));
  await screenshot(page, 'fleet-job.png', { fullPage: true });

  await page.goto(`${first.url}/#/nodes`);
  const painting = await until(page, (job) => window.__easel.nodes.find((n) => n.name === 'second')?.running.includes(job), id, { timeout: 20000 });
  assert.ok(painting);
  assert.equal(await page.locator(`tr[data-node=second] a.node-job[data-id="${id}"]`).count(), 1);
  assert.equal(await page.locator('tr[data-node=first] [data-role=node-jobs]').textContent(), 'idle');
  await screenshot(page, 'fleet-nodes.png', { fullPage: true });

  // Cancelled through the dashboard's server: the second one hears of it at its next heartbeat.
  const cancel = await fetch(`${first.url}/v1/jobs/${id}:cancel`, { method: 'POST' });
  assert.ok([200, 202].includes(cancel.status), `cancel: ${cancel.status}`);
  const ended = await waitForJob(first.url, id, { timeout: 60000 });
  assert.equal(ended.state, 'cancelled');
  assert.equal(ended.node, 'second');
  assert.deepEqual(errors, []);
});
