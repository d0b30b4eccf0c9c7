// The fleet: every server sharing this one's job store (GET /v1/nodes), its arm, when it was last
// heard from, and the jobs it is running now (GET /v1/jobs, grouped by the job's `node`). A lone
// server lists itself. Refreshes every two seconds while shown.

import { h, replace, shortId, timeAgo } from './dom.js';
import { problemBox, stateBadge } from './widgets.js';

/** The API's name for what a node paints with: its arm's kind, or the 2D paint model. */
export function armOf(node) {
  return node.arm || 'model';
}

const ARM_TEXT = { model: '2D paint model (no arm)', sim: 'simulated arm', ur: 'Universal Robots arm', grbl: 'GRBL plotter' };

export function armText(kind) {
  return ARM_TEXT[kind] ?? kind;
}

/** The jobs each node runs now: every unfinished job with a `node`, by node name. */
export function jobsByNode(jobs) {
  const out = {};
  for (const job of jobs) {
    if (!job.node || !['running', 'awaiting-canvas'].includes(job.state)) continue;
    (out[job.node] ??= []).push(job);
  }
  return out;
}

function nodeRow(node, running) {
  const jobs = running[node.name] ?? [];
  const link = node.self ? h('span', { class: 'muted small' }, ' (this server)') : null;
  return h('tr', { dataset: { node: node.name, arm: armOf(node) } },
    h('td', {}, h('span', { class: 'mono' }, node.name), link),
    h('td', {}, armText(armOf(node))),
    h('td', { class: 'mono small' }, node.address),
    h('td', { class: 'small', title: node.heartbeat }, timeAgo(node.heartbeat)),
    h('td', { dataset: { role: 'node-jobs' } }, jobs.length === 0
      ? h('span', { class: 'muted' }, 'idle')
      : jobs.map((j) => h('a', { href: `#/jobs/${j.id}`, class: 'node-job', dataset: { id: j.id } },
        stateBadge(j.state), ' ', h('span', { class: 'mono' }, shortId(j.id)), j.stage ? ` · ${j.stage}` : ''))));
}

export function mountNodes(root, { api, easel }) {
  const body = h('tbody');
  const notice = h('div');
  let timer = null;
  let stopped = false;
  easel.nodes = [];

  replace(root,
    h('div', { class: 'view-head' }, h('h1', {}, 'Servers and arms')),
    h('p', { class: 'muted small' }, 'Every server sharing this job store. A job may ask for an arm kind or a server on the New job page; any server answers for any job.'),
    notice,
    h('section', { class: 'panel' },
      h('table', { class: 'nodes' },
        h('thead', {}, h('tr', {}, ['Server', 'Arm', 'Address', 'Last heard', 'Running now'].map((t) => h('th', {}, t)))),
        body)));

  async function refresh() {
    try {
      const [{ nodes }, { jobs }] = await Promise.all([api.json('/v1/nodes'), api.listJobs(100)]);
      if (stopped) return;
      const running = jobsByNode(jobs);
      easel.nodes = nodes.map((n) => ({ name: n.name, arm: armOf(n), self: n.self, running: (running[n.name] ?? []).map((j) => j.id) }));
      replace(notice);
      replace(body, nodes.map((n) => nodeRow(n, running)));
    } catch (e) {
      if (!stopped) replace(notice, problemBox(e));
    }
    if (!stopped) timer = setTimeout(refresh, 2000);
  }
  refresh();
  return { unmount: () => { stopped = true; clearTimeout(timer); } };
}
