// common.glsl: what the vertex and fragment stages share. render_gl.c puts
// "#version 330 core" and the #defines (MAXI, MAXO, MAXM, MAXL, STACK,
// REFINE_STEPS, REFINE_JUMP, FIELD_UNORM, FIELD_MISS16) in front of it.
//
// The scene block mirrors struct scene_block in render_gl.c (std140, every
// member an array of 16-byte vec4/ivec4).
layout(std140) uniform SceneBlock {
  vec4 instM[3 * MAXI];   // object-to-world rows (3x4)
  vec4 instInv[3 * MAXI]; // world-to-object rows
  ivec4 instInfo[MAXI];   // x object, y material
  vec4 objMin[MAXO];      // xyz: the field's cube, lower corner
  vec4 objMax[MAXO];      // xyz: upper corner
  ivec4 objInfo[MAXO];    // x gimage N, y first texel of its pixels, z field n, w first field entry
  ivec4 objFlags[MAXO];   // x has a color map
  ivec4 objTree[MAXO];    // x first node of its quadtree, y first entry of its seam mates, z levels
  ivec4 objLevel[4 * MAXO]; // first node of each quadtree level (16 per object), from objTree.x
  ivec4 objSide[4 * MAXO];  // side of each level's square of nodes
  vec4 matDiffuse[MAXM];  // rgb albedo, w mirror reflectivity
  vec4 matGlass[MAXM];    // rgb tint, w index of refraction (0: not glass)
  ivec4 matInfo[MAXM];    // x use the color map, y rays may hit their own instance
  vec4 lightPos[MAXL];    // xyz, w 1: point light, 0: direction towards the light
  vec4 lightColor[MAXL];   // rgb, w 1: the light casts shadows
  vec4 ambient;           // rgb
  vec4 background;        // rgb, w epsilon (scene_epsilon)
  ivec4 counts;           // x instances, y lights, z depth, w lookup mode
  // Shading (formats/scene.md, "Environment" and "Materials"; image.c).
  vec4 objOrigin[MAXO];   // xyz: object coordinates = origin + the local frame's
  vec4 matMetal[MAXM];    // rgb the reflection's colour at normal incidence, w specular
  vec4 matTex[MAXM];      // rgb the checker's second colour, w tile
  vec4 matSpec[MAXM];     // x shininess
  ivec4 matTexInfo[MAXM]; // x texture (0 none, 1 checker, 2 image), y image
  ivec4 imgInfo[MAXIMG];  // x first texel in uImg, y width, z height
  vec4 envZenith;         // rgb, w the map's intensity
  vec4 envHorizon;        // rgb, w the map's turn about +y, degrees
  vec4 envGround;         // rgb
  ivec4 envInfo;          // x kind (0 background, 1 sky, 2 map), y image
};

// The geometry images, normal maps and color maps of all objects, one after
// the other, and all fields: 2D textures addressed linearly (render_gl.h).
uniform sampler2D uPos;   // RGB16 unorm: positions relative to the object's box (formats/gfp.md)
uniform sampler2D uNrm;   // RG16 unorm: oct16 normals (formats/gfp.md)
uniform sampler2D uCol;
uniform sampler2D uTree;  // the quadtrees' min-max boxes (RGB16 position codes): node k at texels 2k (lo), 2k + 1 (hi)
uniform isampler2D uMate; // each border pixel's mate across the cut (trace_internal.h)
uniform sampler2D uImg;   // the scene's images (environment map, textures), linear RGB
uniform int uImgShift;    // log2 of the width of uImg
uniform int uLinear;      // 1: write linear RGB (the supersampled target), 0: sRGB
uniform int uTexShift;   // log2 of the width of uPos, uNrm, uCol
uniform int uFieldShift; // log2 of the width of uField
uniform int uTreeShift;
uniform int uMateShift;

ivec2 texAddr(int e) { return ivec2(e & ((1 << uTexShift) - 1), e >> uTexShift); }
ivec2 fieldAddr(int e) { return ivec2(e & ((1 << uFieldShift) - 1), e >> uFieldShift); }
ivec2 treeAddr(int e) { return ivec2(e & ((1 << uTreeShift) - 1), e >> uTreeShift); }
ivec2 mateAddr(int e) { return ivec2(e & ((1 << uMateShift) - 1), e >> uMateShift); }

// The .gfp's 16-bit codes decoded as libgf does (render_upload.h): a
// position is box_min + (box_max - box_min) q / 65535; an oct16 normal
// e = 2 q / 65535 - 1, (e, 1 - |e.x| - |e.y|), folded where z < 0.
vec3 pixPos(int obj, int e) {
  vec3 lo = objMin[obj].xyz;
  return lo + (objMax[obj].xyz - lo) * texelFetch(uPos, texAddr(e), 0).xyz;
}
vec3 pixNrm(int e) {
  vec2 f = texelFetch(uNrm, texAddr(e), 0).xy * 2.0 - 1.0;
  vec3 n = vec3(f, 1.0 - abs(f.x) - abs(f.y));
  if (n.z < 0.0)
    n.xy = (1.0 - abs(n.yx)) * vec2(n.x < 0.0 ? -1.0 : 1.0, n.y < 0.0 ? -1.0 : 1.0);
  return normalize(n);
}
vec3 pixCol(int e) { return texelFetch(uCol, texAddr(e), 0).xyz; }

vec3 toWorldP(int k, vec3 p) {
  vec4 h = vec4(p, 1.0);
  return vec3(dot(instM[3 * k], h), dot(instM[3 * k + 1], h), dot(instM[3 * k + 2], h));
}
vec3 toWorldV(int k, vec3 v) {
  return vec3(dot(instM[3 * k].xyz, v), dot(instM[3 * k + 1].xyz, v), dot(instM[3 * k + 2].xyz, v));
}
vec3 toLocalP(int k, vec3 p) {
  vec4 h = vec4(p, 1.0);
  return vec3(dot(instInv[3 * k], h), dot(instInv[3 * k + 1], h), dot(instInv[3 * k + 2], h));
}
vec3 toLocalV(int k, vec3 v) {
  return vec3(dot(instInv[3 * k].xyz, v), dot(instInv[3 * k + 1].xyz, v),
              dot(instInv[3 * k + 2].xyz, v));
}
