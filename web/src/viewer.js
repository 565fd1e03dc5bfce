// The 3D view: one WebGL canvas showing the input and the output side by side
// (scissored halves under one camera, so both move together) or either alone.
// It renders on demand, not in a loop, so an idle page costs nothing. Two
// shadings: 'angles' draws each side's triangle soup coloured by angle class,
// 'material' draws each side's loaded scene with its own base colour, texture
// and vertex colours (web/src/appearance.js); both under the same camera.
import { BufferGeometry, Color, Float32BufferAttribute, Mesh, PerspectiveCamera, Scene, Uint8BufferAttribute, Vector3, WebGLRenderer } from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { aimHeadlight, disposeScene, materialScene } from './appearance.js';
import { meshMaterial } from './shading.js';

export const BACKGROUND = [244, 244, 240];

export class Viewer {
  constructor(canvas) {
    this.canvas = canvas;
    // preserveDrawingBuffer: the picture stays readable (saving it, the page test).
    this.renderer = new WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(new Color(`rgb(${BACKGROUND.join(',')})`), 1);
    this.renderer.setScissorTest(true);
    this.camera = new PerspectiveCamera(35, 1, 0.01, 100);
    this.camera.position.set(0, 0, 4);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => this.render());
    this.material = meshMaterial();
    this.scenes = { input: new Scene(), output: new Scene() };
    this.materialScenes = { input: null, output: null };
    this.mode = 'both';
    this.shading = 'angles';
    new ResizeObserver(() => this.resize()).observe(canvas.parentElement);
    this.resize();
  }

  // soup: Float32Array of 9 floats per triangle; colours: Uint8Array of 3 per
  // vertex; object: the file's scene as loaded (for the material view), if any.
  show(side, soup, colours, object = null) {
    if (this.materialScenes[side]) disposeScene(this.materialScenes[side]);
    this.materialScenes[side] = object ? materialScene(object) : null;
    const scene = this.scenes[side];
    for (const old of [...scene.children]) {
      old.geometry.dispose();
      scene.remove(old);
    }
    if (soup) {
      const geometry = new BufferGeometry();
      geometry.setAttribute('position', new Float32BufferAttribute(soup, 3));
      geometry.setAttribute('color', new Uint8BufferAttribute(colours, 3, true));
      geometry.computeBoundingSphere();
      scene.add(new Mesh(geometry, this.material));
    }
    this.render();
  }

  recolour(side, colours) {
    const mesh = this.scenes[side].children[0];
    if (!mesh) return;
    const attr = mesh.geometry.getAttribute('color');
    attr.array.set(colours);
    attr.needsUpdate = true;
    this.render();
  }

  // Points the camera at the mesh of `side` (the input: the output lies on it).
  frame(side) {
    const sphere = this.scenes[side].children[0]?.geometry.boundingSphere;
    if (!sphere || !(sphere.radius > 0)) return;
    const distance = sphere.radius / Math.sin((this.camera.fov * Math.PI) / 360);
    this.controls.target.copy(sphere.center);
    const dir = new Vector3(0.6, 0.35, 1).normalize();
    this.camera.position.copy(sphere.center).addScaledVector(dir, distance * 1.1);
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.render();
  }

  setMode(mode) {
    this.mode = mode;
    this.resize();
  }

  // 'angles' or 'material'.
  setShading(shading) {
    this.shading = shading;
    this.render();
  }

  // The Scene the material view draws for `side` (null when none is loaded).
  materialScene(side) {
    return this.materialScenes[side];
  }

  setWireframe(on) {
    this.material.uniforms.wireframe.value = on ? 1 : 0;
    this.render();
  }

  resize() {
    const box = this.canvas.parentElement;
    this.renderer.setSize(box.clientWidth, box.clientHeight, false);
    this.render();
  }

  viewports() {
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    if (this.mode !== 'both') return [[this.mode, 0, w]];
    // Halves of one width (an odd middle column stays background), so the two
    // sides are the same picture frame pixel for pixel.
    const half = Math.floor(w / 2);
    return [['input', 0, half], ['output', w - half, half]];
  }

  render() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      const h = this.canvas.clientHeight;
      this.renderer.setScissor(0, 0, this.canvas.clientWidth, h);
      this.renderer.clear();
      for (const [side, x, w] of this.viewports()) {
        if (w <= 0 || h <= 0) continue;
        this.camera.aspect = w / h;
        this.camera.updateProjectionMatrix();
        this.renderer.setViewport(x, 0, w, h);
        this.renderer.setScissor(x, 0, w, h);
        const scene = this.shading === 'material' ? this.materialScenes[side] : this.scenes[side];
        if (!scene) continue;
        if (scene.userData.headlight) aimHeadlight(scene, this.camera, this.controls.target);
        this.renderer.render(scene, this.camera);
      }
      this.canvas.dataset.frames = String(Number(this.canvas.dataset.frames ?? 0) + 1);
    });
  }
}
