// Captures from the server's stereo camera (POST /v1/captures): take the empty scene and the scene
// with the object, see the pair, and submit a job from it (form fields capture and
// background_capture, with the parameters of the submit form). A server without a stereo camera,
// or a device that is absent or busy, answers with a problem whose reason is shown as it is.

import { h, replace } from './dom.js';
import { problemBox } from './widgets.js';

export class CapturesPanel {
  /**
   * @param {object} options
   * @param {import('./api.js').Api} options.api
   * @param {(form: FormData) => void} options.submit  sends a job form (adds the parameters)
   * @param {object} options.state  published as window.__easel.captures
   */
  constructor({ api, submit, state }) {
    this.api = api;
    this.submitForm = submit;
    this.state = Object.assign(state, { scene: null, background: null, problem: null, takes: 0 });
    this.takeScene = h('button', { type: 'button', dataset: { role: 'capture-scene' } }, 'Capture scene');
    this.takeBackground = h('button', { type: 'button', dataset: { role: 'capture-background' } }, 'Capture empty scene');
    this.submitButton = h('button', { type: 'button', class: 'primary', disabled: true, dataset: { role: 'capture-submit' } }, 'Submit job from capture');
    this.pair = h('div', { class: 'capture-pair', dataset: { role: 'capture-pair' } });
    this.status = h('div', { dataset: { role: 'capture-status' } });
    this.el = h('section', { class: 'panel captures-panel', dataset: { role: 'captures-panel' } },
      h('h2', {}, 'Capture from the stereo camera'),
      h('p', { class: 'muted small' }, 'The empty scene first (optional), then the scene with the object.'),
      h('div', { class: 'row' }, this.takeBackground, this.takeScene, this.submitButton),
      this.pair,
      this.status);
    this.takeScene.addEventListener('click', () => this.take(false));
    this.takeBackground.addEventListener('click', () => this.take(true));
    this.submitButton.addEventListener('click', () => {
      const form = new FormData();
      form.append('capture', this.state.scene.id);
      if (this.state.background) form.append('background_capture', this.state.background.id);
      this.submitForm(form);
    });
  }

  async take(background) {
    this.takeScene.disabled = this.takeBackground.disabled = true;
    this.state.takes += 1;
    replace(this.status, h('span', { class: 'muted' }, 'capturing…'));
    try {
      const capture = await this.api.json(`/v1/captures${background ? '?background=true' : ''}`, { method: 'POST' });
      this.state.problem = null;
      if (background) this.state.background = capture;
      else this.state.scene = capture;
      replace(this.status, h('span', { class: 'ok' }, `${background ? 'empty scene' : 'scene'} captured (${capture.width}×${capture.height})`));
      this.showPairs();
    } catch (e) {
      this.state.problem = e.problem ?? { detail: e.message };
      replace(this.status, problemBox(e));
    } finally {
      this.takeScene.disabled = this.takeBackground.disabled = false;
      this.submitButton.disabled = !this.state.scene;
    }
  }

  showPairs() {
    const figure = (capture, label) => (capture
      ? h('figure', { dataset: { capture: capture.id } },
        h('img', { src: capture.images.left, alt: `${label}, left`, dataset: { view: 'left' } }),
        h('img', { src: capture.images.right, alt: `${label}, right`, dataset: { view: 'right' } }),
        h('figcaption', { class: 'small muted' }, label))
      : null);
    replace(this.pair, figure(this.state.background, 'empty scene'), figure(this.state.scene, 'scene'));
  }
}
