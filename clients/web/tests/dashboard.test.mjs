// The sample scene through the dashboard, the way a person would: upload the pictures and the
// calibration in the form, watch the stages advance and the canvas change, open every artifact,
// and leave screenshots of the job view (and of the 3D view when the job recorded one).

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, sampleFiles, scratchDir, screenshot, startServer, submitSample, until, waitForJob } from './harness.mjs';

let server;
let browser;
let scratch;

before(async () => {
  scratch = scratchDir('dashboard');
  server = await startServer({ dataDir: scratch.dir });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
  scratch?.remove();
});

test('the server serves the dashboard, its modules and nothing outside them', async () => {
  const index = await fetch(`${server.url}/`);
  assert.equal(index.status, 200);
  assert.match(index.headers.get('content-type'), /^text\/html/);
  assert.match(await index.text(), /importmap/);
  const etag = index.headers.get('etag');
  assert.ok(etag);
  assert.equal((await fetch(`${server.url}/`, { headers: { 'If-None-Match': etag } })).status, 304);
  const three = await fetch(`${server.url}/vendor/three/build/three.module.js`);
  assert.equal(three.status, 200);
  assert.match(three.headers.get('content-type'), /^text\/javascript/);
  for (const p of ['/vendor/three/package.json', '/vendor/playwright-core/index.js', '/ui/%2e%2e/package.json', '/ui/../package.json', '/ui/.hidden']) {
    const r = await fetch(`${server.url}${p}`);
    assert.ok(r.status === 400 || r.status === 404, `${p} → ${r.status}`);
    assert.equal(r.headers.get('content-type'), 'application/problem+json', p);
  }
});

test('submit the sample through the form, follow it live, open every artifact', async (t) => {
  const { page, context, errors } = await openPage(browser, server.url);
  try {
    await page.click('nav a[href="#/new"]');
    await page.waitForSelector('textarea.params');
    const defaults = await page.$eval('textarea.params', (t) => JSON.parse(t.value));
    assert.ok(Object.keys(defaults).length > 0, 'the parameter editor starts with the stages\' defaults');
    for (const [field, file] of Object.entries(sampleFiles)) await page.setInputFiles(`#file-${field}`, file);
    await page.waitForSelector('.drop[data-field=left] img');
    await page.click('button[type=submit]');
    await page.waitForFunction(() => /^#\/jobs\/[0-9a-f]{32}$/.test(location.hash), null, { timeout: 15000 });

    // Watch the timeline: sample what the page shows until the job finishes.
    const seen = [];
    let last = null;
    const deadline = Date.now() + 90000;
    while (Date.now() < deadline) {
      last = await page.evaluate(() => {
        const j = window.__easel.job;
        return j && { state: j.state, timeline: j.timeline, snapshots: j.snapshots, prints: j.snapshotFingerprints, progress: j.progress, ws: j.ws.state, canvas: j.canvasSource };
      });
      if (last) {
        const done = last.timeline.filter((s) => s.status === 'succeeded' || s.status === 'skipped').length;
        if (seen.length === 0 || seen.at(-1) !== done) seen.push(done);
        if (['succeeded', 'failed', 'cancelled', 'interrupted'].includes(last.state)) break;
      }
      await page.waitForTimeout(150);
    }
    assert.equal(last?.state, 'succeeded', `the sample job finished: ${JSON.stringify(last)}`);
    assert.ok(seen.length >= 3, `the timeline advanced in steps the page showed (${seen.join(' → ')})`);
    for (let i = 1; i < seen.length; ++i) assert.ok(seen[i] > seen[i - 1], `the timeline never stepped back (${seen.join(' → ')})`);
    assert.ok(last.timeline.every((s) => s.status === 'succeeded' || s.status === 'skipped'), JSON.stringify(last.timeline));
    assert.ok(last.timeline.filter((s) => s.status === 'succeeded').every((s) => typeof s.ms === 'number'), 'every stage that ran shows its time');
    assert.ok(last.snapshots >= 1, 'the live canvas received snapshots over the WebSocket');
    assert.ok(new Set(last.prints).size === last.prints.length || last.prints.length === 1, 'snapshots are distinct frames');
    assert.equal(last.progress, 1);
    await page.waitForFunction(() => window.__easel.job.canvasSource && !window.__easel.job.canvasSource.startsWith('snapshot:'), null, { timeout: 10000 })
      .catch(() => {});
    const canvasPixels = await page.$eval('canvas.live-canvas', (c) => {
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let lit = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0) ++lit;
      return lit / (d.length / 4);
    });
    assert.ok(canvasPixels > 0.5, `the canvas shows a picture (${canvasPixels})`);
    // Every picture in the gallery is decoded before the screenshot.
    await until(page, () => {
      const cards = [...document.querySelectorAll('.gallery .card.kind-image')];
      return cards.length > 0 && cards.every((c) => c.querySelector('img')?.complete && c.querySelector('img').naturalWidth > 0);
    }, null, { timeout: 20000 });
    await page.evaluate(() => window.scrollTo(0, 0));
    await screenshot(page, 'job-view.png', { fullPage: true });

    // Every artifact opens in the lightbox with its content.
    const names = await page.evaluate(() => window.__easel.gallery.cards);
    assert.ok(names.length >= 5, `artifacts in the gallery: ${names}`);
    for (const name of names) {
      await page.click(`.card[data-artifact="${name}"]`);
      await page.waitForFunction((n) => window.__easel.gallery.shown === n && window.__easel.gallery.loaded, name, { timeout: 15000 });
      if (name === 'palette.json') {
        const swatches = await page.$$eval('.lightbox .swatches.large .swatch', (s) => s.length);
        assert.ok(swatches >= 2, `palette swatches: ${swatches}`);
        await screenshot(page, 'palette.png');
      }
      if (await page.$('dialog.lightbox[open]')) await page.keyboard.press('Escape');
      await page.waitForSelector('dialog.lightbox[open]', { state: 'detached', timeout: 5000 }).catch(() => {});
    }
    assert.deepEqual((await page.evaluate(() => window.__easel.gallery.opened)).sort(), [...names].sort());

    // With a recording, the 3D view plays it to the last stroke.
    const artifacts = await page.evaluate(() => window.__easel.job.artifacts);
    if (artifacts.includes('recording.glb')) {
      const v = await until(page, () => window.__easel.viewer?.loaded && window.__easel.viewer);
      await page.click('.viewer [data-role=end]');
      const end = await until(page, () => window.__easel.viewer.time === window.__easel.viewer.duration && window.__easel.viewer);
      assert.equal(end.painted, v.total, 'the painted-stroke count at the end equals the executed strokes');
      await page.locator('.viewer-panel').scrollIntoViewIfNeeded();
      await screenshot(page, 'job-3d-view.png');
    } else {
      t.diagnostic('this build writes no recording.glb; the 3D view is covered by replay.test.mjs');
    }

    // The list shows the job with its picture.
    await page.click('nav a[href="#/"]');
    await page.waitForSelector('.job-card[data-state=succeeded] .thumb img');
    await screenshot(page, 'job-list.png');
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
  }
});

// A job that succeeds without painting says so. Here the empty-scene method is asked for and no
// empty scene is given, so the background stage is skipped: the real server ends the job succeeded
// with nothing_painted, and the page shows it as a problem, with the reason.
test('a job that painted nothing says so, with the reason', async () => {
  const { left, right, calibration } = sampleFiles;
  const job = await submitSample(server.url, { fields: { left, right, calibration }, params: { background: { method: 'empty-scene' } } });
  const done = await waitForJob(server.url, job.id);
  assert.equal(done.state, 'succeeded');
  assert.match(done.nothing_painted ?? '', /^stage 'background' was skipped: /);
  const { page, context, errors } = await openPage(browser, `${server.url}/#/jobs/${job.id}`);
  try {
    await until(page, () => document.querySelector('[data-role=job-nothing-painted]'), null, { timeout: 20000 });
    const text = await page.textContent('[data-role=job-nothing-painted]');
    assert.match(text, /^Nothing was painted /);
    assert.ok(text.includes('needs an empty-scene pair'), text);
    await screenshot(page, 'nothing-painted.png');
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
  }
});
