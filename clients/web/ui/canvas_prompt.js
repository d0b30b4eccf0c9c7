// The prompt of a job in state awaiting-canvas: its arm has no canvas camera, so after a painted
// round the job waits for a photo of the canvas (POST /v1/jobs/{id}/canvas). A file input sends
// the photo as it is; the server's refusal (no markers — it says which it saw —, too small, not an
// image, the job no longer waiting) is shown with its reason, and the prompt stays for another try.

import { h, replace } from './dom.js';

export class CanvasPrompt {
  /**
   * @param {object} options
   * @param {import('./api.js').Api} options.api
   * @param {string} options.jobId
   * @param {object} options.state  published as window.__easel.job.canvasPrompt
   */
  constructor({ api, jobId, state }) {
    this.api = api;
    this.jobId = jobId;
    this.state = Object.assign(state, { visible: false, round: null, message: null, uploads: 0, accepted: 0, problem: null });
    this.message = h('p', { dataset: { role: 'canvas-message' } });
    this.input = h('input', { type: 'file', accept: 'image/png,image/jpeg', dataset: { role: 'canvas-file' } });
    this.result = h('div', { dataset: { role: 'canvas-result' } });
    this.el = h('section', { class: 'panel canvas-prompt', hidden: true, dataset: { role: 'canvas-prompt' } },
      h('h2', {}, 'Photo of the canvas needed'),
      this.message,
      h('label', {}, 'Photo (PNG or JPEG, markers 0–3 visible) ', this.input),
      this.result);
    this.input.addEventListener('change', () => this.send());
  }

  /** A canvas-requested event (or a job found in awaiting-canvas). */
  request(round, message) {
    Object.assign(this.state, { visible: true, round: round ?? this.state.round, message: message ?? this.state.message });
    this.message.textContent = this.state.message || `post a photo of the canvas to POST /v1/jobs/${this.jobId}/canvas; markers 0–3 must be visible`;
    this.el.hidden = false;
  }

  /** The job left awaiting-canvas (photo taken, paused, finished). */
  hide() {
    this.state.visible = false;
    this.el.hidden = true;
    this.input.value = '';
  }

  async send() {
    const file = this.input.files?.[0];
    if (!file) return;
    this.state.uploads += 1;
    replace(this.result, h('span', { class: 'muted' }, 'sending…'));
    try {
      const answer = await this.api.json(`/v1/jobs/${this.jobId}/canvas`, {
        method: 'POST',
        headers: { 'Content-Type': file.type || 'application/octet-stream' },
        body: file,
      });
      this.state.accepted += 1;
      this.state.problem = null;
      replace(this.result, h('span', { class: 'ok', dataset: { role: 'canvas-accepted' } },
        `photo located (marker reprojection ${Number(answer.reprojection_rms_px).toFixed(2)} px); the job goes on`));
    } catch (e) {
      this.state.problem = e.problem ?? { detail: e.message };
      replace(this.result, h('div', { class: 'problem', dataset: { role: 'canvas-problem' } },
        h('strong', {}, this.state.problem.title || 'refused'), ' ', this.state.problem.detail || e.message));
    } finally {
      this.input.value = '';
    }
  }
}
