// The submit form: the stereo pair (and optionally the empty scene and a calibration) as pictures
// you can see before sending, the parameters as JSON prefilled with every stage's defaults, a
// button for the bundled sample scene, and — when several servers share the job store — which
// arm or server is to paint it.

import { h, replace } from './dom.js';
import { problemBox } from './widgets.js';
import { CapturesPanel } from './captures_panel.js';
import { armOf, armText } from './nodes_view.js';

/** The arm and server pickers, filled from GET /v1/nodes; hidden for a lone server. */
function wherePanel(api, easel) {
  const arm = h('select', { name: 'arm', 'aria-label': 'arm kind' }, h('option', { value: '' }, 'any arm'));
  const node = h('select', { name: 'node', 'aria-label': 'server' }, h('option', { value: '' }, 'any server'));
  const el = h('section', { class: 'panel', hidden: true, dataset: { role: 'where' } },
    h('h2', {}, 'Where to paint'),
    h('p', { class: 'muted small' }, 'Several servers share this job store: the first free one that can run the job takes it, unless you choose.'),
    h('div', { class: 'row' }, h('label', {}, 'Arm ', arm), h('label', {}, 'Server ', node)));
  api.json('/v1/nodes').then(({ nodes }) => {
    easel.submit.nodes = nodes.map((n) => n.name);
    if (nodes.length < 2) return;
    for (const kind of [...new Set(nodes.map(armOf))].sort()) arm.append(h('option', { value: kind }, armText(kind)));
    for (const n of nodes) node.append(h('option', { value: n.name }, `${n.name} (${armText(armOf(n))})`));
    el.hidden = false;
  }, () => {});
  return {
    el,
    /** Adds the chosen arm and server to a submission. */
    addTo(form) {
      if (arm.value) form.append('arm', arm.value);
      if (node.value) form.append('node', node.value);
    },
  };
}

const IMAGE_FIELDS = [
  { name: 'left', label: 'Left image', required: true },
  { name: 'right', label: 'Right image', required: true },
  { name: 'background_left', label: 'Background, left', hint: 'the empty scene (optional)' },
  { name: 'background_right', label: 'Background, right', hint: 'the empty scene (optional)' },
];

/** Only what differs from the defaults is sent: the server fills in the rest itself. */
export function changedParams(edited, defaults) {
  const out = {};
  for (const [stage, section] of Object.entries(edited)) {
    const base = defaults[stage];
    const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);
    if (!isObject(section) || !isObject(base)) {
      out[stage] = section;
      continue;
    }
    const diff = {};
    for (const [key, value] of Object.entries(section)) {
      if (JSON.stringify(value) !== JSON.stringify(base[key])) diff[key] = value;
    }
    if (Object.keys(diff).length > 0) out[stage] = diff;
  }
  return out;
}

// Dropped files are matched to fields by name: "left.jpg" → left, "background_right.png" → ...
function fieldForFile(file) {
  const n = file.name.toLowerCase();
  if (/\.(ya?ml)$/.test(n)) return 'calibration';
  if (/^(background|bg)[_-]?l/.test(n)) return 'background_left';
  if (/^(background|bg)[_-]?r/.test(n)) return 'background_right';
  if (/^l/.test(n) || /left/.test(n)) return 'left';
  if (/^r/.test(n) || /right/.test(n)) return 'right';
  return null;
}

export function mountSubmit(root, { api, easel, navigate }) {
  const defaults = easel.bootstrap.params ?? {};
  const defaultsText = JSON.stringify(defaults, null, 2);
  const previews = [];
  easel.submit = { state: 'idle', problem: null, job: null, nodes: [] };
  const where = wherePanel(api, easel);

  const inputs = {};
  const zones = IMAGE_FIELDS.map((f) => {
    const input = h('input', { type: 'file', name: f.name, accept: 'image/png,image/jpeg', id: `file-${f.name}` });
    inputs[f.name] = input;
    const preview = h('div', { class: 'drop-preview' }, h('span', { class: 'muted' }, 'drop or choose'));
    const zone = h('label', { class: 'drop', for: `file-${f.name}`, dataset: { field: f.name } },
      h('span', { class: 'drop-label' }, f.label, f.required ? h('span', { class: 'req' }, ' *') : null),
      preview,
      f.hint ? h('span', { class: 'muted small' }, f.hint) : null,
      input);
    input.addEventListener('change', () => {
      const file = input.files[0];
      if (!file) return replace(preview, h('span', { class: 'muted' }, 'drop or choose'));
      const url = URL.createObjectURL(file);
      previews.push(url);
      replace(preview, h('img', { src: url, alt: f.label }), h('span', { class: 'small file-name' }, file.name));
    });
    return zone;
  });
  const calibration = h('input', { type: 'file', name: 'calibration', accept: '.yml,.yaml,application/yaml,text/yaml', id: 'file-calibration' });
  inputs.calibration = calibration;
  const calibrationName = h('span', { class: 'muted small' }, 'OpenCV YAML (optional)');
  calibration.addEventListener('change', () => {
    calibrationName.textContent = calibration.files[0]?.name ?? 'OpenCV YAML (optional)';
  });

  const params = h('textarea', { name: 'params', class: 'params', spellcheck: false, rows: 18, 'aria-label': 'parameters (JSON)' });
  params.value = defaultsText;
  const paramsState = h('span', { class: 'small', dataset: { role: 'params-state' } });
  const status = h('div', { class: 'submit-status' });
  const submitButton = h('button', { type: 'submit', class: 'primary' }, 'Submit job');
  const sampleButton = h('button', { type: 'button', dataset: { role: 'sample' } }, 'Sample scene (vase)');

  function parsedParams() {
    try {
      const value = JSON.parse(params.value || '{}');
      if (value === null || typeof value !== 'object' || Array.isArray(value)) throw new Error('must be a JSON object of stage sections');
      return { value };
    } catch (e) {
      return { error: e.message };
    }
  }

  function showParamsState() {
    const p = parsedParams();
    params.classList.toggle('invalid', Boolean(p.error));
    if (p.error) paramsState.textContent = `not valid: ${p.error}`;
    else {
      const changed = changedParams(p.value, defaults);
      const n = Object.values(changed).reduce((sum, s) => sum + (s && typeof s === 'object' ? Object.keys(s).length : 1), 0);
      paramsState.textContent = n === 0 ? 'all defaults' : `${n} changed from the defaults`;
    }
    paramsState.classList.toggle('error', Boolean(p.error));
    return p;
  }
  params.addEventListener('input', showParamsState);

  async function send(form) {
    easel.submit = { state: 'sending', problem: null, job: null };
    submitButton.disabled = sampleButton.disabled = true;
    replace(status, h('span', { class: 'muted' }, 'sending…'));
    try {
      const job = await api.submit(form);
      easel.submit = { state: 'accepted', problem: null, job: job.id };
      navigate(`#/jobs/${job.id}`);
    } catch (e) {
      easel.submit = { state: 'refused', problem: e.problem ?? { detail: e.message }, job: null };
      replace(status, problemBox(e));
    } finally {
      submitButton.disabled = sampleButton.disabled = false;
    }
  }

  /** The form's parameters and where to paint, added to a submission (null: not valid). */
  function withChoices(form) {
    const p = showParamsState();
    if (p.error) {
      replace(status, problemBox({ problem: { title: 'Parameters are not valid JSON', detail: p.error } }));
      return null;
    }
    const changed = changedParams(p.value, defaults);
    if (Object.keys(changed).length > 0) form.append('params', JSON.stringify(changed));
    where.addTo(form);
    return form;
  }

  const formEl = h('form', { class: 'submit-form', novalidate: true },
    h('section', { class: 'panel' },
      h('h2', {}, 'Pictures'),
      h('div', { class: 'drop-grid' }, zones),
      h('label', { class: 'calibration', for: 'file-calibration' }, h('span', { class: 'drop-label' }, 'Calibration'), calibration, calibrationName)),
    where.el,
    h('section', { class: 'panel' },
      h('h2', {}, 'Parameters'),
      h('p', { class: 'muted small' }, 'One section per stage, prefilled with the defaults; only changed values are sent.'),
      params,
      h('div', { class: 'row' }, paramsState, h('span', { class: 'spacer' }),
        h('button', { type: 'button', class: 'link', onclick: () => { params.value = defaultsText; showParamsState(); } }, 'reset to defaults'))),
    h('div', { class: 'actions' }, submitButton, sampleButton, status));

  formEl.addEventListener('submit', (event) => {
    event.preventDefault();
    const missing = ['left', 'right'].filter((n) => !inputs[n].files[0]);
    if (missing.length) {
      replace(status, problemBox({ problem: { title: 'Pictures missing', detail: `choose the ${missing.join(' and ')} image, or use the sample scene` } }));
      return;
    }
    const form = new FormData();
    for (const name of [...IMAGE_FIELDS.map((f) => f.name), 'calibration']) {
      const file = inputs[name].files[0];
      if (file) form.append(name, file, file.name);
    }
    if (withChoices(form)) send(form);
  });
  sampleButton.addEventListener('click', () => {
    const form = new FormData();
    form.append('sample', 'vase');
    if (withChoices(form)) send(form);
  });

  // Drop several files at once anywhere on the form: they go to the fields their names suggest.
  formEl.addEventListener('dragover', (e) => {
    e.preventDefault();
    formEl.classList.add('dragging');
  });
  formEl.addEventListener('dragleave', () => formEl.classList.remove('dragging'));
  formEl.addEventListener('drop', (e) => {
    e.preventDefault();
    formEl.classList.remove('dragging');
    const zone = e.target.closest?.('.drop');
    const files = [...(e.dataTransfer?.files ?? [])];
    for (const file of files) {
      const field = files.length === 1 && zone ? zone.dataset.field : fieldForFile(file);
      if (!field || !inputs[field]) continue;
      const dt = new DataTransfer();
      dt.items.add(file);
      inputs[field].files = dt.files;
      inputs[field].dispatchEvent(new Event('change'));
    }
  });

  easel.captures = {};
  const captures = new CapturesPanel({
    api,
    state: easel.captures,
    submit: (form) => {
      if (withChoices(form)) send(form);
    },
  });

  showParamsState();
  replace(root, h('div', { class: 'view-head' }, h('h1', {}, 'New job')), captures.el, formEl);
  return { unmount: () => previews.forEach((u) => URL.revokeObjectURL(u)) };
}
