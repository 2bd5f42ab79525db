// bvh.frag.glsl: `lookup bvh`'s camera hit is this fragment of a traced
// triangle; its reflection and refraction rays go through the BVH
// (bvh.glsl), shaded as raster.frag.glsl's.
uniform int uInst;
uniform vec3 uEye;

in vec3 vPos;
flat in int vTri;
in vec2 vBary;

out vec4 fragColor;

void main() {
  PRay r;
  r.o = uEye;
  r.d = normalize(vPos - uEye);
  r.w = vec3(1.0);
  r.level = 0;
  r.from = -1;
  r.inside = -1;
  bvhHitTri = vTri;
  vec3 c = shadePixel(r, uInst, vPos, bvhWorldNormal(uInst, vTri, vBary), vBary);
  int mat = instInfo[uInst].y;
  // Alpha marks what the pixel shows first, for the reflection-pixel masks.
  float kind = matDiffuse[mat].w > 0.0 || matGlass[mat].w > 0.0 ? 1.0 : 0.5;
  fragColor = vec4(srgbEncode(c.r), srgbEncode(c.g), srgbEncode(c.b), kind);
}
