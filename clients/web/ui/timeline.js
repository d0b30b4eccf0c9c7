// The stage timeline: every stage of the job in order, what it is doing, and how long each took
// as a bar (so the slow stage is the long bar, no reading needed).

import { formatMs, h, replace } from './dom.js';

const EARLIER_RUN = 'finished in an earlier run';

// pending → running → finished (succeeded, skipped, failed, cancelled, stopped).
function statusRank(status) {
  return status === 'pending' ? 0 : status === 'running' ? 1 : 2;
}

export class Timeline {
  constructor() {
    this.el = h('ol', { class: 'timeline', 'aria-label': 'stages' });
    this.stages = [];
    this.ticker = setInterval(() => this.stages.some((s) => s.status === 'running') && this.render(), 500);
  }

  dispose() {
    clearInterval(this.ticker);
  }

  stage(name) {
    let s = this.stages.find((x) => x.name === name);
    if (!s) {
      s = { name, status: 'pending', ms: null, fraction: 0, message: '' };
      this.stages.push(s);
    }
    return s;
  }

  /** The stage names before anything ran (ingest, then the pipeline's stages). */
  setPlanned(names) {
    if (this.stages.length > 0) return;
    for (const name of names) this.stage(name);
    this.render();
  }

  /** The manifest's records ({name, status, ms, started, reason, error}). */
  setFromManifest(records) {
    for (const r of records) {
      const s = this.stage(r.name);
      // Live events may be ahead of the manifest file, which is fetched when the job starts and
      // may arrive after the first stages finished: never step a stage back (a finished stage
      // does not become running again, a running one not pending).
      if (statusRank(r.status) >= statusRank(s.status)) {
        s.status = r.status;
        if (typeof r.ms === 'number') s.ms = r.ms;
        if (r.started) s.startedAt = Date.parse(r.started);
        s.message = r.error || r.reason || s.message;
      }
    }
    this.render();
  }

  onStageEvent(e) {
    const s = this.stage(e.stage);
    if (e.status === 'skipped' && e.message === EARLIER_RUN) {
      // Resumed after a restart: the stage's own record (status, time) stays; mark it.
      s.resumed = true;
      if (s.status === 'pending' || s.status === 'running') s.status = 'succeeded';
    } else {
      s.status = e.status;
      if (e.status === 'running') {
        s.startedAt = Date.parse(e.time) || Date.now();
        s.fraction = 0;
      } else if (e.ms > 0 || e.status !== 'skipped') {
        s.ms = e.ms;
      }
      s.message = e.message || (e.status === 'running' ? '' : s.message);
    }
    if (e.status !== 'running') s.fraction = 1;
    this.render();
  }

  onProgress(e) {
    const s = this.stage(e.stage);
    s.fraction = e.fraction;
    if (e.message) s.message = e.message;
    this.render();
  }

  /** A job that stopped: stages still shown as running did not finish. */
  settle(state) {
    if (state === 'succeeded') return;
    for (const s of this.stages) if (s.status === 'running') s.status = state === 'queued' ? 'pending' : 'stopped';
    this.render();
  }

  snapshot() {
    return this.stages.map(({ name, status, ms, resumed }) => ({ name, status, ms, resumed: Boolean(resumed) }));
  }

  render() {
    const longest = Math.max(1, ...this.stages.map((s) => s.ms ?? 0), ...this.stages.map((s) => this.elapsed(s) ?? 0));
    replace(this.el, this.stages.map((s) => {
      const ms = s.status === 'running' ? this.elapsed(s) : s.ms;
      const width = ms ? Math.max(2, (100 * ms) / longest) : 0;
      return h('li', { class: `tl-stage tl-${s.status}`, dataset: { stage: s.name, status: s.status } },
        h('span', { class: 'tl-dot', 'aria-hidden': 'true' }),
        h('span', { class: 'tl-name' }, s.name, s.resumed ? h('span', { class: 'tl-tag', title: EARLIER_RUN }, '↻ earlier run') : null),
        h('span', { class: 'tl-time' }, ms ? formatMs(ms) : s.status === 'skipped' ? 'skipped' : ''),
        h('span', { class: 'tl-bar' }, h('span', { style: `width:${width}%` }),
          s.status === 'running' ? h('span', { class: 'tl-fraction', style: `width:${Math.round(100 * (s.fraction ?? 0))}%` }) : null),
        s.message && s.status !== 'succeeded' ? h('span', { class: 'tl-message', title: s.message }, s.message) : null);
    }));
  }

  elapsed(s) {
    return s.status === 'running' && s.startedAt ? Math.max(0, Date.now() - s.startedAt) : null;
  }
}
