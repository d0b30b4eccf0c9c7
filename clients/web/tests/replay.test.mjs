// The 3D view with a recording made here (tests/glb.mjs, the same convention the simulator's
// recording follows): it loads, renders non-blank pixels with WebGL, scrubs to a known count of
// painted strokes, and plays to the final frame where the count equals the executed strokes.

import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { makeRecordingGlb } from './glb.mjs';
import { launchBrowser, openPage, scratchDir, screenshot, startServer, until } from './harness.mjs';

let server;
let browser;
let scratch;

before(async () => {
  scratch = scratchDir('replay');
  server = await startServer({ dataDir: path.join(scratch.dir, 'data') });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
  scratch?.remove();
});

// Share of pixels of the WebGL canvas that are not the clear colour, and of "paint" pixels.
function pixelStats() {
  const gl = document.querySelector('.viewer-stage canvas');
  const c = document.createElement('canvas');
  c.width = gl.width;
  c.height = gl.height;
  const ctx = c.getContext('2d');
  ctx.drawImage(gl, 0, 0);
  const d = ctx.getImageData(0, 0, c.width, c.height).data;
  let drawn = 0;
  let saturated = 0;
  for (let i = 0; i < d.length; i += 4) {
    const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
    if (Math.abs(r - 0xf4) + Math.abs(g - 0xf1) + Math.abs(b - 0xea) > 12) ++drawn;
    if (Math.max(r, g, b) - Math.min(r, g, b) > 60) ++saturated;
  }
  const n = d.length / 4;
  return { drawn: drawn / n, saturated: saturated / n };
}

test('a recording loads, scrubs and plays to its last stroke', async () => {
  const recording = makeRecordingGlb();
  const file = path.join(scratch.dir, 'recording.glb');
  writeFileSync(file, recording.glb);

  const { page, context, errors } = await openPage(browser, `${server.url}/#/replay`);
  try {
    await page.setInputFiles('#replay-file', file);
    const loaded = await until(page, () => window.__easel.viewer?.loaded && window.__easel.viewer, null, { timeout: 20000 });
    assert.equal(loaded.error, null);
    assert.match(loaded.gl, /WebGL/);
    assert.equal(loaded.clip, 'session');
    assert.equal(loaded.total, recording.strokes);
    assert.equal(loaded.strokes, recording.strokes);
    assert.ok(Math.abs(loaded.duration - recording.duration) < 1e-6);
    assert.equal(loaded.painted, 0);
    assert.equal(await page.textContent('[data-role=stroke-counter]'), `strokes painted: 0 / ${recording.strokes}`);
    await until(page, () => window.__easel.viewer.frames > 3);
    const empty = await page.evaluate(pixelStats);
    assert.ok(empty.drawn > 0.05, `the scene rendered (${JSON.stringify(empty)})`);

    // Scrub between the third and fourth stroke: three are painted (STEP keys).
    const t = (recording.strokeTimes[2] + recording.strokeTimes[3]) / 2;
    await page.$eval('[data-role=scrub]', (el, value) => {
      el.value = String(value);
      el.dispatchEvent(new Event('input'));
    }, t);
    const mid = await page.evaluate(() => window.__easel.viewer);
    assert.equal(mid.painted, 3);
    assert.equal(await page.textContent('[data-role=stroke-counter]'), `strokes painted: 3 / ${recording.strokes}`);

    // Play from the start at 4× to the end.
    await page.selectOption('.viewer-controls select', '4');
    await page.$eval('[data-role=scrub]', (el) => {
      el.value = '0';
      el.dispatchEvent(new Event('input'));
    });
    await page.click('[data-role=play]');
    const end = await until(page, () => !window.__easel.viewer.playing && window.__easel.viewer.time >= window.__easel.viewer.duration && window.__easel.viewer, null, { timeout: 20000 });
    assert.equal(end.painted, recording.strokes, 'played to the final frame: every executed stroke is shown');
    assert.equal(await page.textContent('[data-role=stroke-counter]'), `strokes painted: ${recording.strokes} / ${recording.strokes}`);
    const frames = end.frames;
    await until(page, (f) => window.__easel.viewer.frames > f + 2, frames);
    const painted = await page.evaluate(pixelStats);
    assert.ok(painted.saturated > empty.saturated, `painted strokes show (${JSON.stringify({ empty, painted })})`);
    await page.locator('.viewer').scrollIntoViewIfNeeded();
    await screenshot(page, 'replay-3d-view.png');
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
  }
});

test('a file that is not a GLB is refused with a message, not a crash', async () => {
  const file = path.join(scratch.dir, 'broken.glb');
  writeFileSync(file, 'this is not a glTF binary');
  // three's loader reports the failure on the console too; that one is expected.
  const { page, context, errors } = await openPage(browser, `${server.url}/#/replay`, { allow: [/glTF|GLTF|Unexpected token|JSON/] });
  try {
    await page.setInputFiles('#replay-file', file);
    const v = await until(page, () => window.__easel.viewer?.error && window.__easel.viewer, null, { timeout: 20000 });
    assert.equal(v.loaded, false);
    assert.match(await page.textContent('.viewer-message'), /cannot show this recording/);
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});
