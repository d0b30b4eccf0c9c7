// The cut editor on a real job, the way a person uses it: the bundled sample is painted once, its
// page opened, a box dragged and two scribbles drawn over view.png with the mouse (the tools
// switched with the keyboard); the preview reruns show a different mask, with the background
// scribble's pixels left out; clear and undo go back and forth; "Paint" paints the newest preview.
// The time from the last scribble's mouseup to its mask on the screen is printed, not asserted
// (a shared 2-core machine is too noisy for a deadline): docs/dashboard.md has the figures.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, scratchDir, screenshot, startServer, submitBundledSample, until, waitForJob } from './harness.mjs';

let server;
let browser;
let scratch;
let original; // the sample, painted once: the job every test edits

before(async () => {
  scratch = scratchDir('editor');
  server = await startServer({ dataDir: scratch.dir });
  browser = await launchBrowser();
  const submitted = await submitBundledSample(server.url);
  original = await waitForJob(server.url, submitted.id);
  assert.equal(original.state, 'succeeded', JSON.stringify(original));
});

after(async () => {
  await browser?.close();
  await server?.stop();
  scratch?.remove();
});

const getJson = async (path) => (await fetch(`${server.url}${path}`)).json();

/** Client coordinates of a point in view pixels, on the editor's marks canvas. */
async function viewToClient(page) {
  const box = await page.locator('[data-role=cut-marks]').boundingBox();
  const size = await page.$eval('[data-role=cut-marks]', (c) => [c.width, c.height]);
  return ([x, y]) => [box.x + (x * box.width) / size[0], box.y + (y * box.height) / size[1]];
}

/** A drag with real mouse events through the given view points; resolves to performance.now() in the page just before the mouseup. */
async function drag(page, toClient, points) {
  const [first, ...rest] = points.map(toClient);
  await page.mouse.move(...first);
  await page.mouse.down();
  for (const p of rest) await page.mouse.move(...p, { steps: 6 });
  await page.mouse.up();
}

/** The newest change's mask, once it is on the screen. */
function newestMask(page) {
  return until(page, () => {
    const e = window.__easel.job.editor;
    return !e.pending && e.mask && e.mask.generation === e.generation && e.mask.shownAt !== null && e;
  }, null, { timeout: 30000 });
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** The original job's page with the editor ready. A superseded preview is cancelled; one that finished meanwhile answers 409, which Chromium logs. */
async function openEditor() {
  const opened = await openPage(browser, `${server.url}/#/jobs/${original.id}`, { allow: [/status of 409 \(Conflict\)/] });
  const editor = await until(opened.page, () => window.__easel.job?.editor?.ready && window.__easel.job.editor.mask?.shownAt && window.__easel.job.editor, null, { timeout: 30000 });
  await opened.page.locator('[data-role=cut-editor]').scrollIntoViewIfNeeded();
  return { ...opened, editor, toClient: await viewToClient(opened.page) };
}

/** A finished job's events as the server replays them (?since=0), read by the page for a while. */
function serverEvents(page, id) {
  return page.evaluate(async (jobId) => {
    const events = [];
    const url = new URL(`/v1/jobs/${jobId}/events?since=0`, location.href);
    url.protocol = 'ws:';
    const socket = new WebSocket(url);
    socket.onmessage = (m) => typeof m.data === 'string' && events.push(JSON.parse(m.data));
    await new Promise((resolve) => setTimeout(resolve, 600));
    socket.close();
    return events.map(({ type, stage, status, state, time }) => ({ type, stage, status, state, time }));
  }, id);
}

/** The overlay's RGBA at a view pixel: transparent inside the mask, darkened outside. */
function overlayAt(page, [x, y]) {
  return page.$eval('[data-role=cut-mask]', (c, [px, py]) => [...c.getContext('2d').getImageData(px, py, 1, 1).data], [x, y]);
}

test('box and scribbles over the view change the mask; Paint paints the newest preview', async (t) => {
  const { page, context, errors, editor: opened, toClient } = await openEditor();
  try {
    assert.equal(opened.mask.job, original.id, 'the editor starts with the job\'s own mask');
    const before = opened.mask.pixels;
    assert.ok(before > 10000, `the sample's mask keeps the vase (${before} px)`);
    assert.match(await page.textContent('[data-role=cut-keys]'), /Ctrl\+Z.*undo.*Del.*clear/, 'the keys are shown');

    // The vase spans x 218–405, y 92–390 of the 640×480 view; its white rim is y ≈ 95–115.
    const rim = [312, 104];
    const body = [310, 260];
    assert.deepEqual((await overlayAt(page, rim))[3], 0, 'the rim is in the job\'s own mask');

    // A box around the vase (the box tool is the default), then the tools by keyboard, no waiting
    // between the marks: their previews overlap and only the newest may be shown.
    await drag(page, toClient, [[200, 78], [310, 250], [425, 405]]);
    await page.keyboard.press('x');
    assert.equal(await page.evaluate(() => window.__easel.job.editor.tool), 'fg');
    await drag(page, toClient, [[310, 180], [305, 260], [312, 340]]);
    await page.keyboard.press('x');
    assert.equal(await page.evaluate(() => window.__easel.job.editor.tool), 'bg');
    await drag(page, toClient, [[268, 104], [312, 103], [356, 104]]);
    const startedAt = Date.now();
    const shown = await newestMask(page);
    const observed = Date.now() - startedAt;
    assert.deepEqual(shown.marks, { box: shown.marks.box, fg: 1, bg: 1, ops: 3 }, JSON.stringify(shown.marks));
    assert.match(shown.marks.box, /^20\d,7\d,2\d\d,3\d\d$/);
    assert.notEqual(shown.mask.job, original.id, 'the mask is a preview job\'s');
    assert.equal(shown.mask.job, shown.latest.id, 'the mask shown is the newest preview\'s');
    assert.notEqual(shown.mask.pixels, before, `the mask changed (${before} → ${shown.mask.pixels} px)`);
    assert.ok((await overlayAt(page, rim))[3] > 0, 'the background scribble\'s pixels are left out');
    assert.equal((await overlayAt(page, body))[3], 0, 'the foreground scribble\'s pixels are kept');
    const generations = shown.masksShown.map((m) => m.generation);
    assert.deepEqual(generations, [...generations].sort((a, b) => a - b), `masks were shown newest-last only: ${generations}`);
    const strokes = await until(page, () => {
      const e = window.__easel.job.editor;
      return e.strokes?.generation === e.generation && e.strokes.ms !== null && e.strokes;
    }, null, { timeout: 30000 });
    assert.equal(strokes.job, shown.latest.id, 'the strokes shown are the newest preview\'s');

    // The round trip, from the page's own clocks (mouseup handler → the frame after the mask was drawn).
    const preview = await getJson(`/v1/jobs/${shown.latest.id}`);
    assert.equal(preview.parent, original.id, 'a preview reruns the job the editor is on');
    const manifest = await getJson(`/v1/jobs/${shown.latest.id}/artifacts/manifest.json`);
    const stageMs = manifest.stages.filter((s) => !s.reused_from && typeof s.ms === 'number').map((s) => `${s.name} ${Math.round(s.ms)}`).join(', ');
    console.log(`editor preview round trip: ${shown.mask.ms} ms to the mask, ${strokes.ms} ms to the strokes (test's own poll: ${observed} ms after the mouseup); ` +
      `${shown.previews} previews sent, ${shown.cancelled} superseded; in the page (ms): ${Object.entries(shown.mask.steps).map(([k, v]) => `${k} ${v}`).join(', ')}; ` +
      `preview job stages (ms): ${stageMs}`);
    t.diagnostic(`editor preview round trip: ${shown.mask.ms} ms`);
    // The same round trip on the server's clock (its events' times, same machine): when the job
    // was queued, its first stage started, its mask's stage ended, against the page's mouseup.
    const events = await serverEvents(page, shown.latest.id);
    const changedEpoch = await page.evaluate((e) => performance.timeOrigin + e.changedAt, shown);
    const since = (find) => {
      const e = events.find(find);
      return e ? `${Math.round(Date.parse(e.time) - changedEpoch)}` : '?';
    };
    console.log(`editor preview on the server's clock (ms after the mouseup): queued ${since((e) => e.type === 'job' && e.state === 'queued')}, ` +
      `first stage started ${since((e) => e.type === 'stage' && e.status === 'running')}, mask written ${since((e) => e.type === 'stage' && e.stage === 'segment' && e.status === 'succeeded')}, ` +
      `strokes written ${since((e) => e.type === 'stage' && e.stage === 'plan' && e.status === 'succeeded')}; mask on the screen ${shown.mask.ms}`);
    await screenshot(page, 'editor.png');

    // Clear (Del) goes back to the job's own cut; undo (Ctrl+Z) brings the marks back.
    await page.keyboard.press('Delete');
    const cleared = await newestMask(page);
    assert.equal(cleared.mask.job, original.id);
    assert.equal(cleared.mask.pixels, before);
    assert.deepEqual(cleared.marks, { box: null, fg: 0, bg: 0, ops: 4 });
    await page.keyboard.press('Control+z');
    const restored = await newestMask(page);
    assert.deepEqual(restored.marks, shown.marks, 'undo restores what clear removed');
    assert.notEqual(restored.mask.job, original.id);
    assert.ok((await overlayAt(page, rim))[3] > 0, 'the rim is left out again');

    // Paint: the newest preview again, painting this time; the page follows the new job.
    await page.click('[data-action=cut-paint]');
    const painting = await until(page, (id) => window.__easel.job?.id !== id && window.__easel.job?.id, original.id, { timeout: 15000 });
    assert.equal(await page.evaluate(() => location.hash), `#/jobs/${painting}`, 'the page opened the painting job');
    const finished = await until(page, () => ['succeeded', 'failed', 'cancelled', 'interrupted'].includes(window.__easel.job.state) && window.__easel.job.state, null, { timeout: 90000 });
    assert.equal(finished, 'succeeded');
    const painted = await getJson(`/v1/jobs/${painting}`);
    assert.equal(painted.state, 'succeeded');
    assert.equal(painted.parent, restored.latest.id, 'Paint reruns the newest preview');
    assert.ok(!painted.nothing_painted, `the job painted: ${painted.nothing_painted}`);
    assert.ok(painted.artifacts.includes('canvas.png'), JSON.stringify(painted.artifacts));
    const paintManifest = await getJson(`/v1/jobs/${painting}/artifacts/manifest.json`);
    const redone = paintManifest.stages.filter((s) => !s.reused_from).map((s) => s.name);
    assert.deepEqual(redone, ['paint'], `only the paint stage ran again: ${redone}`);
    await until(page, () => window.__easel.job.canvasSource === 'canvas.png', null, { timeout: 15000 });
    await screenshot(page, 'editor-painted.png', { fullPage: true });
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
  }
});

// The network decides which answer comes first: here the page is made to hear of an older preview
// late — its mask.png held back, then its POST's 202 held back — while a newer one is shown.
test('a preview heard of late never replaces a newer one', async () => {
  const { page, context, errors, toClient } = await openEditor();
  try {
    const editor = () => page.evaluate(() => window.__easel.job.editor);
    const jobOf = (url) => new URL(url).pathname.split('/')[3];

    // 1. The first preview's mask.png arrives 1.5 s late.
    let heldMask = null;
    await page.route((url) => url.pathname.endsWith('/artifacts/mask.png') && !url.pathname.includes(original.id), async (route) => {
      if (heldMask === null) {
        heldMask = jobOf(route.request().url());
        await sleep(1500);
      }
      await route.continue();
    });
    await drag(page, toClient, [[200, 78], [425, 405]]);
    while (heldMask === null) await sleep(20);
    await drag(page, toClient, [[190, 70], [430, 410]]);
    const newer = await newestMask(page);
    assert.notEqual(newer.mask.job, heldMask);
    await sleep(2000);
    const afterMask = await editor();
    assert.equal(afterMask.mask.job, newer.mask.job, 'the late mask did not replace the newer one');
    assert.ok(!afterMask.masksShown.some((m) => m.job === heldMask), `the late mask was never shown: ${JSON.stringify(afterMask.masksShown)}`);
    await page.unrouteAll({ behavior: 'wait' });

    // 2. The next preview's 202 arrives 1.5 s late (the server has the job at once).
    let heldJob = null;
    await page.route((url) => url.pathname.endsWith(':rerun'), async (route) => {
      if (heldJob !== null) return route.continue();
      heldJob = 'pending';
      const response = await route.fetch();
      heldJob = (await response.json()).id;
      await sleep(1500);
      await route.fulfill({ response });
    });
    await page.keyboard.press('x');
    await drag(page, toClient, [[310, 180], [312, 340]]);
    while (heldJob === null || heldJob === 'pending') await sleep(20);
    await page.keyboard.press('x');
    await drag(page, toClient, [[268, 104], [356, 104]]);
    const newest = await newestMask(page);
    assert.notEqual(newest.mask.job, heldJob);
    await sleep(2000);
    const afterPost = await editor();
    assert.equal(afterPost.mask.job, newest.mask.job, 'the late preview did not replace the newer one');
    assert.ok(!afterPost.masksShown.some((m) => m.job === heldJob), 'the late preview was never shown');
    assert.equal(afterPost.latest.id, newest.mask.job, 'the newest preview is the one Paint would paint');
    const generations = afterPost.masksShown.map((m) => m.generation);
    assert.deepEqual(generations, [...generations].sort((a, b) => a - b), `masks were shown in generation order: ${generations}`);
    // Heard of after a newer one, it was cancelled (or had already finished: 409).
    const late = await waitForJob(server.url, heldJob);
    assert.ok(['cancelled', 'succeeded'].includes(late.state), late.state);
    await page.unrouteAll({ behavior: 'wait' });
    assert.deepEqual(errors, [], 'no console errors or page errors');
  } finally {
    await context.close();
  }
});
