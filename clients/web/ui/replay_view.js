// Replay a recording from a file (e.g. one that `easel run` wrote): the same 3D view a job shows.

import { h, replace } from './dom.js';

export function mountReplay(root, { easel }) {
  let viewer = null;
  let stopped = false;
  const holder = h('div', { class: 'viewer' });
  const input = h('input', { type: 'file', accept: '.glb,model/gltf-binary', id: 'replay-file', name: 'recording' });
  const status = h('div', { class: 'muted small' }, 'Choose or drop a recording.glb.');

  async function open(file) {
    if (!file) return;
    status.textContent = `${file.name}`;
    const { RecordingViewer } = await import('./viewer3d.js');
    if (stopped) return;
    viewer?.dispose();
    easel.viewer = {};
    viewer = new RecordingViewer(holder, easel.viewer);
    await viewer.load(await file.arrayBuffer()).catch(() => {});
  }

  input.addEventListener('change', () => open(input.files[0]));
  const drop = h('label', { class: 'drop wide', for: 'replay-file' }, h('span', { class: 'drop-label' }, 'Recording (.glb)'), status, input);
  drop.addEventListener('dragover', (e) => e.preventDefault());
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    open(e.dataTransfer?.files?.[0]);
  });
  replace(root, h('div', { class: 'view-head' }, h('h1', {}, 'Replay a recording')), drop, holder);
  return {
    unmount() {
      stopped = true;
      viewer?.dispose();
    },
  };
}
