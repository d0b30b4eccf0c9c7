// The arm while a job runs: the WebSocket's `arm` events (latest wins, at most 10 Hz) shown as
// numbers — state, stroke n of N, joints in degrees, tool position and rotation in the robot's base
// frame, contact force — and as a marker with its recent path in a small 3D view of the base frame.
//
// Event shape: {"seq", "job", "time", "type": "arm", "state", "stroke", "strokes_done",
// "strokes_total", "joints": [rad], "tool_mm": [x, y, z], "tool_rotation": [rx, ry, rz],
// "force_n"}. A field that is missing or not a number shows "—"; nothing in an event can throw.

import { h, replace } from './dom.js';

const TRAIL_POINTS = 600;

const finite = (v) => typeof v === 'number' && Number.isFinite(v);
const vector = (v, n) => (Array.isArray(v) && (n === undefined || v.length === n) && v.every(finite) ? v : null);
const fixed = (v, digits) => (finite(v) ? v.toFixed(digits) : '—');

export class ArmPanel {
  /** @param {object} state  published as window.__easel.job.arm */
  constructor(state) {
    this.state = Object.assign(state, {
      updates: 0, seq: null, state: null, stroke: null, strokesDone: null, strokesTotal: null,
      jointsDeg: [], toolMm: null, toolRotation: null, forceN: null, time: null, final: false, marker: null,
    });
    this.fields = {
      state: h('span', { class: 'badge', dataset: { role: 'arm-state' } }),
      stroke: h('span', { class: 'counter', dataset: { role: 'arm-stroke' } }),
      force: h('span', { class: 'mono', dataset: { role: 'arm-force' } }),
      tool: h('span', { class: 'mono', dataset: { role: 'arm-tool' } }),
      rotation: h('span', { class: 'mono', dataset: { role: 'arm-rotation' } }),
      time: h('span', { class: 'muted small', dataset: { role: 'arm-time' } }),
    };
    this.bar = h('progress', { max: 1, value: 0, class: 'arm-progress', 'aria-label': 'strokes done' });
    this.joints = h('table', { class: 'arm-joints mono', dataset: { role: 'arm-joints' } });
    this.stage = h('div', { class: 'arm-stage', dataset: { role: 'arm-3d' } });
    this.el = h('section', { class: 'panel arm-panel', hidden: true, dataset: { role: 'arm-panel' } },
      h('h2', {}, 'Arm'),
      h('div', { class: 'arm-layout' },
        h('div', { class: 'arm-numbers' },
          h('div', { class: 'arm-row' }, this.fields.state, this.fields.stroke, this.fields.time),
          this.bar,
          h('dl', { class: 'arm-values' },
            h('dt', {}, 'tool (base frame)'), h('dd', {}, this.fields.tool),
            h('dt', {}, 'rotation vector'), h('dd', {}, this.fields.rotation),
            h('dt', {}, 'contact force'), h('dd', {}, this.fields.force)),
          this.joints),
        this.stage));
    this.trail = [];
    this.view = null;
    this.viewLoading = false;
  }

  /** One `arm` event; older ones than the newest shown are dropped (latest wins). */
  update(e) {
    if (this.disposed || !e || typeof e !== 'object') return;
    if (finite(e.seq) && finite(this.state.seq) && e.seq < this.state.seq) return;
    const joints = vector(e.joints) ?? [];
    const tool = vector(e.tool_mm, 3);
    Object.assign(this.state, {
      updates: this.state.updates + 1,
      seq: finite(e.seq) ? e.seq : this.state.seq,
      state: typeof e.state === 'string' ? e.state : null,
      stroke: Number.isInteger(e.stroke) ? e.stroke : null,
      strokesDone: Number.isInteger(e.strokes_done) ? e.strokes_done : null,
      strokesTotal: Number.isInteger(e.strokes_total) ? e.strokes_total : null,
      jointsDeg: joints.map((r) => (r * 180) / Math.PI),
      toolMm: tool,
      toolRotation: vector(e.tool_rotation, 3),
      forceN: finite(e.force_n) ? e.force_n : null,
      time: typeof e.time === 'string' ? e.time : null,
      final: false,
    });
    this.el.hidden = false;
    this.render();
    if (tool) {
      this.trail.push(tool);
      if (this.trail.length > TRAIL_POINTS) this.trail.shift();
      this.showMarker();
    }
  }

  /** The job is over: keep the last state, say it is the last one. */
  settle(jobState) {
    if (this.state.updates === 0) return;
    this.state.final = true;
    this.fields.time.textContent = `last state before the job ${jobState}`;
  }

  render() {
    const s = this.state;
    this.fields.state.textContent = s.state ?? 'unknown';
    this.fields.state.className = `badge arm-${s.state ?? 'unknown'}`;
    const total = s.strokesTotal;
    this.fields.stroke.textContent = `stroke ${s.stroke ?? '—'} of ${total ?? '—'} · ${s.strokesDone ?? '—'} done`;
    this.bar.value = total > 0 && s.strokesDone !== null ? Math.min(1, s.strokesDone / total) : 0;
    this.fields.time.textContent = s.time ? `at ${s.time.slice(11, 22)}` : '';
    this.fields.tool.textContent = s.toolMm ? `x ${fixed(s.toolMm[0], 1)}  y ${fixed(s.toolMm[1], 1)}  z ${fixed(s.toolMm[2], 1)} mm` : '—';
    this.fields.rotation.textContent = s.toolRotation ? `${s.toolRotation.map((v) => fixed(v, 3)).join('  ')} rad` : '—';
    this.fields.force.textContent = s.forceN !== null ? `${fixed(s.forceN, 2)} N` : '—';
    replace(this.joints,
      h('tr', {}, s.jointsDeg.map((_, i) => h('th', {}, `J${i + 1}`))),
      h('tr', {}, s.jointsDeg.map((d) => h('td', {}, `${fixed(d, 1)}°`))));
  }

  showMarker() {
    if (this.view) {
      this.view.update(this.trail);
      this.state.marker = this.view.markerMm();
      return;
    }
    if (this.viewLoading) return;
    this.viewLoading = true;
    // three.js only when an arm reports a position; without node_modules the numbers still show.
    import('./arm_view3d.js')
      .then(({ ArmView }) => {
        if (this.disposed) return;
        this.view = new ArmView(this.stage);
        this.view.update(this.trail);
        this.state.marker = this.view.markerMm();
      })
      .catch((e) => replace(this.stage, h('div', { class: 'muted small' }, `no 3D view: ${e.message}`)));
  }

  dispose() {
    this.disposed = true;
    this.view?.dispose();
  }
}
