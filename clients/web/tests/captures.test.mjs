// The captures panel against a real `easel serve --stereo-camera dir:L+dir:R` (folders of the
// sample scene's pictures standing in for the two cameras): capture the empty scene and the scene,
// see the pairs, submit a job from them; a capture after the folders ran out shows the server's
// reason.

import assert from 'node:assert/strict';
import { copyFileSync, mkdirSync } from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, sampleFiles, scratchDir, screenshot, startServer, until } from './harness.mjs';

let server;
let browser;
let scratch;

before(async () => {
  scratch = scratchDir('captures');
  const left = path.join(scratch.dir, 'cam', 'left');
  const right = path.join(scratch.dir, 'cam', 'right');
  mkdirSync(left, { recursive: true });
  mkdirSync(right, { recursive: true });
  // In name order: the empty scene first, then the scene with the vase.
  copyFileSync(sampleFiles.background_left, path.join(left, '0.jpg'));
  copyFileSync(sampleFiles.background_right, path.join(right, '0.jpg'));
  copyFileSync(sampleFiles.left, path.join(left, '1.jpg'));
  copyFileSync(sampleFiles.right, path.join(right, '1.jpg'));
  server = await startServer({ dataDir: path.join(scratch.dir, 'data'), args: ['--stereo-camera', `dir:${left}+dir:${right}`] });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
  scratch?.remove();
});

const allow = [/Failed to load resource: the server responded with a status of 503/];

test('capture the empty scene and the scene, see them, submit a job from them', async () => {
  const { page, context, errors } = await openPage(browser, `${server.url}/#/new`, { allow });
  try {
    await page.click('[data-role=capture-background]');
    await until(page, () => window.__easel.captures?.background?.id);
    await page.click('[data-role=capture-scene]');
    const scene = await until(page, () => window.__easel.captures?.scene);
    assert.equal(scene.background, false);
    // Both pairs are shown, loaded from the capture's image URLs.
    await page.waitForFunction(() => {
      const images = [...document.querySelectorAll('[data-role=capture-pair] img')];
      return images.length === 4 && images.every((i) => i.complete && i.naturalWidth > 0);
    });
    await screenshot(page, 'captures-pair.png');

    // The folders are used up: the server's reason is shown as it is.
    await page.click('[data-role=capture-scene]');
    const problem = await until(page, () => window.__easel.captures?.problem);
    assert.match(problem.detail, /dir:/);
    assert.equal(await page.textContent('[data-role=capture-status] [data-role=problem-detail]'), problem.detail);

    await page.click('[data-role=capture-submit]');
    const submit = await until(page, () => ['accepted', 'refused'].includes(window.__easel.submit?.state) && window.__easel.submit);
    assert.equal(submit.state, 'accepted', JSON.stringify(submit.problem));
    await page.waitForFunction(() => location.hash.startsWith('#/jobs/'));
    const job = await (await fetch(`${server.url}/v1/jobs/${submit.job}`)).json();
    assert.ok(['queued', 'running', 'succeeded'].includes(job.state), job.state);
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});
