// One job: its live canvas first, then the stage timeline, progress with ETA, the controls, the
// cut editor once the job has finished with a view, the 3D replay when the job recorded one, every
// artifact, and the log. Live through the job's
// WebSocket (reconnecting with ?since=), with HTTP polling for the ETA and as a fallback.

import { ArmPanel } from './arm_panel.js';
import { CanvasPrompt } from './canvas_prompt.js';
import { CutEditor } from './cut_editor.js';
import { fingerprint, formatSeconds, h, replace, shortId, timeAgo } from './dom.js';
import { EventType } from './event_types.js';
import { EventStream } from './events.js';
import { Gallery } from './gallery.js';
import { ObjectUrls } from './thumbs.js';
import { Timeline } from './timeline.js';
import { isTerminal, problemBox, stateBadge } from './widgets.js';

const FINAL_PICTURES = ['canvas.png', 'reduced.png', 'view.png', 'left.png'];

export function mountJob(root, { api, easel, setConnection, navigate }, id) {
  const urls = new ObjectUrls(api);
  const timeline = new Timeline();
  const state = {
    id, state: null, stage: '', stageIndex: 0, stageCount: 0, progress: 0, eta: null,
    artifacts: [], lastSeq: null, snapshots: 0, snapshotFingerprints: [], canvasSource: null,
    ws: { state: 'closed', reconnects: 0 }, log: [], problem: null, timeline: [], arm: {}, ignored: [],
  };
  easel.job = state;
  easel.gallery = {};
  const gallery = new Gallery(api, id, urls, easel.gallery, { onGlb: () => viewerHolder.scrollIntoView({ behavior: 'smooth' }) });

  let job = null;
  let stream = null;
  let pollTimer = null;
  let stopped = false;
  let viewer = null;
  let viewerLoading = false;

  // Layout: pictures first.
  const title = h('h1', {}, 'Job ', h('span', { class: 'mono' }, shortId(id)));
  const badge = h('span');
  const meta = h('span', { class: 'muted small' });
  const buttons = {
    pause: h('button', { dataset: { action: 'pause' } }, 'Pause'),
    resume: h('button', { dataset: { action: 'resume' } }, 'Resume'),
    cancel: h('button', { class: 'danger', dataset: { action: 'cancel' } }, 'Cancel'),
  };
  const notice = h('div', { class: 'notice' });
  const jobError = h('div');
  const jobAlarm = h('div');
  const jobNothing = h('div');
  const bar = h('progress', { max: 1, value: 0, class: 'job-progress', 'aria-label': 'job progress' });
  const progressText = h('span', { class: 'progress-text', dataset: { role: 'progress-text' } });
  const etaText = h('span', { class: 'muted', dataset: { role: 'eta' } });
  const canvas = h('canvas', { class: 'live-canvas', width: 640, height: 480, dataset: { role: 'live-canvas' } });
  const canvasLabel = h('div', { class: 'muted small canvas-label' }, 'waiting for the first picture…');
  const viewerHolder = h('section', { class: 'panel viewer-panel', hidden: true }, h('h2', {}, '3D replay'), h('div', { class: 'viewer' }));
  const logList = h('ol', { class: 'log' });
  const armPanel = new ArmPanel(state.arm);
  state.canvasPrompt = {};
  const canvasPrompt = new CanvasPrompt({ api, jobId: id, state: state.canvasPrompt });
  state.editor = {};
  const editor = new CutEditor({ api, jobId: id, state: state.editor, navigate });

  replace(root,
    h('div', { class: 'view-head' }, title, badge, meta, h('span', { class: 'spacer' }), buttons.pause, buttons.resume, buttons.cancel),
    notice,
    jobAlarm,
    jobError,
    jobNothing,
    canvasPrompt.el,
    h('div', { class: 'progress-row' }, bar, progressText, etaText),
    h('div', { class: 'job-layout' },
      h('section', { class: 'panel canvas-panel' }, h('h2', {}, 'Canvas'), h('div', { class: 'canvas-frame' }, canvas), canvasLabel),
      h('section', { class: 'panel' }, h('h2', {}, 'Stages'), timeline.el)),
    editor.el,
    armPanel.el,
    viewerHolder,
    h('section', { class: 'panel' }, h('h2', {}, 'Artifacts'), gallery.el),
    h('section', { class: 'panel' }, h('details', {}, h('summary', {}, 'Log'), logList)));

  for (const [verb, button] of Object.entries(buttons)) {
    button.addEventListener('click', async () => {
      button.disabled = true;
      try {
        apply(await api.act(id, verb));
        replace(notice);
      } catch (e) {
        showProblem(e);
      } finally {
        if (job) apply(job);
        else button.disabled = false;
      }
    });
  }

  function showProblem(e) {
    state.problem = e.problem ?? { detail: e.message };
    replace(notice, problemBox(e, { onClose: () => replace(notice) }));
  }

  function log(level, message, time) {
    state.log.push({ level, message });
    if (state.log.length > 300) state.log.shift();
    logList.append(h('li', { class: `log-${level}` }, h('span', { class: 'muted mono' }, (time || '').slice(11, 19)), ' ', message));
    if (logList.children.length > 300) logList.firstChild.remove();
  }

  function publishTimeline() {
    state.timeline = timeline.snapshot();
    gallery.setStageOrder(timeline.stages.map((s) => s.name));
  }

  function renderProgress() {
    bar.value = job?.progress ?? 0;
    const pct = Math.round(100 * (job?.progress ?? 0));
    const where = job?.stage_count ? `${job.stage} · stage ${job.stage_index + 1} of ${job.stage_count}` : '';
    progressText.textContent = `${pct} %${where ? ` · ${where}` : ''}`;
    etaText.textContent = job && !isTerminal(job.state) && job.eta_seconds !== undefined && job.eta_seconds !== null ? `about ${formatSeconds(job.eta_seconds)} left` : '';
    Object.assign(state, { progress: job?.progress ?? 0, eta: job?.eta_seconds ?? null });
  }

  /** A fresh job from HTTP (GET or an action's answer). */
  function apply(j) {
    const wasTerminal = job && isTerminal(job.state);
    // A finished job never changes again: an HTTP answer sent before the last event is stale.
    if (wasTerminal && !isTerminal(j.state ?? job.state)) return;
    job = { ...job, ...j };
    // A whole job from HTTP without an ETA has none any more; an event's partial update keeps it.
    if ('id' in j && !('eta_seconds' in j)) delete job.eta_seconds;
    Object.assign(state, { state: job.state, stage: job.stage, stageIndex: job.stage_index, stageCount: job.stage_count, artifacts: [...job.artifacts] });
    replace(badge, stateBadge(job.state));
    replace(meta, `created ${timeAgo(job.created)}`,
      job.parent ? [' · rerun of ', h('a', { href: `#/jobs/${job.parent}`, class: 'mono', dataset: { role: 'job-parent' } }, shortId(job.parent))] : null,
      // Servers sharing a job store: which one runs it (docs/fleet.md).
      job.node ? [' · on ', h('span', { class: 'mono', dataset: { role: 'job-node' } }, job.node)] : null);
    for (const [verb, button] of Object.entries(buttons)) {
      // An interrupted job may still be resumable; the server decides (and says why not).
      button.disabled = isTerminal(job.state) && !(verb === 'resume' && job.state === 'interrupted');
    }
    if (job.error) replace(jobError, h('div', { class: `problem ${job.state === 'failed' ? '' : 'soft'}`, dataset: { role: 'job-error' } }, h('strong', {}, job.state), ' ', job.error));
    else replace(jobError);
    // The arm's controller never confirmed the arm at rest: a person must look at it, before anything else.
    if (job.alarm) replace(jobAlarm, h('div', { class: 'problem alarm', role: 'alert', dataset: { role: 'job-alarm' } }, h('strong', {}, 'Check the arm'), ' ', job.alarm));
    else replace(jobAlarm);
    // Succeeded, but the canvas stayed blank: said as plainly as a failure, with the reason.
    if (job.nothing_painted) replace(jobNothing, h('div', { class: 'problem', dataset: { role: 'job-nothing-painted' } }, h('strong', {}, 'Nothing was painted'), ' ', job.nothing_painted));
    else replace(jobNothing);
    gallery.add(job.artifacts);
    renderProgress();
    maybeShowRecording();
    if (job.state === 'awaiting-canvas') canvasPrompt.request();
    else canvasPrompt.hide();
    if (isTerminal(job.state) && !wasTerminal) finish();
    // A finished job's cut can be corrected (a rerun starts from a finished job).
    if (isTerminal(job.state) && job.artifacts.includes('view.png')) editor.open(job);
  }

  async function loadManifest() {
    if (!job || job.stage_count === 0) return;
    try {
      const manifest = await api.json(api.artifactPath(id, 'manifest.json'));
      if (stopped) return;
      const records = manifest.stages ?? [];
      timeline.setFromManifest(records);
      const stageOf = {};
      for (const r of records) for (const a of r.artifacts ?? []) stageOf[a] = r.name;
      gallery.assign(stageOf);
      publishTimeline();
    } catch (e) {
      log('warning', `manifest: ${e.message}`);
    }
  }

  async function drawPng(bytes, source) {
    const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
    if (canvas.width !== bitmap.width || canvas.height !== bitmap.height) {
      canvas.width = bitmap.width;
      canvas.height = bitmap.height;
    }
    canvas.getContext('2d').drawImage(bitmap, 0, 0);
    canvas.dataset.drawn = '';
    bitmap.close();
    state.canvasSource = source;
  }

  async function onSnapshot(event, png) {
    const bytes = new Uint8Array(png);
    state.snapshots += 1;
    state.snapshotFingerprints.push(fingerprint(bytes));
    if (state.snapshotFingerprints.length > 50) state.snapshotFingerprints.shift();
    await drawPng(bytes, `snapshot:${event.seq}`);
    canvasLabel.textContent = `live · ${event.stage} · frame ${state.snapshots} · ${event.width}×${event.height}`;
  }

  function onEvent(e) {
    state.lastSeq = stream?.lastSeq ?? state.lastSeq;
    if (!job) return;
    switch (e.type) {
      case EventType.stage: {
        timeline.onStageEvent(e);
        publishTimeline();
        const finished = e.status === 'succeeded' || e.status === 'skipped';
        job.stage = e.stage;
        job.stage_index = e.index;
        job.stage_count = e.count;
        job.progress = Math.max(0, Math.min(1, (e.index + (finished ? 1 : 0)) / Math.max(1, e.count)));
        if (job.state === 'queued') job.state = 'running';
        if (e.artifacts?.length) {
          for (const a of e.artifacts) if (!job.artifacts.includes(a)) job.artifacts.push(a);
          gallery.add(e.artifacts, e.stage, { rewritten: true });
          maybeShowRecording();
        }
        if (e.index === 0 && e.status === 'running') loadManifest();
        if (e.status === 'failed') log('error', `${e.stage} failed: ${e.message}`, e.time);
        else if (e.status !== 'running') log('info', `${e.stage} ${e.status}${e.message ? ` (${e.message})` : ''}`, e.time);
        apply(job);
        break;
      }
      case EventType.progress:
        timeline.onProgress(e);
        job.progress = e.job_progress;
        renderProgress();
        break;
      case EventType.log:
        log(e.level, e.message, e.time);
        break;
      case EventType.job:
        log(e.state === 'failed' ? 'error' : 'info', `job ${e.state}${e.error ? `: ${e.error}` : ''}`, e.time);
        if (e.alarm) log('error', `arm alarm: ${e.alarm}`, e.time);
        if (e.nothing_painted) log('warning', `nothing was painted: ${e.nothing_painted}`, e.time);
        apply({ state: e.state, error: e.error || job.error, alarm: e.alarm || job.alarm, nothing_painted: e.nothing_painted || job.nothing_painted });
        break;
      case EventType.resync:
        log('warning', `resynchronising (${e.reason})`, e.time);
        refresh().then(loadManifest);
        break;
      case EventType.arm:
        armPanel.update(e);
        break;
      case EventType.canvasRequested:
        log('info', e.message, e.time);
        canvasPrompt.request(e.round, e.message);
        break;
      case EventType.canvasReceived:
        log('info', `canvas photo for round ${e.round} taken (${e.width}×${e.height})`, e.time);
        break;
      default:
        // A newer server's event type: counted for the curious, otherwise ignored.
        if (state.ignored.length < 20 && !state.ignored.includes(String(e.type))) state.ignored.push(String(e.type));
        break;
    }
  }

  function maybeShowRecording() {
    if (viewer || viewerLoading || !job?.artifacts.includes('recording.glb')) return;
    viewerLoading = true;
    viewerHolder.hidden = false;
    easel.viewer = {};
    Promise.all([import('./viewer3d.js'), api.arrayBuffer(api.artifactPath(id, 'recording.glb'))])
      .then(async ([{ RecordingViewer }, bytes]) => {
        if (stopped) return;
        viewer = new RecordingViewer(viewerHolder.querySelector('.viewer'), easel.viewer);
        await viewer.load(bytes);
      })
      .catch((e) => log('error', `3D replay: ${e.message}`));
  }

  async function showFinalPicture() {
    if (state.snapshots > 0 && !job.artifacts.includes('canvas.png')) return;
    const name = FINAL_PICTURES.find((n) => job.artifacts.includes(n));
    if (!name) {
      canvasLabel.textContent = 'no picture';
      return;
    }
    try {
      const bytes = await api.arrayBuffer(api.artifactPath(id, name));
      if (stopped) return;
      await drawPng(new Uint8Array(bytes), name);
      canvasLabel.textContent = name === 'canvas.png' ? 'the painted canvas' : `${name} (no painted canvas in this job)`;
    } catch (e) {
      canvasLabel.textContent = e.message;
    }
  }

  function finish() {
    timeline.settle(job.state);
    armPanel.settle(job.state);
    publishTimeline();
    stream?.stop();
    stream = null;
    clearTimeout(pollTimer);
    loadManifest();
    showFinalPicture();
    setConnection(null);
  }

  let unreachable = false;
  async function refresh() {
    try {
      apply(await api.job(id));
      if (unreachable) replace(notice);
      unreachable = false;
    } catch (e) {
      if (!e.problem) {
        // No answer at all (the server is down or restarting): the stream and the poll keep trying.
        unreachable = true;
        replace(notice, h('div', { class: 'problem soft', dataset: { role: 'unreachable' } }, 'The server cannot be reached; retrying…'));
        return;
      }
      if (e.status === 404) {
        stopped = true;
        stream?.stop();
      }
      showProblem(e);
    }
  }

  let rewinding = false;
  async function afterReconnect() {
    await refresh();
    await loadManifest();
    if (stream && job && typeof job.last_seq === 'number' && stream.lastSeq !== null && job.last_seq < stream.lastSeq) {
      log('warning', `the server restarted behind seq ${stream.lastSeq}; resuming from ${job.last_seq}`);
      rewinding = true;
      stream.rewind(job.last_seq);
    }
  }

  async function poll() {
    await refresh();
    if (!stopped && job && !isTerminal(job.state)) pollTimer = setTimeout(poll, 2000);
  }

  (async () => {
    timeline.setPlanned(['ingest', ...(easel.bootstrap.stages ?? [])]);
    await refresh();
    if (stopped || !job) return;
    await loadManifest();
    publishTimeline();
    if (isTerminal(job.state)) return;
    stream = new EventStream(api, id, {
      since: job.last_seq,
      onEvent,
      onSnapshot: (e, png) => onSnapshot(e, png).catch((err) => log('warning', `snapshot: ${err.message}`)),
      onState: (s) => {
        state.ws = { state: s, reconnects: stream?.reconnects ?? 0 };
        setConnection(s);
        // Back after a drop: what happened meanwhile may include a restart; read the job again.
        if (s === 'open' && stream?.reconnects > 0) {
          if (rewinding) rewinding = false;
          else afterReconnect();
        }
      },
    });
    stream.start();
    pollTimer = setTimeout(poll, 2000);
  })();

  return {
    unmount() {
      stopped = true;
      stream?.stop();
      clearTimeout(pollTimer);
      timeline.dispose();
      gallery.dispose();
      viewer?.dispose();
      armPanel.dispose();
      editor.dispose();
      urls.clear();
    },
  };
}
