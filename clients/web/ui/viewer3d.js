// The 3D replay of a painting session: the job's recording.glb played with three.js.
//
// Convention of the recording (written by the simulator): one animation named "session"; a node
// named "strokes" whose children "stroke_<i>" are scaled 0 → 1 (STEP) at the moment stroke i is
// painted; asset.extras.easel.strokes_executed = the number of strokes the arm executed. The
// counter "strokes painted: n / N" counts the stroke nodes shown at the current time.

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { h, replace } from './dom.js';

const SPEEDS = [0.25, 1, 4, 16];

export class RecordingViewer {
  /**
   * @param {HTMLElement} container
   * @param {object} state  published as window.__easel.viewer
   */
  constructor(container, state) {
    this.state = Object.assign(state, {
      loaded: false, error: null, duration: 0, time: 0, playing: false, painted: 0, total: 0,
      strokes: 0, frames: 0, gl: '',
    });
    this.speed = 1;
    this.time = 0;
    this.playing = false;

    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.renderer.setClearColor(0xf4f1ea);
    const gl = this.renderer.getContext();
    this.state.gl = gl.getParameter(gl.VERSION);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8672, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 2.0);
    sun.position.set(2, 4, 3);
    this.scene.add(sun);

    this.playButton = h('button', { class: 'primary', dataset: { role: 'play' }, onclick: () => (this.playing ? this.pause() : this.play()) }, 'Play');
    this.slider = h('input', { type: 'range', min: 0, max: 1, step: 0.001, value: 0, 'aria-label': 'time', dataset: { role: 'scrub' } });
    this.slider.addEventListener('input', () => {
      this.pause();
      this.seek(Number(this.slider.value));
    });
    this.clock = h('span', { class: 'mono small' }, '0.0 / 0.0 s');
    this.counter = h('span', { class: 'counter', dataset: { role: 'stroke-counter' } }, 'strokes painted: 0 / 0');
    const speed = h('select', { 'aria-label': 'speed' }, SPEEDS.map((s) => h('option', { value: s, selected: s === 1 }, `${s}×`)));
    speed.addEventListener('change', () => (this.speed = Number(speed.value)));
    this.message = h('div', { class: 'viewer-message muted' }, 'loading the recording…');
    this.stage = h('div', { class: 'viewer-stage' }, this.renderer.domElement, this.message);
    replace(container,
      this.stage,
      h('div', { class: 'viewer-controls' }, this.playButton,
        h('button', { onclick: () => { this.pause(); this.seek(this.duration ?? 0); }, dataset: { role: 'end' } }, 'End'),
        this.slider, this.clock, speed, this.counter));

    this.resizer = new ResizeObserver(() => this.resize());
    this.resizer.observe(this.stage);
    this.resize();
    this.last = performance.now();
    this.renderer.setAnimationLoop(() => this.frame());
  }

  resize() {
    const width = Math.max(1, this.stage.clientWidth);
    const height = Math.max(1, Math.round(Math.min(width * 0.6, window.innerHeight * 0.7)));
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  /** Parses a GLB; rejects with the loader's error (and shows it). */
  async load(arrayBuffer) {
    try {
      const gltf = await new GLTFLoader().parseAsync(arrayBuffer, '');
      this.show(gltf);
    } catch (e) {
      this.state.error = String(e?.message ?? e);
      this.message.textContent = `cannot show this recording: ${this.state.error}`;
      this.message.classList.add('error');
      throw e;
    }
  }

  show(gltf) {
    if (this.root) this.scene.remove(this.root);
    this.root = gltf.scene;
    this.scene.add(this.root);
    const strokes = this.root.getObjectByName('strokes');
    this.strokeNodes = strokes ? strokes.children.filter((c) => /^stroke_\d+$/.test(c.name)) : [];
    const declared = gltf.asset?.extras?.easel?.strokes_executed;
    this.total = Number.isInteger(declared) ? declared : this.strokeNodes.length;
    this.frameCamera();
    const clip = gltf.animations.find((a) => a.name === 'session') ?? gltf.animations[0] ?? null;
    this.mixer = new THREE.AnimationMixer(this.root);
    this.duration = clip ? clip.duration : 0;
    if (clip) {
      // The action stays paused: time is set by this viewer (play, scrub), never advanced by three.
      this.action = this.mixer.clipAction(clip);
      this.action.setLoop(THREE.LoopOnce, 1);
      this.action.clampWhenFinished = true;
      this.action.play();
      this.action.paused = true;
    }
    this.slider.max = String(this.duration || 1);
    this.message.textContent = clip ? '' : 'this recording has no animation';
    Object.assign(this.state, { loaded: true, error: null, duration: this.duration, total: this.total, strokes: this.strokeNodes.length, clip: clip?.name ?? null });
    this.seek(0);
  }

  frameCamera() {
    // Framed on the scene with every stroke shown, so the final painting is in view. The scales
    // are put back before the mixer binds: it only writes values that change, so a stroke left
    // shown here would stay shown.
    const saved = this.strokeNodes.map((n) => n.scale.clone());
    for (const n of this.strokeNodes) n.scale.set(1, 1, 1);
    this.root.updateMatrixWorld(true);
    // The painting and the arm, not the whole table, when the recording names them.
    const focus = ['arm', 'canvas', 'strokes'].map((n) => this.root.getObjectByName(n)).filter(Boolean);
    const box = new THREE.Box3();
    for (const node of focus.length ? focus : [this.root]) box.expandByObject(node);
    this.strokeNodes.forEach((n, i) => n.scale.copy(saved[i]));
    this.root.updateMatrixWorld(true);
    if (box.isEmpty()) return;
    const size = box.getSize(new THREE.Vector3());
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(size.x, size.y, size.z, 1e-3);
    this.camera.near = radius / 100;
    this.camera.far = radius * 100;
    this.camera.position.copy(centre).add(new THREE.Vector3(0.9, 0.8, 1.3).multiplyScalar(radius * 1.0));
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
  }

  play() {
    if (!this.mixer) return;
    if (this.time >= this.duration) this.seek(0);
    this.playing = true;
    this.state.playing = true;
    this.playButton.textContent = 'Pause';
  }

  pause() {
    this.playing = false;
    this.state.playing = false;
    this.playButton.textContent = 'Play';
  }

  seek(t) {
    this.time = Math.min(Math.max(0, t), this.duration || 0);
    if (this.mixer && this.action) {
      this.action.time = this.time;
      this.mixer.update(0);
    }
    const painted = this.strokeNodes?.filter((n) => Math.max(Math.abs(n.scale.x), Math.abs(n.scale.y), Math.abs(n.scale.z)) > 1e-3).length ?? 0;
    this.slider.value = String(this.time);
    this.clock.textContent = `${this.time.toFixed(1)} / ${(this.duration || 0).toFixed(1)} s`;
    this.counter.textContent = `strokes painted: ${painted} / ${this.total ?? 0}`;
    Object.assign(this.state, { time: this.time, painted });
  }

  frame() {
    const now = performance.now();
    const dt = (now - this.last) / 1000;
    this.last = now;
    if (this.playing) {
      this.seek(this.time + dt * this.speed);
      if (this.time >= this.duration) this.pause();
    }
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    this.state.frames += 1;
  }

  dispose() {
    this.renderer.setAnimationLoop(null);
    this.resizer.disconnect();
    this.controls.dispose();
    this.renderer.dispose();
    this.renderer.forceContextLoss?.();
  }
}
