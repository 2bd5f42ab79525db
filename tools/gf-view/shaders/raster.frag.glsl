// raster.frag.glsl: the camera ray's first hit is this fragment; its tree of
// reflection and refraction rays is traced through the fields (trace.glsl).
uniform int uInst;
uniform vec3 uEye;

in vec3 vPos;
in vec3 vNrm;
in vec2 vUV;

out vec4 fragColor;

void main() {
  PRay r;
  r.o = uEye;
  r.d = normalize(vPos - uEye);
  r.w = vec3(1.0);
  r.level = 0;
  r.from = -1;
  r.inside = -1;
  vec3 n = dot(vNrm, vNrm) > 0.0 ? normalize(vNrm) : vec3(0.0, 0.0, 1.0);
  vec3 c = shadePixel(r, uInst, vPos, n, vUV);
  int mat = instInfo[uInst].y;
  // Alpha marks what the pixel shows first, for the reflection-pixel masks.
  float kind = matDiffuse[mat].w > 0.0 || matGlass[mat].w > 0.0 ? 1.0 : 0.5;
  fragColor = vec4(srgbEncode(c.r), srgbEncode(c.g), srgbEncode(c.b), kind);
}
