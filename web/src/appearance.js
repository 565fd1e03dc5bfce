// The material view: the file's own scene as three's GLTFLoader built it
// (node transforms, skins at their bind pose, morph weights), each mesh drawn
// with its base colour as the file gives it: the base colour factor, the base
// colour texture through the mesh's UVs, the vertex colours, alpha.
//
// The light: a diffuse (Lambert) material under a hemisphere light and a
// headlight that follows the camera, the same for the input and the output.
// Not the file's PBR material: without an environment map a metallic material
// renders black, and specular highlights move with every small change of
// normal, so the two sides would differ by lighting more than by what the
// remeshing did to the asset. Not unlit either: a mesh of one plain colour
// would show as a flat silhouette. Diffuse light shows the shape, and the
// input and output differ only by their surfaces, normals, UVs and colours.
// Materials that glTF itself says are unlit (KHR_materials_unlit: three's
// MeshBasicMaterial) stay unlit.
import { DirectionalLight, HemisphereLight, MeshLambertMaterial, Scene } from 'three';

function asSeen(m) {
  if (m.isMeshBasicMaterial) return m;
  return new MeshLambertMaterial({
    name: m.name,
    color: m.color,
    map: m.map,
    vertexColors: m.vertexColors,
    transparent: m.transparent,
    opacity: m.opacity,
    alphaTest: m.alphaTest,
    alphaMap: m.alphaMap,
    side: m.side,
    flatShading: m.flatShading,
    emissive: m.emissive,
    emissiveMap: m.emissiveMap,
    emissiveIntensity: m.emissiveIntensity ?? 1,
  });
}

// A Scene holding `object` with its materials swapped and the lights; the
// caller aims scene.userData.headlight at the camera before each render.
export function materialScene(object) {
  const scene = new Scene();
  object.traverse((o) => {
    if (!o.isMesh || !o.material) return;
    o.userData.loadedMaterial = o.material;
    o.material = Array.isArray(o.material) ? o.material.map(asSeen) : asSeen(o.material);
    // Bounds of a skinned mesh at its bind pose: culling must not drop it.
    o.frustumCulled = !o.isSkinnedMesh;
  });
  scene.add(object);
  scene.add(new HemisphereLight(0xffffff, 0x8a8a80, 2.0));
  const headlight = new DirectionalLight(0xffffff, 1.2);
  scene.add(headlight, headlight.target);
  scene.userData.headlight = headlight;
  return scene;
}

export function aimHeadlight(scene, camera, target) {
  const light = scene.userData.headlight;
  if (!light) return;
  light.position.copy(camera.position);
  light.target.position.copy(target);
  light.updateMatrixWorld();
  light.target.updateMatrixWorld();
}

// Frees the GPU side of everything in `scene`: geometries, materials (loaded
// and shown), textures.
export function disposeScene(scene) {
  const materials = new Set();
  scene.traverse((o) => {
    o.geometry?.dispose();
    for (const m of [o.material, o.userData?.loadedMaterial].flat()) if (m) materials.add(m);
  });
  for (const m of materials) {
    for (const value of Object.values(m)) if (value?.isTexture) value.dispose();
    m.dispose();
  }
}

// TEST ONLY (window.__nonobtuseDebug on a page opened with ?debug): removes
// every UV set of the meshes in `scene`, so the page test can show that its
// pixel comparison notices an output whose texture mapping is lost.
export function dropUvs(scene) {
  let dropped = 0;
  scene.traverse((o) => {
    if (!o.isMesh) return;
    for (const name of Object.keys(o.geometry.attributes)) {
      if (/^uv\d*$/.test(name)) {
        o.geometry.deleteAttribute(name);
        ++dropped;
      }
    }
  });
  return dropped;
}
