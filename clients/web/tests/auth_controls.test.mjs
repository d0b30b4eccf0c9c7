// A server started with --token: the page asks for the token when the API answers 401, retries
// with it (header for HTTP, ?access_token= for the WebSocket); the sample-scene button and the
// pause/resume/cancel buttons either work or show the server's problem detail.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, scratchDir, screenshot, startServer, submitSample, until } from './harness.mjs';

const TOKEN = 'e2e-token-7f3a';
let server;
let browser;
let scratch;

before(async () => {
  scratch = scratchDir('auth');
  server = await startServer({ dataDir: scratch.dir, args: ['--token', TOKEN] });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
  scratch?.remove();
});

// Refusals the page provokes on purpose show up as failed resources on the console.
const allow = [/Failed to load resource: the server responded with a status of (401|404|405|409|422)/];

test('the token prompt appears on 401, a wrong token is asked again, the right one unlocks the API', async () => {
  const { page, context, errors } = await openPage(browser, server.url, { allow });
  try {
    await page.waitForSelector('#token-dialog[open]');
    assert.match(await page.textContent('#token-dialog [data-role=detail]'), /token/);
    await page.fill('#token-dialog input[name=token]', 'wrong');
    await page.click('#token-dialog button[value=ok]');
    await page.waitForSelector('#token-dialog[open]');
    assert.match(await page.textContent('#token-dialog [data-role=detail]'), /not valid/);
    await page.fill('#token-dialog input[name=token]', TOKEN);
    await page.click('#token-dialog button[value=ok]');
    await page.waitForSelector('.job-grid .empty, .job-grid .job-card');
    assert.equal(await page.evaluate(() => sessionStorage.getItem('easel.token')), TOKEN);

    // The sample-scene button: accepted (then the job view opens), or the server's reason shown.
    await page.click('nav a[href="#/new"]');
    await page.click('[data-role=sample]');
    const submit = await until(page, () => ['accepted', 'refused'].includes(window.__easel.submit?.state) && window.__easel.submit);
    if (submit.state === 'refused') {
      const reference = new FormData();
      reference.append('sample', 'vase');
      const r = await fetch(`${server.url}/v1/jobs`, { method: 'POST', body: reference, headers: { Authorization: `Bearer ${TOKEN}` } });
      const problem = await r.json();
      assert.equal(await page.textContent('.submit-status [data-role=problem-detail]'), problem.detail);
      await screenshot(page, 'sample-refused.png');
    } else {
      await page.waitForFunction(() => location.hash.startsWith('#/jobs/'));
    }
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

test('pause, resume and cancel on an unfinished job, through the token-protected WebSocket', async () => {
  // One worker: the first job runs, the second waits behind it, so it is still unfinished when
  // the buttons are pressed however fast this machine is.
  const ahead = await submitSample(server.url, { token: TOKEN });
  const job = await submitSample(server.url, { token: TOKEN });
  const { page, context, errors } = await openPage(browser, `${server.url}/#/jobs/${job.id}`, { allow, token: TOKEN });
  try {
    assert.equal(await page.$('#token-dialog[open]'), null, 'no prompt with a token in the tab');
    await until(page, () => window.__easel.job?.ws.state === 'open', null, { timeout: 20000 });
    assert.ok(!['succeeded', 'failed'].includes(await page.evaluate(() => window.__easel.job.state)));

    await page.click('[data-action=pause]');
    const paused = await until(page, () => (document.querySelector('.notice .problem') || window.__easel.job.state === 'paused') && { problem: window.__easel.job.problem, state: window.__easel.job.state });
    if (paused.state === 'paused') {
      await page.click('[data-action=resume]');
      await until(page, () => window.__easel.job.state !== 'paused');
    } else {
      assert.ok(paused.problem.detail, 'a refused pause shows the server\'s detail');
      assert.equal(await page.textContent('.notice [data-role=problem-detail]'), paused.problem.detail);
    }

    await page.click('[data-action=cancel]');
    const final = await until(page, () => ['cancelled', 'succeeded'].includes(window.__easel.job.state) && window.__easel.job.state, null, { timeout: 60000 });
    assert.equal(final, 'cancelled');
    assert.ok(await page.isDisabled('[data-action=cancel]'), 'a finished job cannot be cancelled again');
    await screenshot(page, 'cancelled-job-view.png');
    assert.deepEqual(errors, []);
    // The job ahead has done its part; stop it so it does not slow the next tests down.
    await fetch(`${server.url}/v1/jobs/${ahead.id}:cancel`, { method: 'POST', headers: { Authorization: `Bearer ${TOKEN}` } });
  } finally {
    await context.close();
  }
});
