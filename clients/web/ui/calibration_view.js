// The calibrations the server has run (GET /v1/robot's `calibration`: the latest stereo, colour
// and canvas record), as their quality figures: stereo RMS reprojection and epipolar error with the
// board-coverage grid of each camera (cells no board view reached are the ones calibration
// extrapolates into), colour ΔE2000 before/after against the chart, the canvas marker residual.
//
// Record shape: {"id", "kind", "created", "summary": {...}, "file_url"}; see calibration_routes.hpp.
// A missing or non-numeric figure shows "—"; nothing in a record can throw.

import { h, replace } from './dom.js';
import { problemBox } from './widgets.js';

const finite = (v) => typeof v === 'number' && Number.isFinite(v);
const fixed = (v, digits) => (finite(v) ? v.toFixed(digits) : '—');

function coverageGrid(coverage, side) {
  const grid = Array.isArray(coverage?.grid) && coverage.grid.length === 2 ? coverage.grid : [3, 3];
  const [cols, rows] = grid.map((n) => (Number.isInteger(n) && n > 0 && n <= 10 ? n : 3));
  const views = Array.isArray(coverage?.views_per_cell) ? coverage.views_per_cell : [];
  const cells = [];
  for (let i = 0; i < cols * rows; i += 1) {
    const n = Number.isInteger(views[i]) ? views[i] : 0;
    cells.push(h('div', { class: `cov-cell ${n > 0 ? 'cov-seen' : 'cov-missing'}`, title: `${n} board view(s)` }, String(n)));
  }
  return h('figure', { class: 'coverage', dataset: { role: `coverage-${side}` } },
    h('div', { class: 'cov-grid', style: `grid-template-columns: repeat(${cols}, 1fr)` }, cells),
    h('figcaption', { class: 'muted small' }, `${side} · ${Math.round(100 * (finite(coverage?.covered_fraction) ? coverage.covered_fraction : 0))} % covered`));
}

function card(kind, record, body) {
  return h('section', { class: 'panel calibration-card', dataset: { role: `calibration-${kind}` } },
    h('h2', {}, { stereo: 'Stereo', colour: 'Colour', canvas: 'Canvas' }[kind]),
    record
      ? [h('p', { class: 'muted small' }, `#${record.id} · ${typeof record.created === 'string' ? record.created : ''} · `,
        typeof record.file_url === 'string' ? h('a', { href: record.file_url }, 'file') : null), body(record.summary ?? {})]
      : h('p', { class: 'muted', dataset: { role: 'none' } }, 'none yet'));
}

function figure(label, value, role) {
  return [h('dt', {}, label), h('dd', { class: 'mono', dataset: { role } }, value)];
}

const stereoBody = (s) => [
  h('dl', { class: 'figures' },
    figure('RMS reprojection', `${fixed(s.rms_reprojection_px, 3)} px`, 'stereo-rms'),
    figure('epipolar error', `${fixed(s.epipolar_error_px, 3)} px`, 'stereo-epipolar'),
    figure('pairs used', String(Number.isInteger(s.pairs_used) ? s.pairs_used : '—'), 'stereo-pairs'),
    figure('image', Array.isArray(s.image_size) ? s.image_size.join(' × ') : '—', 'stereo-size')),
  h('div', { class: 'coverage-pair' }, coverageGrid(s.left_coverage, 'left'), coverageGrid(s.right_coverage, 'right')),
];

const colourBody = (s) => {
  const de = s.delta_e2000 ?? {};
  return h('dl', { class: 'figures' },
    figure('ΔE2000 before', `mean ${fixed(de.before?.mean, 2)} · max ${fixed(de.before?.max, 2)}`, 'colour-before'),
    figure('ΔE2000 after', `mean ${fixed(de.after?.mean, 2)} · max ${fixed(de.after?.max, 2)}`, 'colour-after'),
    figure('model', `gamma ${fixed(s.gamma, 2)}${s.affine === false ? ', linear' : ', affine'}`, 'colour-model'));
};

const canvasBody = (s) => h('dl', { class: 'figures' },
  figure('marker residual', `${fixed(s.marker_reprojection_rms_px, 3)} px`, 'canvas-residual'),
  figure('pose', s.pose ? `t ${Array.isArray(s.pose.t_camera_canvas_mm) ? s.pose.t_camera_canvas_mm.map((v) => fixed(v, 0)).join(', ') : '—'} mm` : 'no camera intrinsics given', 'canvas-pose'));

export function mountCalibration(root, { api, easel }) {
  const body = h('div', { class: 'calibration-grid', 'aria-live': 'polite' });
  replace(root,
    h('div', { class: 'view-head' }, h('h1', {}, 'Calibration')),
    h('p', { class: 'muted small' }, 'The latest calibration of each kind the server has run (POST /v1/calibrations/…; `easel calibrate colour` for a local one).'),
    body);
  easel.calibration = { loaded: false, latest: null };
  let stopped = false;
  (async () => {
    try {
      const robot = await api.json('/v1/robot');
      if (stopped) return;
      const latest = robot && typeof robot.calibration === 'object' && robot.calibration ? robot.calibration : {};
      easel.calibration.latest = latest;
      replace(body,
        card('stereo', latest.stereo, stereoBody),
        card('colour', latest.colour, colourBody),
        card('canvas', latest.canvas, canvasBody));
    } catch (e) {
      if (!stopped) replace(body, problemBox(e));
    } finally {
      easel.calibration.loaded = true;
    }
  })();
  return { unmount: () => { stopped = true; } };
}
