// The live arm panel of the job view. This server sends no `arm` events yet, so the test stands
// between the page and the real server (playwright's routeWebSocket, every real frame passed on)
// and adds `arm` frames of the documented shape, plus an unknown event type and a frame that is
// not JSON. The panel must show the newest arm state (latest wins, a stale one is dropped), joints
// in degrees, the tool position and force, a marker at the tool in its 3D view, and the real job
// must still be followed to its end through the same socket.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, scratchDir, screenshot, startServer, submitBundledSample, until } from './harness.mjs';

const SMALL_JOB = { paint: { rounds: 0 }, plan: { radii_mm: [6.0] }, colours: { k: 8 } };

let server;
let browser;
let scratch;

before(async () => {
  scratch = scratchDir('arm-live');
  server = await startServer({ dataDir: scratch.dir, args: ['--arm', 'sim'] });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
  scratch?.remove();
});

const post = (path) => fetch(`${server.url}${path}`, { method: 'POST' });

function armEvent(job, seq, k) {
  return {
    seq, job, time: new Date(Date.UTC(2026, 0, 1, 12, 0, k / 10)).toISOString(), type: 'arm', state: 'executing',
    stroke: k + 1, strokes_done: k, strokes_total: 667,
    joints: [0, -Math.PI / 2, Math.PI / 2 - k * 0.01, -Math.PI / 4, Math.PI / 6, Math.PI],
    tool_mm: [400 + k, -50 + 2 * k, 120 - k], tool_rotation: [3.1416, 0, 0.25], force_n: 0.31 + k / 100,
  };
}

test('arm events show in the live arm panel; unknown events are ignored; the job still finishes', async () => {
  const job = await submitBundledSample(server.url, { params: SMALL_JOB });
  // Held (queued → paused) or pausing at its next checkpoint: either way it waits for the test.
  const paused = await post(`/v1/jobs/${job.id}:pause`);
  assert.ok(paused.status === 200 || paused.status === 202, `pause: ${paused.status}`);

  let route = null;
  const { page, context, errors } = await openPage(browser, `${server.url}/#/jobs/${job.id}`, {
    beforeGoto: (p) => p.routeWebSocket(/\/v1\/jobs\/[0-9a-f]+\/events/, (ws) => {
      ws.connectToServer();
      route = ws;
    }),
  });
  try {
    await until(page, () => window.__easel.job?.ws.state === 'open' && !['succeeded', 'failed', 'cancelled'].includes(window.__easel.job.state), null, { timeout: 20000 });
    assert.ok(route, 'the page\'s event socket went through the test');
    const hiddenBefore = await page.evaluate(() => document.querySelector('[data-role=arm-panel]').hidden);
    assert.equal(hiddenBefore, true, 'no arm panel before the first arm event');

    // What a newer server might also send: ignored without an error.
    route.send(JSON.stringify({ type: 'telemetry', job: job.id, time: new Date().toISOString(), value: 1 }));
    route.send('not json at all');
    // Fifteen arm events at 10 Hz with seqs of their own, then a stale one.
    const base = 1000000;
    for (let k = 0; k < 15; ++k) {
      route.send(JSON.stringify(armEvent(job.id, base + k, k)));
      await new Promise((r) => setTimeout(r, 100));
    }
    route.send(JSON.stringify(armEvent(job.id, base + 3, 3)));
    const arm = await until(page, () => window.__easel.job.arm.updates >= 15 && window.__easel.job.arm.marker && window.__easel.job.arm, null, { timeout: 15000 });
    const last = armEvent(job.id, base + 14, 14);
    assert.equal(arm.updates, 15, 'the stale event was dropped');
    assert.equal(arm.seq, base + 14);
    assert.equal(arm.state, 'executing');
    assert.equal(arm.strokesDone, 14);
    assert.deepEqual(arm.toolMm, last.tool_mm);
    assert.deepEqual(arm.marker, last.tool_mm, 'the 3D marker is at the newest tool position');
    const shown = await page.evaluate(() => ({
      hidden: document.querySelector('[data-role=arm-panel]').hidden,
      state: document.querySelector('[data-role=arm-state]').textContent,
      stroke: document.querySelector('[data-role=arm-stroke]').textContent,
      tool: document.querySelector('[data-role=arm-tool]').textContent,
      force: document.querySelector('[data-role=arm-force]').textContent,
      joints: [...document.querySelectorAll('[data-role=arm-joints] td')].map((td) => td.textContent),
      heads: [...document.querySelectorAll('[data-role=arm-joints] th')].map((th) => th.textContent),
      ignored: window.__easel.job.ignored,
      lastSeq: window.__easel.job.lastSeq,
    }));
    assert.equal(shown.hidden, false);
    assert.equal(shown.state, 'executing');
    assert.equal(shown.stroke, 'stroke 15 of 667 · 14 done');
    assert.equal(shown.tool, 'x 414.0  y -22.0  z 106.0 mm');
    assert.equal(shown.force, '0.45 N');
    assert.deepEqual(shown.heads, ['J1', 'J2', 'J3', 'J4', 'J5', 'J6']);
    assert.deepEqual(shown.joints, ['0.0°', '-90.0°', '82.0°', '-45.0°', '30.0°', '180.0°']);
    assert.deepEqual(shown.ignored, ['telemetry']);
    assert.ok(shown.lastSeq === null || shown.lastSeq < base, `arm seqs do not move the stream's resume point (${shown.lastSeq})`);
    await page.locator('[data-role=arm-panel]').scrollIntoViewIfNeeded();
    await screenshot(page, 'arm-live-panel.png');
    const drawn = await page.$eval('[data-role=arm-3d] canvas', (gl) => {
      const c = document.createElement('canvas');
      c.width = gl.width;
      c.height = gl.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(gl, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      let marker = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] > 170 && d[i + 1] < 130 && d[i + 2] < 90) ++marker;
      return marker;
    });
    assert.ok(drawn > 20, `the tool marker is drawn (${drawn} marker-coloured pixels)`);

    // The real job goes on through the same socket: resumed, it is followed to its end.
    const resumed = await post(`/v1/jobs/${job.id}:resume`);
    assert.equal(resumed.status, 200);
    const end = await until(page, () => ['succeeded', 'failed', 'cancelled', 'interrupted'].includes(window.__easel.job.state) && window.__easel.job, null, { timeout: 120000 });
    assert.equal(end.state, 'succeeded');
    assert.ok(end.timeline.every((s) => s.status === 'succeeded' || s.status === 'skipped'), JSON.stringify(end.timeline));
    assert.equal(end.arm.final, true);
    assert.match(await page.textContent('[data-role=arm-time]'), /last state before the job succeeded/);
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
  }
});

// A job that ended without the arm's controller confirming the arm at rest carries an alarm
// (protocol Job.alarm, on its terminal `job` event too). The page must put it first, as an alert,
// apart from the job's error. The event is the documented shape, injected as above.
test('an arm alarm on the terminal job event is shown first, as an alert', async () => {
  const job = await submitBundledSample(server.url, { params: SMALL_JOB });
  const paused = await post(`/v1/jobs/${job.id}:pause`);
  assert.ok(paused.status === 200 || paused.status === 202, `pause: ${paused.status}`);
  let route = null;
  const { page, context, errors } = await openPage(browser, `${server.url}/#/jobs/${job.id}`, {
    beforeGoto: (p) => p.routeWebSocket(/\/v1\/jobs\/[0-9a-f]+\/events/, (ws) => {
      ws.connectToServer();
      route = ws;
    }),
  });
  try {
    await until(page, () => window.__easel.job?.ws.state === 'open', null, { timeout: 20000 });
    assert.equal(await page.locator('[data-role=job-alarm]').count(), 0, 'no alarm before');
    const alarm = "arm 'ur://10.0.0.2' the arm may still be moving: check the pendant (the controller did not confirm within 3000 ms that the program stopped) (12 of 59 strokes painted)";
    route.send(JSON.stringify({
      seq: 2000000, job: job.id, time: new Date().toISOString(), type: 'job', state: 'failed',
      error: `stage 'paint': ${alarm}`, alarm,
    }));
    await until(page, () => document.querySelector('[data-role=job-alarm]'), null, { timeout: 10000 });
    const shown = await page.evaluate(() => {
      const el = document.querySelector('[data-role=job-alarm]');
      const err = document.querySelector('[data-role=job-error]');
      return {
        text: el.textContent,
        role: el.getAttribute('role'),
        first: err ? Boolean(el.compareDocumentPosition(err) & Node.DOCUMENT_POSITION_FOLLOWING) : false,
        log: document.querySelector('.log').textContent,
        state: window.__easel.job.state,
      };
    });
    assert.equal(shown.role, 'alert');
    assert.match(shown.text, /^Check the arm /);
    assert.ok(shown.text.includes('the arm may still be moving: check the pendant'), shown.text);
    assert.ok(shown.first, 'the alarm comes before the job error');
    assert.ok(shown.log.includes('arm alarm:'), 'the event log names it');
    assert.equal(shown.state, 'failed');
    await screenshot(page, 'arm-alarm.png');
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
    await post(`/v1/jobs/${job.id}:cancel`);
  }
});
