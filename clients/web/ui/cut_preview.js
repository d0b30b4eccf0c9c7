// One preview job (a rerun with paint.preview true) followed to its end over its WebSocket, with a
// slow HTTP poll as a fallback: it reports mask.png and strokes.svg as soon as the stage that
// writes them has succeeded, and resolves `done` with the finished job.

import { EventType } from './event_types.js';
import { EventStream } from './events.js';
import { isTerminal } from './widgets.js';

/** The artifacts the editor shows, in the order the stages write them. */
export const PREVIEW_ARTIFACTS = ['mask.png', 'strokes.svg'];
const POLL_MS = 1000;

export class PreviewRun {
  /**
   * @param {import('./api.js').Api} api
   * @param {object} job  the 202 answer of the rerun
   * @param {object} options
   * @param {number} options.generation  which change of the marks this job previews
   * @param {object} options.clock  performance.now() of that change and of the request's steps;
   *   the run adds `started` (the first stage it runs, as the page heard of it) and the time each
   *   artifact's stage was heard to succeed (`mask.png`, `strokes.svg`)
   * @param {(run: PreviewRun, name: string) => void} options.onArtifact
   * @param {(run: PreviewRun, what: string) => void} options.onProgress  a stage started / the job ended
   */
  constructor(api, job, { generation, clock, onArtifact, onProgress }) {
    this.api = api;
    this.id = job.id;
    this.generation = generation;
    this.clock = clock;
    this.state = job.state;
    this.job = null;
    this.seen = new Set();
    this.onArtifact = onArtifact;
    this.onProgress = onProgress;
    this.stopped = false;
    this.done = new Promise((resolve) => (this.resolveDone = resolve));
    this.stream = new EventStream(api, job.id, { since: job.last_seq, onEvent: (e) => this.onEvent(e) });
    this.stream.start();
    this.timer = setTimeout(() => this.poll(), POLL_MS);
  }

  onEvent(e) {
    if (this.stopped) return;
    if (e.type === EventType.stage) {
      this.state = 'running';
      // A stage reused from the parent is reported "skipped" with the parent's files: not news.
      if (e.status === 'succeeded') for (const name of e.artifacts ?? []) this.found(name);
      if (e.status === 'running') {
        this.clock.started ??= performance.now();
        this.onProgress(this, `${e.stage}…`);
      }
    } else if (e.type === EventType.job && isTerminal(e.state)) {
      this.poll();
    }
  }

  found(name) {
    if (!PREVIEW_ARTIFACTS.includes(name) || this.seen.has(name)) return;
    this.seen.add(name);
    this.clock[name] = performance.now();
    this.onArtifact(this, name);
  }

  async poll() {
    clearTimeout(this.timer);
    if (this.stopped) return;
    try {
      this.settle(await this.api.job(this.id));
    } catch {
      // The stream and the next poll keep trying.
    }
    if (!this.stopped) this.timer = setTimeout(() => this.poll(), POLL_MS);
  }

  settle(job) {
    if (this.stopped || !isTerminal(job.state)) return;
    this.state = job.state;
    this.job = job;
    // Every stage reused (the same guidance as the parent's): the files exist all the same.
    if (job.state === 'succeeded') for (const name of job.artifacts ?? []) this.found(name);
    this.onProgress(this, job.state);
    this.close();
  }

  /** Stops following. A run stopped before its end resolves `done` with null. */
  close() {
    this.stopped = true;
    clearTimeout(this.timer);
    this.stream.stop();
    this.resolveDone(this.job);
  }
}
