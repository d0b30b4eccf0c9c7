// The cut editor on a finished job's page: draw a box and foreground / background scribbles over
// the job's view.png; after each change a preview rerun of this job (POST /v1/jobs/{id}:rerun with
// the box, the scribbles as a PNG of the view's size and paint.preview true) is followed, and its
// mask (as an overlay) and planned strokes are shown as soon as they exist. "Paint" reruns the
// newest preview with paint.preview false and opens that job.
//
// Only the newest change's preview is ever shown: each change takes the next generation, a
// preview's pictures are drawn only while their generation is still the newest (checked again
// after every await), and older previews still queued or running are cancelled.

import { h, replace, shortId } from './dom.js';
import { boxFrom, BRUSH_PX, CutMarks, scribblesPng, traceScribble } from './cut_marks.js';
import { PreviewRun } from './cut_preview.js';
import { problemBox } from './widgets.js';

/**
 * A change goes out at once unless a preview went out less than this ago; the changes meanwhile
 * then go out as one when it has passed (undo held down sends two previews, not twenty).
 */
const DEBOUNCE_MS = 60;
const TOOLS = { box: 'Box', fg: 'Foreground', bg: 'Background' };
const INK = { fg: 'rgb(40 200 110 / 85%)', bg: 'rgb(225 50 60 / 85%)', box: '#ffd23f' };
const rgba = (r, g, b, a) => new Uint32Array(new Uint8ClampedArray([r, g, b, a]).buffer)[0];
const OUTSIDE = rgba(18, 22, 48, 150); // over what the mask leaves out
const EDGE = rgba(255, 210, 63, 255);

const KEYS = [['B', 'box'], ['X', 'foreground ⇄ background'], ['Ctrl+Z', 'undo'], ['Del', 'clear']];

export class CutEditor {
  /**
   * @param {object} options
   * @param {import('./api.js').Api} options.api
   * @param {string} options.jobId  the job every preview reruns
   * @param {object} options.state  published as window.__easel.job.editor
   * @param {(hash: string) => void} options.navigate
   */
  constructor({ api, jobId, state, navigate }) {
    this.api = api;
    this.jobId = jobId;
    this.navigate = navigate;
    this.marks = new CutMarks();
    this.tool = 'box';
    this.lastLabel = 'fg';
    this.drag = null;
    this.generation = 0;
    this.changedAt = 0;
    this.firedAt = -Infinity;
    this.latest = null; // the PreviewRun of the newest generation
    this.own = null; // {mask, strokes} of this job itself, shown when nothing is marked
    this.opened = false;
    this.disposed = false;
    this.painting = false; // Paint pressed: waiting for the preview, or sending the painting rerun
    this.strokesUrl = null;
    this.state = Object.assign(state, {
      visible: false, ready: false, pending: false, tool: this.tool, marks: this.marks.summary(), generation: 0, previews: 0, cancelled: 0,
      latest: null, mask: null, strokes: null, problem: null, painting: null, roundTrips: [], masksShown: [],
    });
    this.build();
  }

  build() {
    this.viewCanvas = h('canvas', { class: 'cut-layer', dataset: { role: 'cut-view' } });
    this.maskCanvas = h('canvas', { class: 'cut-layer', dataset: { role: 'cut-mask' } });
    this.marksCanvas = h('canvas', { class: 'cut-layer cut-marks', dataset: { role: 'cut-marks' } });
    this.strokesImg = h('img', { class: 'cut-strokes-img', alt: 'planned strokes', dataset: { role: 'cut-strokes' } });
    this.status = h('span', { class: 'muted small', dataset: { role: 'cut-status' } }, 'loading the view…');
    this.strokesStatus = h('span', { class: 'muted small' });
    this.notice = h('div');
    this.toolButtons = Object.fromEntries(Object.entries(TOOLS).map(([tool, label]) =>
      [tool, h('button', { class: `tool tool-${tool}`, dataset: { tool }, onclick: () => this.setTool(tool) }, label)]));
    this.undoButton = h('button', { dataset: { action: 'cut-undo' }, onclick: () => this.undo() }, 'Undo');
    this.clearButton = h('button', { dataset: { action: 'cut-clear' }, onclick: () => this.clear() }, 'Clear');
    this.paintButton = h('button', { class: 'primary', dataset: { action: 'cut-paint' }, disabled: true, onclick: () => this.paint() }, 'Paint');
    this.el = h('section', { class: 'panel cut-editor', hidden: true, dataset: { role: 'cut-editor' } },
      h('h2', {}, 'Correct the cut'),
      h('div', { class: 'cut-toolbar' },
        h('div', { class: 'tool-group', role: 'group', 'aria-label': 'tool' }, Object.values(this.toolButtons)),
        this.undoButton, this.clearButton, h('span', { class: 'spacer' }), this.paintButton),
      h('p', { class: 'muted small cut-keys', dataset: { role: 'cut-keys' } },
        KEYS.map(([key, what]) => h('span', {}, h('kbd', {}, key), ` ${what}`)),
        h('span', {}, `· drag to draw (brush ${BRUSH_PX} px)`)),
      this.notice,
      h('div', { class: 'cut-layout' },
        h('figure', { class: 'cut-figure' },
          h('div', { class: 'cut-stage' }, this.viewCanvas, this.maskCanvas, this.marksCanvas),
          h('figcaption', {}, this.status)),
        h('figure', { class: 'cut-figure' },
          h('div', { class: 'cut-paper' }, this.strokesImg),
          h('figcaption', {}, h('span', {}, 'planned strokes '), this.strokesStatus))));
    this.marksCanvas.addEventListener('pointerdown', (e) => this.onPointerDown(e));
    this.marksCanvas.addEventListener('pointermove', (e) => this.onPointerMove(e));
    this.marksCanvas.addEventListener('pointerup', (e) => this.onPointerUp(e));
    this.marksCanvas.addEventListener('pointercancel', (e) => this.onPointerUp(e));
    this.onKey = (e) => this.key(e);
    document.addEventListener('keydown', this.onKey);
    this.renderTools();
  }

  /** Shows the editor for a finished job with a view.png (again: no effect). */
  async open(job) {
    if (this.opened || this.disposed) return;
    this.opened = true;
    this.el.hidden = false;
    this.state.visible = true;
    try {
      const view = await this.bitmap(this.jobId, 'view.png');
      if (this.disposed) return;
      this.width = view.width;
      this.height = view.height;
      for (const c of [this.viewCanvas, this.maskCanvas, this.marksCanvas]) Object.assign(c, { width: view.width, height: view.height });
      this.viewCanvas.getContext('2d').drawImage(view, 0, 0);
      view.close();
    } catch (e) {
      this.status.textContent = `view.png: ${e.message}`;
      return;
    }
    this.own = { mask: job.artifacts.includes('mask.png'), strokes: job.artifacts.includes('strokes.svg') };
    this.state.ready = true;
    try {
      await this.showOwn(0);
      if (this.isNewest(0)) this.status.textContent = 'this job\'s cut; mark a box or scribbles to correct it';
    } catch (e) {
      this.status.textContent = `this job's cut: ${e.message}`;
    }
  }

  dispose() {
    this.disposed = true;
    document.removeEventListener('keydown', this.onKey);
    clearTimeout(this.timer);
    this.latest?.close();
    if (this.strokesUrl) URL.revokeObjectURL(this.strokesUrl);
  }

  // Drawing ------------------------------------------------------------------------------------

  toView(e) {
    const r = this.marksCanvas.getBoundingClientRect();
    return [(e.clientX - r.left) * (this.width / r.width), (e.clientY - r.top) * (this.height / r.height)];
  }

  onPointerDown(e) {
    if (!this.state.ready || e.button !== 0) return;
    e.preventDefault();
    this.marksCanvas.setPointerCapture(e.pointerId);
    const p = this.toView(e);
    this.drag = this.tool === 'box' ? { type: 'box', from: p, to: p } : { type: 'scribble', label: this.tool, points: [p] };
    this.drawMarks();
  }

  onPointerMove(e) {
    if (!this.drag) return;
    const p = this.toView(e);
    if (this.drag.type === 'box') {
      this.drag.to = p;
    } else {
      const last = this.drag.points.at(-1);
      if (Math.hypot(p[0] - last[0], p[1] - last[1]) < 1.5) return;
      this.drag.points.push(p);
    }
    this.drawMarks();
  }

  onPointerUp(e) {
    const drag = this.drag;
    if (!drag) return;
    this.drag = null;
    if (this.marksCanvas.hasPointerCapture(e.pointerId)) this.marksCanvas.releasePointerCapture(e.pointerId);
    if (drag.type === 'box') {
      const rect = boxFrom(drag.from, this.toView(e), this.width, this.height);
      if (rect) this.marks.add({ type: 'box', rect });
      else return this.drawMarks();
    } else {
      const points = drag.points.map(([x, y]) => [Math.round(x * 10) / 10, Math.round(y * 10) / 10]);
      this.marks.add({ type: 'scribble', label: drag.label, points });
    }
    this.changed();
  }

  drawMarks() {
    const ctx = this.marksCanvas.getContext('2d');
    ctx.clearRect(0, 0, this.width, this.height);
    const scribbles = [...this.marks.scribbles, ...(this.drag?.type === 'scribble' ? [this.drag] : [])];
    for (const s of scribbles) {
      ctx.strokeStyle = ctx.fillStyle = INK[s.label];
      traceScribble(ctx, s.points);
    }
    const box = this.drag?.type === 'box' ? boxFrom(this.drag.from, this.drag.to, this.width, this.height) : this.marks.box;
    if (box) {
      ctx.setLineDash([8, 5]);
      ctx.lineWidth = 2;
      ctx.strokeStyle = INK.box;
      ctx.strokeRect(box.x + 0.5, box.y + 0.5, box.width - 1, box.height - 1);
      ctx.setLineDash([]);
    }
  }

  // Tools and keys -----------------------------------------------------------------------------

  setTool(tool) {
    this.tool = tool;
    if (tool !== 'box') this.lastLabel = tool;
    this.renderTools();
  }

  /** Foreground ⇄ background; from the box tool, back to the label last scribbled with. */
  toggle() {
    this.setTool(this.tool === 'box' ? this.lastLabel : this.tool === 'fg' ? 'bg' : 'fg');
  }

  renderTools() {
    for (const [tool, button] of Object.entries(this.toolButtons)) button.setAttribute('aria-pressed', String(tool === this.tool));
    this.marksCanvas.dataset.tool = this.tool;
    this.state.tool = this.tool;
    const empty = this.marks.empty;
    this.undoButton.disabled = this.marks.ops.length === 0;
    this.clearButton.disabled = empty;
  }

  key(e) {
    if (!this.state.ready || e.defaultPrevented || e.altKey) return;
    if (e.target instanceof Element && e.target.closest('input, textarea, select, [contenteditable]')) return;
    if (document.querySelector('dialog[open]')) return;
    const key = e.key.toLowerCase();
    if (e.ctrlKey || e.metaKey) {
      if (key === 'z' && !e.shiftKey) {
        e.preventDefault();
        this.undo();
      }
      return;
    }
    if (key === 'x') this.toggle();
    else if (key === 'b') this.setTool('box');
    else if (key === 'delete' || key === 'backspace') {
      e.preventDefault();
      this.clear();
    }
  }

  undo() {
    if (this.marks.undo()) this.changed();
  }

  clear() {
    if (this.marks.clear()) this.changed();
  }

  // Previews -----------------------------------------------------------------------------------

  /** The marks changed (a stroke or a box ended, undo, clear): a preview now, or once the last has had its DEBOUNCE_MS. */
  changed() {
    this.changedAt = performance.now();
    this.state.marks = this.marks.summary();
    this.state.changedAt = this.changedAt;
    this.state.pending = true;
    this.renderTools();
    this.drawMarks();
    clearTimeout(this.timer);
    this.timer = null;
    const wait = this.firedAt + DEBOUNCE_MS - this.changedAt;
    if (wait <= 0) this.preview();
    else this.timer = setTimeout(() => this.preview(), wait);
  }

  isNewest(generation) {
    return !this.disposed && generation === this.generation;
  }

  /** Sends the preview of the marks as they are now. */
  async preview() {
    this.timer = null;
    this.firedAt = performance.now();
    const generation = ++this.generation;
    const clock = { changed: this.changedAt, fired: this.firedAt };
    Object.assign(this.state, { generation, pending: false });
    this.supersede();
    replace(this.notice);
    this.paintButton.disabled = true;
    if (this.marks.empty) {
      this.status.textContent = 'nothing marked: this job\'s own cut';
      return this.showOwn(generation);
    }
    this.status.textContent = `preview ${generation}: sending…`;
    this.state.previews += 1;
    let job;
    try {
      const body = await this.previewForm();
      clock.encoded = performance.now();
      job = await this.api.json(`/v1/jobs/${this.jobId}:rerun`, { method: 'POST', body });
      clock.accepted = performance.now();
    } catch (e) {
      if (this.isNewest(generation)) this.showProblem(e);
      return;
    }
    if (!this.isNewest(generation)) {
      this.cancel(job.id);
      return;
    }
    this.latest = new PreviewRun(this.api, job, {
      generation,
      clock,
      onArtifact: (run, name) => this.onArtifact(run, name),
      onProgress: (run, what) => this.onProgress(run, what),
    });
    this.publishLatest();
    this.paintButton.disabled = this.painting;
  }

  async previewForm() {
    const form = new FormData();
    form.append('params', new Blob([JSON.stringify({ paint: { preview: true } })], { type: 'application/json' }));
    const box = this.marks.boxField();
    if (box) form.append('box', box);
    const png = await scribblesPng(this.marks, this.width, this.height);
    if (png) form.append('scribbles', png, 'scribbles.png');
    return form;
  }

  /** A newer change is on its way: the older preview is no longer followed, and cancelled if unfinished. */
  supersede() {
    const old = this.latest;
    this.latest = null;
    this.publishLatest();
    if (!old) return;
    old.close();
    if (old.state === 'queued' || old.state === 'running') this.cancel(old.id);
  }

  cancel(id) {
    this.state.cancelled += 1;
    // 409: it finished meanwhile; nothing to do either way.
    this.api.act(id, 'cancel').catch(() => {});
  }

  publishLatest() {
    const run = this.latest;
    this.state.latest = run && { generation: run.generation, id: run.id, state: run.state };
  }

  onProgress(run, what) {
    if (!this.isNewest(run.generation)) return;
    this.publishLatest();
    const ended = run.job?.state;
    if (ended && ended !== 'succeeded') {
      this.paintButton.disabled = true;
      this.showProblem({ problem: { title: `Preview ${ended}`, detail: run.job.error || `job ${run.id}` } });
    } else if (!run.seen.has('mask.png')) {
      this.status.textContent = `preview ${run.generation} (job ${shortId(run.id)}): ${ended ? 'finished without a mask' : what}`;
    }
  }

  async onArtifact(run, name) {
    if (!this.isNewest(run.generation)) return;
    try {
      if (name === 'mask.png') await this.showMask(run.id, run.generation, run.clock);
      else await this.showStrokes(run.id, run.generation, run.clock);
    } catch (e) {
      if (this.isNewest(run.generation)) this.status.textContent = `${name}: ${e.message}`;
    }
  }

  /** This job's own mask and strokes (nothing marked, or the editor opening). */
  async showOwn(generation) {
    if (this.own.mask) await this.showMask(this.jobId, generation, null);
    else if (this.isNewest(generation)) this.clearMask(generation);
    if (this.own.strokes) await this.showStrokes(this.jobId, generation, null);
    else if (this.isNewest(generation)) this.clearStrokes();
  }

  async bitmap(jobId, name) {
    return createImageBitmap(await this.api.blob(this.api.artifactPath(jobId, name)));
  }

  async showMask(jobId, generation, clock) {
    const bitmap = await this.bitmap(jobId, 'mask.png');
    if (clock) clock.fetched = performance.now();
    // Only the newest change's mask is drawn; one from an older request finishing late is dropped.
    if (!this.isNewest(generation)) return bitmap.close();
    const { image, pixels } = maskOverlay(bitmap, this.width, this.height);
    bitmap.close();
    this.maskCanvas.getContext('2d').putImageData(image, 0, 0);
    const shown = { generation, job: jobId, pixels, shownAt: null, ms: null, steps: null };
    this.state.mask = shown;
    this.state.masksShown.push({ generation, job: jobId });
    this.status.textContent = jobId === this.jobId ? 'this job\'s cut' : `preview ${generation} (job ${shortId(jobId)}): mask`;
    // On the screen at the next frame.
    requestAnimationFrame(() => {
      shown.shownAt = performance.now();
      if (!clock) return;
      clock.shown = shown.shownAt;
      shown.ms = Math.round(clock.shown - clock.changed);
      shown.steps = roundTripSteps(clock);
      this.state.roundTrips.push(shown.ms);
      if (this.isNewest(generation)) this.status.textContent += ` in ${shown.ms} ms`;
    });
  }

  clearMask(generation) {
    this.maskCanvas.getContext('2d').clearRect(0, 0, this.width, this.height);
    this.state.mask = { generation, job: null, pixels: null, shownAt: performance.now(), ms: null };
  }

  async showStrokes(jobId, generation, clock) {
    const blob = await this.api.blob(this.api.artifactPath(jobId, 'strokes.svg'));
    if (!this.isNewest(generation)) return;
    // Decoded aside, then shown if still the newest. An <img>: no script in the SVG can run.
    const url = URL.createObjectURL(blob);
    const decoded = new Image();
    decoded.src = url;
    await decoded.decode().catch(() => {});
    if (!this.isNewest(generation)) return URL.revokeObjectURL(url);
    this.clearStrokes();
    this.strokesImg.src = url;
    this.strokesUrl = url;
    const ms = clock ? Math.round(performance.now() - clock.changed) : null;
    this.state.strokes = { generation, job: jobId, shownAt: performance.now(), ms };
    this.strokesStatus.textContent = jobId === this.jobId ? '(this job\'s)' : `(preview ${generation}${ms === null ? '' : `, ${ms} ms`})`;
  }

  clearStrokes() {
    if (this.strokesUrl) URL.revokeObjectURL(this.strokesUrl);
    this.strokesUrl = null;
    this.strokesImg.removeAttribute('src');
    this.strokesStatus.textContent = '';
  }

  showProblem(e) {
    this.state.problem = e.problem ?? { detail: e.message };
    replace(this.notice, problemBox(e, { onClose: () => replace(this.notice) }));
  }

  // Painting -----------------------------------------------------------------------------------

  /** Reruns the newest preview with paint.preview false (once it has finished) and opens that job. */
  async paint() {
    if (this.painting) return;
    this.painting = true;
    this.paintButton.disabled = true;
    try {
      await this.paintNewest();
    } finally {
      this.painting = false;
    }
  }

  async paintNewest() {
    if (this.timer) {
      clearTimeout(this.timer);
      await this.preview();
    }
    for (;;) {
      const run = this.latest;
      if (!run) {
        this.status.textContent = 'nothing to paint: mark a box or scribbles first';
        return;
      }
      this.status.textContent = `preview ${run.generation}: waiting for it to finish before painting…`;
      const done = await run.done;
      if (this.disposed) return;
      if (run !== this.latest) continue; // the marks changed meanwhile: paint the newer preview
      if (done?.state !== 'succeeded') {
        this.showProblem({ problem: { title: 'Cannot paint', detail: `preview job ${shortId(run.id)} ${done?.state ?? 'stopped'}` } });
        return;
      }
      try {
        const form = new FormData();
        form.append('params', new Blob([JSON.stringify({ paint: { preview: false } })], { type: 'application/json' }));
        const job = await this.api.json(`/v1/jobs/${run.id}:rerun`, { method: 'POST', body: form });
        this.state.painting = job.id;
        this.navigate(`#/jobs/${job.id}`);
      } catch (e) {
        this.paintButton.disabled = false;
        this.showProblem(e);
      }
      return;
    }
  }
}

/**
 * Where a preview's round trip went, in ms: the debounce, the scribbles' PNG, the POST until its
 * 202, until the page heard the first stage start (queue, job start, WebSocket connect), until it
 * heard the mask's stage succeed, fetching and decoding mask.png, drawing it to the next frame.
 */
export function roundTripSteps(c) {
  const d = (a, b) => (typeof a === 'number' && typeof b === 'number' ? Math.round(b - a) : null);
  return {
    debounce: d(c.changed, c.fired), encode: d(c.fired, c.encoded), post: d(c.encoded, c.accepted),
    start: d(c.accepted, c.started), stages: d(c.started, c['mask.png']), fetch: d(c['mask.png'], c.fetched), draw: d(c.fetched, c.shown),
  };
}

/**
 * The mask as an overlay of the view's size: what it leaves out darkened, its edge drawn, what it
 * keeps clear; and the number of pixels it keeps.
 */
export function maskOverlay(bitmap, width, height) {
  const scratch = new OffscreenCanvas(width, height).getContext('2d', { willReadFrequently: true });
  scratch.drawImage(bitmap, 0, 0, width, height);
  const mask = scratch.getImageData(0, 0, width, height).data; // RGBA: R is the mask
  const image = new ImageData(width, height);
  const out = new Uint32Array(image.data.buffer); // one RGBA pixel per element, 0 = clear
  const outside = (i) => mask[i << 2] <= 127;
  let pixels = 0;
  for (let y = 0, i = 0; y < height; ++y) {
    for (let x = 0; x < width; ++x, ++i) {
      if (outside(i)) {
        out[i] = OUTSIDE;
        continue;
      }
      ++pixels;
      if ((x > 0 && outside(i - 1)) || (x < width - 1 && outside(i + 1)) || (y > 0 && outside(i - width)) || (y < height - 1 && outside(i + width))) out[i] = EDGE;
    }
  }
  return { image, pixels };
}
