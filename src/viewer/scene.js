// The three.js side: figures (joint spheres + bone cylinders), ground grid, camera and orbit
// controls. Positions come in as cm, Y up; three.js only draws them.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { BACKGROUND } from './colors.js';

const rgbColor = (rgb) => new THREE.Color().setRGB(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255, THREE.SRGBColorSpace);
const UP = new THREE.Vector3(0, 1, 0);
const GHOST_OPACITY = 0.35, GHOST_THICKNESS = 1.7;

class Figure {
  // parents[p]: the point a bone line runs to from point p (-1: none).
  constructor(parents, radius, jointRgb, boneRgb) {
    this.links = [];
    parents.forEach((q, p) => { if (q >= 0) this.links.push([p, q]); });
    // Joints unlit: their on-screen colour is exactly the legend's.
    this.jointMaterial = new THREE.MeshBasicMaterial();
    this.boneMaterial = new THREE.MeshLambertMaterial({ color: rgbColor(boneRgb) });
    this.joints = new THREE.InstancedMesh(new THREE.SphereGeometry(radius, 20, 14), this.jointMaterial, parents.length);
    this.bones = new THREE.InstancedMesh(new THREE.CylinderGeometry(radius * 0.45, radius * 0.45, 1, 10),
      this.boneMaterial, Math.max(this.links.length, 1));
    this.bones.count = this.links.length;
    // Bounds change every frame; the camera is fitted to the whole motion instead.
    this.joints.frustumCulled = this.bones.frustumCulled = false;
    this.setJointColors(parents.map(() => jointRgb));
    this.group = new THREE.Group();
    this.group.add(this.bones, this.joints);
    this.m = new THREE.Matrix4();
    this.q = new THREE.Quaternion();
    this.a = new THREE.Vector3();
    this.b = new THREE.Vector3();
    this.d = new THREE.Vector3();
    this.s = new THREE.Vector3();
    this.thickness = 1;
  }

  setJointColors(rgbs) {
    const c = new THREE.Color();
    rgbs.forEach((rgb, p) => this.joints.setColorAt(p, c.setRGB(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255, THREE.SRGBColorSpace)));
    this.joints.instanceColor.needsUpdate = true;
  }

  // A ghost is translucent and a little thicker, so that it still shows where it coincides
  // with an opaque figure.
  setGhost(ghost) {
    for (const mat of [this.jointMaterial, this.boneMaterial]) {
      mat.transparent = ghost;
      mat.opacity = ghost ? GHOST_OPACITY : 1;
      mat.depthWrite = !ghost;
      mat.needsUpdate = true;
    }
    this.thickness = ghost ? GHOST_THICKNESS : 1;
  }

  // pos: x y z per point from offset o; dx shifts the whole figure along x.
  update(pos, o, dx) {
    const { m, q, a, b, d, s } = this;
    const t = this.thickness;
    q.identity();
    s.set(t, t, t);
    for (let p = 0; p < this.joints.count; ++p) {
      a.set(pos[o + p * 3] + dx, pos[o + p * 3 + 1], pos[o + p * 3 + 2]);
      this.joints.setMatrixAt(p, m.compose(a, q, s));
    }
    this.links.forEach(([p, r], i) => {
      a.set(pos[o + p * 3] + dx, pos[o + p * 3 + 1], pos[o + p * 3 + 2]);
      b.set(pos[o + r * 3] + dx, pos[o + r * 3 + 1], pos[o + r * 3 + 2]);
      const length = a.distanceTo(b);
      if (length < 1e-9) {
        s.set(0, 0, 0);
      } else {
        q.setFromUnitVectors(UP, d.subVectors(b, a).divideScalar(length));
        s.set(t, length, t);
      }
      this.bones.setMatrixAt(i, m.compose(a.add(b).multiplyScalar(0.5), q, s));
    });
    this.joints.instanceMatrix.needsUpdate = true;
    this.bones.instanceMatrix.needsUpdate = true;
  }
}

export class View {
  // box: { min: [x,y,z], max: [x,y,z] } in cm, of everything drawn over the whole motion.
  constructor(container, { box, floorY, radius }) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = rgbColor(BACKGROUND);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, 2, 1.5);
    this.scene.add(sun);

    // Joints reach a radius beyond their centres.
    const min = new THREE.Vector3(...box.min).subScalar(radius * 2), max = new THREE.Vector3(...box.max).addScalar(radius * 2);
    this.addGrid(min, max, floorY);
    this.camera = new THREE.PerspectiveCamera(40, 1, 1, 10);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());
    this.fit(min, max);
    new ResizeObserver(() => { this.resize(); this.render(); }).observe(container);
  }

  addGrid(min, max, floorY) {
    const cell = 50;
    const size = Math.ceil((Math.max(max.x - min.x, max.z - min.z) + 200) / (2 * cell)) * 2 * cell;
    const grid = new THREE.GridHelper(size, size / cell, 0x6b7280, 0x3a4048);
    grid.position.set(Math.round((min.x + max.x) / 2 / cell) * cell, floorY, Math.round((min.z + max.z) / 2 / cell) * cell);
    this.scene.add(grid);
  }

  // Camera on a front-right diagonal looking at the box's centre, just far enough back for
  // all eight corners to be in view.
  fit(min, max) {
    this.resize();
    const center = min.clone().add(max).multiplyScalar(0.5);
    const cam = this.camera, right = new THREE.Vector3(), up = new THREE.Vector3(), back = new THREE.Vector3();
    cam.position.copy(center).add(new THREE.Vector3(0.45, 0.3, 1).normalize());
    cam.lookAt(center);
    cam.updateMatrixWorld();
    cam.matrixWorld.extractBasis(right, up, back);
    const tanV = Math.tan(THREE.MathUtils.degToRad(cam.fov / 2)), tanH = tanV * cam.aspect;
    let distance = 0;
    for (let i = 0; i < 8; ++i) {
      const p = new THREE.Vector3(i & 1 ? max.x : min.x, i & 2 ? max.y : min.y, i & 4 ? max.z : min.z).sub(center);
      const z = p.dot(back);
      distance = Math.max(distance, z + Math.abs(p.dot(right)) / tanH, z + Math.abs(p.dot(up)) / tanV);
    }
    distance *= 1.08;
    cam.near = distance / 100;
    cam.far = distance * 20;
    cam.position.copy(center).addScaledVector(back, distance);
    cam.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
  }

  resize() {
    const w = Math.max(this.container.clientWidth, 1), h = Math.max(this.container.clientHeight, 1);
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  addFigure(parents, radius, jointRgb, boneRgb) {
    const figure = new Figure(parents, radius, jointRgb, boneRgb);
    this.scene.add(figure.group);
    return figure;
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}
