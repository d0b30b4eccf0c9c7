// The dashboard: a hash router over its views (jobs, new job, one job, replay of a recording,
// calibration, the servers and arms), the token prompt, and the state published for people and tests (window.__easel,
// window.__ready).

import { Api } from './api.js';
import { h, replace } from './dom.js';
import { mountJobList } from './jobs_view.js';
import { mountSubmit } from './submit_view.js';
import { mountJob } from './job_view.js';
import { mountReplay } from './replay_view.js';
import { mountCalibration } from './calibration_view.js';
import { mountNodes } from './nodes_view.js';

// Everything a test (or a curious person in the console) may want to read; views update it.
const easel = {
  view: null,
  bootstrap: { params: {}, stages: [] },
  jobs: [],
  job: null,
  submit: null,
  viewer: null,
  gallery: null,
  nodes: [],
  errors: [],
};
window.__easel = easel;
window.addEventListener('error', (e) => easel.errors.push(String(e.message || e)));
window.addEventListener('unhandledrejection', (e) => easel.errors.push(String(e.reason?.message || e.reason)));

const tokenDialog = document.getElementById('token-dialog');

function askToken(problem) {
  return new Promise((resolve) => {
    const input = tokenDialog.querySelector('input[name=token]');
    tokenDialog.querySelector('[data-role=detail]').textContent = problem.detail || problem.title;
    input.value = '';
    const done = (value) => {
      tokenDialog.removeEventListener('close', onClose);
      resolve(value);
    };
    const onClose = () => done(tokenDialog.returnValue === 'ok' ? input.value.trim() || null : null);
    tokenDialog.addEventListener('close', onClose);
    tokenDialog.showModal();
    input.focus();
  });
}

const api = new Api({ askToken });
const main = document.getElementById('main');
const connection = document.getElementById('connection');
let current = null;

function setConnection(state) {
  connection.dataset.state = state || 'idle';
  connection.textContent = { open: 'live', connecting: 'connecting…', reconnecting: 'reconnecting…', closed: '' }[state] ?? '';
}

const context = { api, easel, setConnection, navigate: (hash) => (location.hash = hash) };

function route() {
  current?.unmount?.();
  current = null;
  setConnection(null);
  easel.job = null;
  easel.viewer = null;
  easel.gallery = null;
  const hash = location.hash.replace(/^#/, '') || '/';
  const job = hash.match(/^\/jobs\/([0-9a-f]{32})$/);
  for (const link of document.querySelectorAll('nav a')) {
    link.classList.toggle('active', link.getAttribute('href') === `#${hash}`);
  }
  const view = h('div', { class: 'view' });
  replace(main, view);
  if (job) {
    easel.view = 'job';
    current = mountJob(view, context, job[1]);
  } else if (hash === '/new') {
    easel.view = 'submit';
    current = mountSubmit(view, context);
  } else if (hash === '/calibration') {
    easel.view = 'calibration';
    current = mountCalibration(view, context);
  } else if (hash === '/nodes') {
    easel.view = 'nodes';
    current = mountNodes(view, context);
  } else if (hash === '/replay') {
    easel.view = 'replay';
    current = mountReplay(view, context);
  } else {
    easel.view = 'jobs';
    current = mountJobList(view, context);
  }
}

async function showRobot() {
  const pill = document.getElementById('robot');
  try {
    const robot = await api.json('/v1/robot');
    pill.textContent = robot.connected ? `arm: ${robot.driver} (${robot.state})` : robot.driver ? `arm: ${robot.driver}, not connected` : 'no arm · image pipeline only';
    const program = robot.control_program;
    const guard = program
      ? `\ncontrol program: ${program.state}${program.watchdog_armed ? ', watchdog armed' : ''}` +
        (program.keepalive_age_s >= 0 ? `, last keep-alive ${Math.round(program.keepalive_age_s * 1000)} ms ago` : '')
      : '';
    pill.title = (robot.detail || '') + guard;
    pill.dataset.state = robot.connected ? 'ok' : 'off';
  } catch (e) {
    pill.textContent = 'arm: unknown';
    pill.title = e.message;
  }
}

async function boot() {
  try {
    const response = await fetch('/ui/bootstrap.json');
    if (response.ok) easel.bootstrap = await response.json();
  } catch {
    // The form then starts from an empty parameter object.
  }
  window.addEventListener('hashchange', route);
  route();
  window.__ready = { stages: easel.bootstrap.stages, errors: easel.errors };
  showRobot();
}

boot();
