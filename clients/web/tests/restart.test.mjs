// A server killed while a job runs and started again on the same data dir: the open job view
// reconnects by itself (backoff, ?since=) and shows the job resuming — the stages finished before
// the crash are marked as done in the earlier run — or marked interrupted.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { freePort, launchBrowser, openPage, scratchDir, screenshot, startServer, submitBundledSample, until } from './harness.mjs';

// The simulated arm makes the paint stage last seconds, so the kill lands while the job runs (with
// the 2D model the whole job took ~2 s and could finish between the check and the kill, leaving
// the page with nothing to reconnect to). Small parameters keep it short: one brush, no feedback.
const serverArgs = ['--arm', 'sim'];
const params = { paint: { rounds: 0 }, plan: { radii_mm: [6.0] }, colours: { k: 8 } };

let servers = [];
let browser;
let scratch;

before(async () => {
  scratch = scratchDir('restart');
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  for (const s of servers) await s.stop('SIGKILL');
  scratch?.remove();
});

test('a job survives a server crash and the page follows it across the restart', async () => {
  const port = await freePort();
  const first = await startServer({ dataDir: scratch.dir, port, args: serverArgs });
  servers.push(first);
  const job = await submitBundledSample(first.url, { params });
  // While the server is down the browser's reconnect attempts fail: that is the point here.
  const allow = [/WebSocket connection to .* failed/, /ERR_CONNECTION_REFUSED/, /Failed to load resource/];
  const { page, context, errors } = await openPage(browser, `${first.url}/#/jobs/${job.id}`, { allow });
  try {
    // Kill it while the arm paints (a few stages are done by then).
    await until(page, () => {
      const j = window.__easel.job;
      return j && j.state === 'running' && j.ws.state === 'open' && j.timeline.filter((s) => s.status === 'succeeded').length >= 3 && j.timeline.some((s) => s.status === 'running' && s.name === 'paint');
    }, null, { timeout: 90000 });
    const before = await page.evaluate(() => window.__easel.job.timeline);
    await first.stop('SIGKILL');
    await until(page, () => window.__easel.job.ws.state === 'reconnecting', null, { timeout: 30000 });
    assert.equal(await page.textContent('#connection'), 'reconnecting…');

    const second = await startServer({ dataDir: scratch.dir, port, args: serverArgs });
    servers.push(second);
    await until(page, () => window.__easel.job.ws.state === 'open' && window.__easel.job.ws.reconnects > 0, null, { timeout: 20000 });
    const final = await until(page, () => ['succeeded', 'failed', 'cancelled', 'interrupted'].includes(window.__easel.job.state) && window.__easel.job, null, { timeout: 90000 });
    if (final.state === 'succeeded') {
      const finishedBefore = before.filter((s) => s.status === 'succeeded').map((s) => s.name);
      const resumed = final.timeline.filter((s) => s.resumed).map((s) => s.name);
      assert.ok(finishedBefore.every((n) => resumed.includes(n)), `stages done before the crash show as done in the earlier run: before ${finishedBefore}, resumed ${resumed}`);
      assert.ok(final.timeline.every((s) => s.status === 'succeeded' || s.status === 'skipped'), JSON.stringify(final.timeline));
      assert.ok(await page.$('.tl-tag'), 'the timeline marks resumed stages');
    } else {
      assert.equal(final.state, 'interrupted', `after the restart: ${JSON.stringify(final)}`);
    }
    await screenshot(page, 'restart-job-view.png', { fullPage: true });
    assert.deepEqual(errors, [], 'no console errors besides the refused reconnects');
  } finally {
    await context.close();
  }
});
