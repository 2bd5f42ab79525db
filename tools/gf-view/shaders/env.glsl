// env.glsl: the environment (the light of rays that hit nothing), the
// scene's images and textured albedo, and the output encoding: image.c's
// scene_env_color, scene_image_bilinear and scene_material_albedo in single
// precision (formats/scene.md, "Environment" and "Materials"); keep them in
// step. Included after common.glsl by the shading and background programs.
#define PI 3.14159265358979323846

ivec2 imgAddr(int e) { return ivec2(e & ((1 << uImgShift) - 1), e >> uImgShift); }

vec3 imgTexel(int k, int x, int y) {
  return texelFetch(uImg, imgAddr(imgInfo[k].x + y * imgInfo[k].y + x), 0).rgb;
}

// Bilinear, exact weights (not the GL's filtering, whose sub-texel
// precision is a few bits): x repeats, y repeats or clamps to the edge rows.
vec3 imgBilinear(int k, float x, float y, bool wrapY) {
  int w = imgInfo[k].y, h = imgInfo[k].z;
  float fx = x - 0.5, fy = y - 0.5;
  float x0f = floor(fx), y0f = floor(fy);
  float tx = fx - x0f, ty = fy - y0f;
  int x0 = clamp(int(mod(x0f, float(w))), 0, w - 1);
  int x1 = x0 + 1 == w ? 0 : x0 + 1;
  int y0, y1;
  if (wrapY) {
    y0 = clamp(int(mod(y0f, float(h))), 0, h - 1);
    y1 = y0 + 1 == h ? 0 : y0 + 1;
  } else {
    y0 = int(clamp(y0f, 0.0, float(h - 1)));
    y1 = int(clamp(y0f + 1.0, 0.0, float(h - 1)));
  }
  vec3 a = mix(imgTexel(k, x0, y0), imgTexel(k, x1, y0), tx);
  vec3 b = mix(imgTexel(k, x0, y1), imgTexel(k, x1, y1), tx);
  return mix(a, b, ty);
}

vec3 envColor(vec3 dir) {
  int kind = envInfo.x;
  if (kind == 0 || !(dot(dir, dir) > 0.0)) return background.rgb;
  vec3 d = normalize(dir);
  if (kind == 1) {
    if (d.y >= 0.0) {
      float t = 1.0 - d.y, t4 = t * t * t * t;
      return envZenith.rgb + (envHorizon.rgb - envZenith.rgb) * t4;
    }
    float g = min(-4.0 * d.y, 1.0), k = g * (2.0 - g);
    return envHorizon.rgb + (envGround.rgb - envHorizon.rgb) * k;
  }
  // Lat-long: u = 0.5 looks along -z, u grows towards +x; v = 0 is +y.
  int m = envInfo.y;
  float u = atan(d.x, -d.z) / (2.0 * PI) + 0.5 + envHorizon.w / 360.0;
  float v = acos(clamp(d.y, -1.0, 1.0)) / PI;
  return imgBilinear(m, u * float(imgInfo[m].y), v * float(imgInfo[m].z), false) * envZenith.w;
}

// The diffuse albedo of material mat at world point pw on instance inst.
vec3 materialAlbedo(int mat, int inst, vec3 pw) {
  vec3 a = matDiffuse[mat].rgb;
  int kind = matTexInfo[mat].x;
  if (kind == 0) return a;
  vec3 po = toLocalP(inst, pw) + objOrigin[instInfo[inst].x].xyz;
  float tile = matTex[mat].w;
  if (kind == 1) {
    // Squares of side `tile` on the object's x-z plane.
    float c = floor(po.x / tile) + floor(po.z / tile);
    return mod(abs(c), 2.0) == 1.0 ? matTex[mat].rgb : a;
  }
  int k = matTexInfo[mat].y;
  return imgBilinear(k, po.x / tile * float(imgInfo[k].y), po.z / tile * float(imgInfo[k].z), true);
}

// The pixel's output encoding of one linear channel: sRGB for the 8-bit
// target, linear (clamped) for the supersampled float target, which the
// resolve pass averages and then encodes.
float srgbEncode(float c) {
  c = clamp(c, 0.0, 1.0);
  if (uLinear != 0) return c;
  return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}
