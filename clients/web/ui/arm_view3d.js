// The tool in the robot's base frame (z up, mm), live: a marker at the latest position and the
// path of the recent ones, with the base's axes (x red, y green, z blue, 100 mm) and a 100 mm grid
// on the base plane. Drawn only when a position arrives (at most 10 Hz), not in a loop.

import * as THREE from 'three';

export class ArmView {
  constructor(container) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.renderer.setClearColor(0xf4f1ea);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 1, 100000);
    this.camera.up.set(0, 0, 1);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8672, 2.5));
    const axes = new THREE.AxesHelper(100);
    this.scene.add(axes);
    const grid = new THREE.GridHelper(1000, 10, 0xb9b2a3, 0xd9d3c6);
    grid.rotation.x = Math.PI / 2; // GridHelper lies in XZ; the base plane is XY.
    this.scene.add(grid);
    this.marker = new THREE.Mesh(new THREE.SphereGeometry(1, 20, 14), new THREE.MeshBasicMaterial({ color: 0xd9622b }));
    this.scene.add(this.marker);
    this.path = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x3b4a6b }));
    this.scene.add(this.path);
    this.bounds = new THREE.Box3(new THREE.Vector3(-100, -100, 0), new THREE.Vector3(100, 100, 100));
    container.replaceChildren(this.renderer.domElement);
    this.container = container;
    this.resize();
  }

  resize() {
    const width = Math.max(1, this.container.clientWidth || 320);
    const height = Math.round(width * 0.75);
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  /** @param {number[][]} trail  tool positions in mm, oldest first, the latest last */
  update(trail) {
    if (trail.length === 0) return;
    const latest = trail[trail.length - 1];
    this.marker.position.set(latest[0], latest[1], latest[2]);
    this.path.geometry.dispose();
    this.path.geometry = new THREE.BufferGeometry().setFromPoints(trail.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
    // The view widens when the tool leaves it and never narrows, so it does not jitter.
    const before = this.bounds.clone();
    for (const p of trail) this.bounds.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]));
    if (!before.equals(this.bounds) || !this.framed) this.frame();
    this.renderer.render(this.scene, this.camera);
  }

  frame() {
    const centre = this.bounds.getCenter(new THREE.Vector3());
    const size = this.bounds.getSize(new THREE.Vector3());
    const radius = Math.max(size.x, size.y, size.z, 100);
    this.camera.position.copy(centre).add(new THREE.Vector3(0.8, -1.1, 0.75).multiplyScalar(radius));
    // Unlit and sized to the view, so the marker reads at any scale.
    this.marker.scale.setScalar(radius / 35);
    this.camera.lookAt(centre);
    this.camera.near = radius / 100;
    this.camera.far = radius * 100;
    this.camera.updateProjectionMatrix();
    this.framed = true;
  }

  /** Where the marker is drawn, in mm (for tests). */
  markerMm() {
    return this.marker.position.toArray();
  }

  dispose() {
    this.path.geometry.dispose();
    this.renderer.dispose();
    this.renderer.forceContextLoss?.();
  }
}
