// A real simulated job's recording in the dashboard: `easel serve --arm sim` paints the bundled
// sample (one brush, eight colours, no feedback rounds, to keep it short), the job view follows it,
// loads its recording.glb into the 3D view, scrubs and plays it to the final frame, and the
// painted-stroke count shown there equals the strokes the arm executed (execution.json).
//
// With EASEL_URL set, the test uses that server instead of starting one (scripts/e2e, the compose
// e2e runner); it must run with the simulated arm.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, screenshot, serverFor, submitBundledSample, until } from './harness.mjs';

const SMALL_JOB = { paint: { rounds: 0 }, plan: { radii_mm: [6.0] }, colours: { k: 8 } };

let server;
let browser;

before(async () => {
  server = await serverFor('recording', ['--arm', 'sim']);
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
});

// Share of the WebGL canvas's pixels that differ from the viewer's clear colour.
function drawnShare() {
  const gl = document.querySelector('.viewer-stage canvas');
  const c = document.createElement('canvas');
  c.width = gl.width;
  c.height = gl.height;
  const ctx = c.getContext('2d');
  ctx.drawImage(gl, 0, 0);
  const d = ctx.getImageData(0, 0, c.width, c.height).data;
  let drawn = 0;
  for (let i = 0; i < d.length; i += 4) {
    if (Math.abs(d[i] - 0xf4) + Math.abs(d[i + 1] - 0xf1) + Math.abs(d[i + 2] - 0xea) > 12) ++drawn;
  }
  return drawn / (d.length / 4);
}

async function scrubTo(page, t) {
  await page.$eval('[data-role=scrub]', (el, value) => {
    el.value = String(value);
    el.dispatchEvent(new Event('input'));
  }, t);
  return page.evaluate(() => ({ ...window.__easel.viewer }));
}

test('a simulated job\'s recording plays to its final frame with every executed stroke painted', async () => {
  const job = await submitBundledSample(server.url, { params: SMALL_JOB });
  const { page, context, errors } = await openPage(browser, `${server.url}/#/jobs/${job.id}`);
  try {
    const state = await until(page, () => {
      const j = window.__easel.job;
      return j && ['succeeded', 'failed', 'cancelled', 'interrupted'].includes(j.state) && j.state;
    }, null, { timeout: 120000 });
    assert.equal(state, 'succeeded');
    const artifacts = await page.evaluate(() => window.__easel.job.artifacts);
    for (const name of ['canvas.png', 'execution.json', 'recording.glb']) assert.ok(artifacts.includes(name), `the job lists ${name}: ${artifacts}`);
    const execution = await (await fetch(`${server.url}/v1/jobs/${job.id}/artifacts/execution.json`)).json();
    const executed = execution.strokes_executed;
    assert.ok(Number.isInteger(executed) && executed > 0, `execution.json: ${JSON.stringify(execution)}`);

    const loaded = await until(page, () => (window.__easel.viewer?.loaded || window.__easel.viewer?.error) && window.__easel.viewer, null, { timeout: 60000 });
    assert.equal(loaded.error, null);
    assert.match(loaded.gl, /WebGL/);
    assert.equal(loaded.clip, 'session');
    assert.equal(loaded.total, executed, 'the recording declares the executed strokes');
    assert.equal(loaded.strokes, executed, 'one stroke node per executed stroke');
    assert.ok(loaded.duration > 0);
    assert.ok(loaded.painted < executed, `not everything is painted at the start (${loaded.painted})`);
    await until(page, () => window.__easel.viewer.frames > 3);

    // Scrubbing: a quarter in, some strokes are painted and some are not; later, more.
    const quarter = await scrubTo(page, loaded.duration / 4);
    assert.ok(quarter.painted > 0 && quarter.painted < executed, `a quarter in: ${quarter.painted} / ${executed}`);
    const late = await scrubTo(page, loaded.duration * 0.85);
    assert.ok(late.painted >= quarter.painted && late.painted < executed, `85 % in: ${late.painted} / ${executed}`);

    // Play from there at 16× to the end; the count never goes back.
    await page.selectOption('.viewer-controls select', '16');
    await page.click('.viewer [data-role=play]');
    const seen = [];
    const deadline = Date.now() + 60000;
    let v;
    for (;;) {
      v = await page.evaluate(() => ({ ...window.__easel.viewer }));
      seen.push(v.painted);
      if (!v.playing && v.time === v.duration) break;
      assert.ok(Date.now() < deadline, `playing did not reach the end: ${JSON.stringify(v)}`);
      await page.waitForTimeout(100);
    }
    for (let i = 1; i < seen.length; ++i) assert.ok(seen[i] >= seen[i - 1], `the count went back: ${seen.join(' ')}`);
    assert.equal(v.painted, executed, 'at the final frame the painted count equals the executed strokes');
    assert.equal(await page.textContent('[data-role=stroke-counter]'), `strokes painted: ${executed} / ${executed}`);
    await page.waitForTimeout(200);
    const drawn = await page.evaluate(drawnShare);
    assert.ok(drawn > 0.05, `the 3D view shows the scene (${drawn} of its pixels drawn)`);

    await page.locator('.viewer-panel').scrollIntoViewIfNeeded();
    await screenshot(page, 'sim-3d-view.png');
    await page.evaluate(() => window.scrollTo(0, 0));
    await screenshot(page, 'sim-job-view.png', { fullPage: true });
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
  }
});
