// The mesh material: per-vertex class colours, flat shading from screen-space
// derivatives (no normals to store), and a wireframe from each vertex's corner
// index (gl_VertexID % 3 of a non-indexed triangle soup), so neither normals
// nor line geometry cost memory on meshes of hundreds of thousands of faces.
import { ShaderMaterial } from 'three';

const vertexShader = /* glsl */ `
varying vec3 vColor;
varying vec3 vViewPos;
varying vec3 vBary;
void main() {
  vColor = color;
  int k = gl_VertexID % 3;
  vBary = vec3(k == 0, k == 1, k == 2);
  vec4 view = modelViewMatrix * vec4(position, 1.0);
  vViewPos = view.xyz;
  gl_Position = projectionMatrix * view;
}
`;

const fragmentShader = /* glsl */ `
uniform float wireframe;
varying vec3 vColor;
varying vec3 vViewPos;
varying vec3 vBary;
void main() {
  vec3 n = normalize(cross(dFdx(vViewPos), dFdy(vViewPos)));
  // A headlight on both sides: orientation of the input does not matter.
  vec3 c = vColor * (0.35 + 0.65 * abs(n.z));
  if (wireframe > 0.5) {
    vec3 d = fwidth(vBary);
    vec3 a = smoothstep(vec3(0.0), 1.2 * d, vBary);
    float edge = min(min(a.x, a.y), a.z);
    // Triangles a few pixels wide would be all edge: fade the lines out there.
    float fade = clamp(1.0 - (max(d.x, max(d.y, d.z)) - 0.12) / 0.2, 0.0, 1.0);
    c = mix(c, c * 0.3, (1.0 - edge) * fade);
  }
  gl_FragColor = vec4(c, 1.0);
}
`;

export function meshMaterial() {
  return new ShaderMaterial({
    vertexShader,
    fragmentShader,
    vertexColors: true,
    uniforms: { wireframe: { value: 1 } },
  });
}
