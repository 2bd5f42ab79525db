// raster.vert.glsl: one vertex per geometry-image pixel. The index buffer
// holds the pixel quads split along the p00-p11 diagonal (gf/gimage.h), so
// gl_VertexID is the pixel's index y N + x.
uniform int uInst;
uniform mat4 uViewProj;

out vec3 vPos; // world
out vec3 vNrm; // world, not normalized
out vec2 vUV;  // the geometry image's uv

invariant gl_Position; // the depth pre-pass and the shading pass must agree

void main() {
  int obj = instInfo[uInst].x;
  int n = objInfo[obj].x;
  int e = objInfo[obj].y + gl_VertexID;
  vec3 p = toWorldP(uInst, pixPos(obj, e));
  vPos = p;
  vNrm = toWorldV(uInst, pixNrm(e));
  vUV = vec2(gl_VertexID % n, gl_VertexID / n) / float(n - 1);
  gl_Position = uViewProj * vec4(p, 1.0);
}
