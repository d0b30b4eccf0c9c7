// The calibration view. The page draws a ColorChecker Classic (published sRGB values) into a
// canvas, gives it a colour cast (per-channel gain and a tone curve that is not sRGB's), and posts
// it to the real server's POST /v1/calibrations/colour; the view must then show that record's
// ΔE2000 before/after from GET /v1/robot. A stereo record needs chessboard photos from two
// cameras, which the page cannot draw, so the test adds one of the server's documented shape to
// /v1/robot's answer (playwright route, the real answer passed on otherwise) to check the RMS,
// epipolar error and coverage grid, uncovered cells included.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { launchBrowser, openPage, scratchDir, screenshot, startServer, until } from './harness.mjs';

let server;
let browser;
let scratch;

before(async () => {
  scratch = scratchDir('calibration');
  server = await startServer({ dataDir: scratch.dir });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
  scratch?.remove();
});

const STEREO = {
  id: 99, kind: 'stereo', created: '2026-01-01T12:00:00Z', file_name: 'stereo.yml', file_url: '/v1/calibrations/99/file',
  summary: {
    rms_reprojection_px: 0.214, epipolar_error_px: 0.087, image_size: [640, 480], pairs_used: 12,
    left_coverage: { grid: [3, 3], views_per_cell: [3, 4, 2, 5, 12, 4, 0, 2, 1], covered_fraction: 8 / 9, missing: ['bottom-left'] },
    right_coverage: { grid: [3, 3], views_per_cell: [2, 4, 3, 4, 12, 5, 1, 2, 0], covered_fraction: 8 / 9, missing: ['bottom-right'] },
  },
};

// Runs in the page: the chart on grey, cast, as a PNG blob posted with FormData.
async function postCastChart() {
  const ref = [[115, 82, 68], [194, 150, 130], [98, 122, 157], [87, 108, 67], [133, 128, 177], [103, 189, 170],
    [214, 126, 44], [80, 91, 166], [193, 90, 99], [94, 60, 108], [157, 188, 64], [224, 163, 46],
    [56, 61, 150], [70, 148, 73], [175, 54, 60], [231, 199, 31], [187, 86, 149], [8, 133, 161],
    [243, 243, 242], [200, 200, 200], [160, 160, 160], [122, 122, 121], [85, 85, 85], [52, 52, 52]];
  const canvas = document.createElement('canvas');
  canvas.width = 1280;
  canvas.height = 960;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = 'rgb(160,155,150)';
  ctx.fillRect(0, 0, 1280, 960);
  const p = 80; const gap = 16; const x0 = 300; const y0 = 260;
  ctx.fillStyle = 'rgb(22,22,22)';
  ctx.fillRect(x0, y0, 6 * p + 5 * gap + 52, 4 * p + 3 * gap + 52);
  ref.forEach(([r, g, b], i) => {
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(x0 + 26 + (i % 6) * (p + gap), y0 + 26 + Math.floor(i / 6) * (p + gap), p, p);
  });
  const img = ctx.getImageData(0, 0, 1280, 960);
  const lin = (v) => { const s = v / 255; return s <= 0.04045 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4; };
  const gain = [1.15, 0.95, 0.65];
  for (let i = 0; i < img.data.length; i += 4) {
    for (let k = 0; k < 3; k += 1) img.data[i + k] = Math.round(255 * Math.min(1, lin(img.data[i + k]) * gain[k]) ** (1 / 2.0));
  }
  ctx.putImageData(img, 0, 0);
  const blob = await new Promise((resolve) => canvas.toBlob(resolve, 'image/png'));
  const form = new FormData();
  form.append('image', blob, 'chart.png');
  const r = await fetch('/v1/calibrations/colour', { method: 'POST', body: form });
  return { status: r.status, body: await r.json() };
}

test('the calibration view shows the latest colour and stereo calibrations', async () => {
  const { page, errors } = await openPage(browser, `${server.url}/#/`, {
    beforeGoto: (p) => p.route('**/v1/robot', async (route) => {
      const response = await route.fetch();
      const robot = await response.json();
      robot.calibration.stereo = STEREO;
      await route.fulfill({ response, json: robot });
    }),
  });
  try {
    const posted = await page.evaluate(postCastChart);
    assert.equal(posted.status, 201, JSON.stringify(posted.body));
    const de = posted.body.summary.delta_e2000;
    assert.ok(de.before.mean > 8 && de.after.mean < 3, JSON.stringify(de));

    await page.evaluate(() => { location.hash = '#/calibration'; });
    await until(page, () => window.__easel.calibration?.loaded === true, null, { timeout: 15000 });
    const shown = await page.evaluate(() => ({
      before: document.querySelector('[data-role=colour-before]')?.textContent,
      after: document.querySelector('[data-role=colour-after]')?.textContent,
      rms: document.querySelector('[data-role=stereo-rms]')?.textContent,
      epipolar: document.querySelector('[data-role=stereo-epipolar]')?.textContent,
      leftCells: [...document.querySelectorAll('[data-role=coverage-left] .cov-cell')].map((c) => [c.textContent, c.classList.contains('cov-missing')]),
      canvasNone: !!document.querySelector('[data-role=calibration-canvas] [data-role=none]'),
    }));
    assert.equal(shown.before, `mean ${de.before.mean.toFixed(2)} · max ${de.before.max.toFixed(2)}`);
    assert.equal(shown.after, `mean ${de.after.mean.toFixed(2)} · max ${de.after.max.toFixed(2)}`);
    assert.equal(shown.rms, '0.214 px');
    assert.equal(shown.epipolar, '0.087 px');
    assert.equal(shown.leftCells.length, 9);
    assert.deepEqual(shown.leftCells[6], ['0', true], 'the bottom-left cell is marked uncovered');
    assert.deepEqual(shown.leftCells[4], ['12', false]);
    assert.ok(shown.canvasNone, 'no canvas calibration yet');
    await screenshot(page, 'calibration.png', { fullPage: true });
    assert.deepEqual(errors, []);
  } finally {
    await page.close();
  }
});
