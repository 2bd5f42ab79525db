// bvh.vert.glsl: `lookup bvh` rasterizes the traced triangles themselves for
// the camera ray's first hit: vertex gl_VertexID is corner gl_VertexID % 3
// of triangle gl_VertexID / 3 (render_bvh.c draws each object's range).
uniform int uInst;
uniform mat4 uViewProj;

out vec3 vPos;       // world
flat out int vTri;   // the triangle (global index)
out vec2 vBary;      // barycentrics of its corners 1 and 2

invariant gl_Position; // the depth pre-pass and the shading pass must agree

void main() {
  int c = gl_VertexID % 3;
  vec3 p = toWorldP(uInst, texelFetch(uBvhTri, bvhAddr(gl_VertexID, uBvhShift.y), 0).xyz);
  vPos = p;
  vTri = gl_VertexID / 3;
  vBary = c == 1 ? vec2(1.0, 0.0) : (c == 2 ? vec2(0.0, 1.0) : vec2(0.0));
  gl_Position = uViewProj * vec4(p, 1.0);
}
