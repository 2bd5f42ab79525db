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
  bvhHitTri = vTri;
  vec3 c = shadePixel(cameraRay(uEye, vPos), uInst, vPos, bvhWorldNormal(uInst, vTri, vBary), vBary);
  fragColor = pixelOut(uInst, c);
}
