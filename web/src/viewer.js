// The 3D view: one WebGL canvas showing the input and the output side by side
// (scissored halves under one camera, so both move together) or either alone.
// It renders on demand, not in a loop, so an idle page costs nothing. Two
// shadings: 'angles' draws each side's triangle soup coloured by angle class,
// 'material' draws each side's loaded scene with its own base colour, texture
// and vertex colours (web/src/appearance.js); both under the same camera.
//
// A big mesh is drawn over several frames, a slice of its triangles in each:
// a software rasteriser (SwiftShader, as in the page's browser test, or a
// machine without a GPU) takes about a second per million triangles, and the
// page's main thread waits for each frame, so a 2M-face result beside its
// input drawn at once would freeze the tab for seconds at each move of the
// camera. The drawing buffer is preserved (colour and depth), so each frame
// adds its slice to the picture; the slice grows or shrinks so that a frame
// takes about FRAME_TARGET_MS (a GPU draws millions of triangles in one).
import { Box3, BufferAttribute, BufferGeometry, Color, Mesh, PerspectiveCamera, Scene, Sphere, Vector3, WebGLRenderer } from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { aimHeadlight, disposeScene, materialScene } from './appearance.js';
import { meshMaterial } from './shading.js';

export const BACKGROUND = [244, 244, 240];

const FRAME_TARGET_MS = 150;
const MIN_SLICE = 50_000;
const FIRST_SLICE = 250_000;
const PIECE = 131_072;

// The bounding sphere of a triangle soup as three computes one (the centre of
// the box, the farthest point from it), straight from the array.
function boundingSphereOf(soup) {
  let [x0, y0, z0, x1, y1, z1] = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  for (let i = 0; i < soup.length; i += 3) {
    const x = soup[i], y = soup[i + 1], z = soup[i + 2];
    if (x < x0) x0 = x;
    if (x > x1) x1 = x;
    if (y < y0) y0 = y;
    if (y > y1) y1 = y;
    if (z < z0) z0 = z;
    if (z > z1) z1 = z;
  }
  const center = new Box3(new Vector3(x0, y0, z0), new Vector3(x1, y1, z1)).getCenter(new Vector3());
  let r2 = 0;
  for (let i = 0; i < soup.length; i += 3) {
    const dx = soup[i] - center.x, dy = soup[i + 1] - center.y, dz = soup[i + 2] - center.z;
    r2 = Math.max(r2, dx * dx + dy * dy + dz * dz);
  }
  return new Sphere(center, Math.sqrt(r2));
}

// The meshes of `scene` and the triangles each draws, in the order they are met.
function trianglesOf(scene) {
  const meshes = [];
  let total = 0;
  scene.traverse((o) => {
    if (!o.isMesh || !o.geometry) return;
    const g = o.geometry;
    const count = Math.floor((g.index ? g.index.count : (g.getAttribute('position')?.count ?? 0)) / 3);
    meshes.push({ mesh: o, first: total, count });
    total += count;
  });
  return { meshes, total };
}

// Restricts each mesh of `scene` to its part of the triangles [from, to) of
// the whole scene: the range is set just before the mesh is drawn, so meshes
// that share a geometry each keep their own.
function sliceScene(scene, from, to) {
  const { meshes, total } = trianglesOf(scene);
  for (const { mesh, first, count } of meshes) {
    const start = Math.min(Math.max(from - first, 0), count);
    const end = Math.min(Math.max(to - first, 0), count);
    mesh.userData.slice = { start: 3 * start, count: 3 * (end - start) };
    // A piece of the angle view's soup goes to the GPU when a slice first reaches it.
    if (mesh.userData.piece) mesh.visible = end > start;
    if (!mesh.userData.sliced) {
      mesh.userData.sliced = true;
      const own = mesh.onBeforeRender;
      mesh.onBeforeRender = function (renderer, s, camera, geometry, ...rest) {
        const slice = this.userData.slice;
        if (slice) geometry.setDrawRange(slice.start, slice.count);
        own.call(this, renderer, s, camera, geometry, ...rest);
      };
    }
  }
  return total;
}

export class Viewer {
  constructor(canvas) {
    this.canvas = canvas;
    // preserveDrawingBuffer: the picture stays readable (saving it, the page test),
    // and a big one is drawn over several frames, each adding to the last.
    this.renderer = new WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(new Color(`rgb(${BACKGROUND.join(',')})`), 1);
    this.renderer.setScissorTest(true);
    // Cleared once per picture, not per slice (render()).
    this.renderer.autoClear = false;
    this.slice = FIRST_SLICE;
    this.drawn = 0;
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
  // The soup is drawn as meshes of PIECE triangles each, views of its arrays
  // (no copy), so that a big one's pieces go to the GPU one frame at a time,
  // as the slices of the picture first reach them (sliceScene()).
  show(side, soup, colours, object = null) {
    if (this.materialScenes[side]) disposeScene(this.materialScenes[side]);
    this.materialScenes[side] = object ? materialScene(object) : null;
    const scene = this.scenes[side];
    for (const old of [...scene.children]) {
      old.geometry.dispose();
      scene.remove(old);
    }
    scene.userData.sphere = null;
    if (soup) {
      const sphere = boundingSphereOf(soup);
      for (let f = 0, faces = soup.length / 9; f < faces; f += PIECE) {
        const to = Math.min(f + PIECE, faces);
        const geometry = new BufferGeometry();
        geometry.setAttribute('position', new BufferAttribute(soup.subarray(9 * f, 9 * to), 3));
        geometry.setAttribute('color', new BufferAttribute(colours.subarray(9 * f, 9 * to), 3, true));
        // The whole soup's sphere holds each piece: enough for culling, and no pass over it.
        geometry.boundingSphere = sphere;
        const mesh = new Mesh(geometry, this.material);
        mesh.userData.piece = true;
        scene.add(mesh);
      }
      scene.userData.sphere = sphere;
    }
    this.render();
  }

  recolour(side, colours) {
    const pieces = this.scenes[side].children;
    if (!pieces.length) return;
    let offset = 0;
    for (const mesh of pieces) {
      const attr = mesh.geometry.getAttribute('color');
      attr.array.set(colours.subarray(offset, offset + attr.array.length));
      offset += attr.array.length;
      attr.needsUpdate = true;
    }
    this.render();
  }

  // Points the camera at the mesh of `side` (the input: the output lies on it).
  frame(side) {
    const sphere = this.scenes[side].userData.sphere;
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

  // Draws the picture again from its first slice (on the next frame).
  render() {
    this.drawn = 0;
    this.canvas.dataset.complete = 'false';
    this.schedule();
  }

  schedule() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame((now) => this.frameAt(now));
  }

  // One frame: the next slice of the picture, or the whole of it when small.
  frameAt(now) {
    this.pending = false;
    // The last frame drew a slice: size this one after how long that took.
    if (this.drawn > 0 && this.lastFrame !== undefined) {
      const took = Math.max(now - this.lastFrame, 1);
      this.slice = Math.max(MIN_SLICE, Math.round(Math.min(this.slice * (FRAME_TARGET_MS / took), this.slice * 4)));
    }
    this.lastFrame = now;
    const views = this.viewports();
    // Each side draws the same range of its own triangles; the slice is shared.
    const from = this.drawn;
    const to = from + Math.ceil(this.slice / views.length);
    const h = this.canvas.clientHeight;
    if (from === 0) {
      this.renderer.setScissor(0, 0, this.canvas.clientWidth, h);
      this.renderer.clear();
    }
    let largest = 0;
    for (const [side, x, w] of views) {
      if (w <= 0 || h <= 0) continue;
      const scene = this.shading === 'material' ? this.materialScenes[side] : this.scenes[side];
      if (!scene) continue;
      const total = sliceScene(scene, from, to);
      largest = Math.max(largest, total);
      if (from >= total) continue;
      this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
      this.renderer.setViewport(x, 0, w, h);
      this.renderer.setScissor(x, 0, w, h);
      if (scene.userData.headlight) aimHeadlight(scene, this.camera, this.controls.target);
      this.renderer.render(scene, this.camera);
    }
    this.canvas.dataset.frames = String(Number(this.canvas.dataset.frames ?? 0) + 1);
    if (to < largest) {
      this.drawn = to;
      this.schedule();
    } else {
      this.drawn = 0;
      this.canvas.dataset.complete = 'true';
    }
  }
}
