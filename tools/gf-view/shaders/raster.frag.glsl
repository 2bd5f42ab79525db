// raster.frag.glsl: the camera ray's first hit is this fragment; its tree of
// reflection and refraction rays is traced through the fields (trace.glsl).
uniform int uInst;
uniform vec3 uEye;

in vec3 vPos;
in vec3 vNrm;
in vec2 vUV;

out vec4 fragColor;

void main() {
  vec3 n = dot(vNrm, vNrm) > 0.0 ? normalize(vNrm) : vec3(0.0, 0.0, 1.0);
  vec3 c = shadePixel(cameraRay(uEye, vPos), uInst, vPos, n, vUV);
  fragColor = pixelOut(uInst, c);
}
