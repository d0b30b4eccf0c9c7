// The job list: one card per job with its picture first (the painted canvas when there is one),
// then its state, stage and progress. Refreshes itself while any job is unfinished.

import { h, replace, shortId, timeAgo } from './dom.js';
import { ObjectUrls, thumbnailOf } from './thumbs.js';
import { isTerminal, stateBadge, problemBox } from './widgets.js';

export function mountJobList(root, { api, easel, navigate }) {
  const urls = new ObjectUrls(api);
  const grid = h('div', { class: 'job-grid', 'aria-live': 'polite' });
  const notice = h('div');
  let timer = null;
  let stopped = false;

  replace(
    root,
    h('div', { class: 'view-head' },
      h('h1', {}, 'Jobs'),
      h('span', { class: 'spacer' }),
      h('a', { class: 'button primary', href: '#/new' }, 'New job')),
    notice,
    grid,
  );

  function card(job) {
    const thumb = thumbnailOf(job);
    const img = h('div', { class: 'thumb' }, thumb ? null : h('span', { class: 'muted' }, job.state === 'queued' ? 'waiting…' : 'no picture yet'));
    if (thumb) {
      urls.get(job.id, thumb, job.updated).then(
        (url) => img.replaceChildren(h('img', { src: url, alt: `${thumb} of job ${shortId(job.id)}`, loading: 'lazy' })),
        () => {},
      );
    }
    const running = !isTerminal(job.state);
    return h('a', { class: 'job-card', href: `#/jobs/${job.id}`, dataset: { id: job.id, state: job.state } },
      img,
      h('div', { class: 'job-card-body' },
        h('div', { class: 'row' }, stateBadge(job.state), h('span', { class: 'mono muted' }, shortId(job.id))),
        h('div', { class: 'stage-line' }, job.stage ? `${job.stage} · ${job.stage_index + 1}/${job.stage_count}` : '—'),
        running ? h('progress', { max: 1, value: job.progress ?? 0 }) : null,
        h('div', { class: 'muted small' }, timeAgo(job.created)),
        job.error ? h('div', { class: 'error small', title: job.error }, job.error) : null));
  }

  async function refresh() {
    let busy = false;
    try {
      const { jobs } = await api.listJobs(60);
      if (stopped) return;
      easel.jobs = jobs.map((j) => ({ id: j.id, state: j.state, stage: j.stage, progress: j.progress, thumbnail: thumbnailOf(j) }));
      busy = jobs.some((j) => !isTerminal(j.state));
      replace(notice);
      if (jobs.length === 0) {
        replace(grid, h('div', { class: 'empty' },
          h('p', {}, 'No jobs yet.'),
          h('button', { class: 'primary', onclick: () => navigate('#/new') }, 'Submit a job')));
      } else {
        replace(grid, jobs.map(card));
      }
    } catch (e) {
      if (stopped) return;
      replace(notice, problemBox(e));
    }
    if (!stopped) timer = setTimeout(refresh, busy ? 1500 : 8000);
  }

  refresh();
  return {
    unmount() {
      stopped = true;
      clearTimeout(timer);
      urls.clear();
    },
  };
}
