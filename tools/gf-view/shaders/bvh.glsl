// bvh.glsl: `lookup bvh`, the exact peer of the field lookups: rays cast
// through a BVH of the triangles the CPU reference traces (render_bvh.h
// gives the layout). render_gl.c puts it before trace.glsl, whose
// traceInstance calls bvhInstance in place of the field lookup and whose
// boxEntry takes the mesh's own box (bvhRootBox); the shading is trace.glsl's.
#define BVH_STACK 41 // GF_VIEW_BVH_DEPTH + 1 (render_bvh.h): one entry a level
#define BVH_INF 1e30

uniform usampler2D uBvhNode;   // 2 texels a node: (lo, first), (hi, count)
uniform sampler2D uBvhTri;     // 3 texels a triangle: its corners
uniform usampler2D uBvhCorner; // 1 texel a triangle: its vertex indices
uniform sampler2D uBvhVert;    // vertex normals, then colors
uniform ivec4 uBvhObj[MAXO];   // first node, first triangle, first normal, first color (or -1)
uniform ivec4 uBvhShift;       // log2 of the textures' widths, in that order

int bvhHitTri; // the triangle of the hit being shaded (bvhColor)

ivec2 bvhAddr(int e, int shift) { return ivec2(e & ((1 << shift) - 1), e >> shift); }

uvec4 bvhNodeTexel(int e) { return texelFetch(uBvhNode, bvhAddr(e, uBvhShift.x), 0); }

void bvhRootBox(int obj, inout vec3 lo, inout vec3 hi) {
  lo = uintBitsToFloat(bvhNodeTexel(2 * uBvhObj[obj].x).xyz);
  hi = uintBitsToFloat(bvhNodeTexel(2 * uBvhObj[obj].x + 1).xyz);
}

// The slab test: the parameter where the ray enters the box within
// [tmin, tmax], or BVH_INF.
float bvhBox(vec3 lo, vec3 hi, vec3 o, vec3 inv, float tmin, float tmax) {
  vec3 ta = (lo - o) * inv, tb = (hi - o) * inv;
  vec3 tn = min(ta, tb), tf = max(ta, tb);
  float t0 = max(max(tn.x, tn.y), max(tn.z, tmin));
  float t1 = min(min(tf.x, tf.y), min(tf.z, tmax));
  // The exit a few ulps later (Ize 2013): the rounding of the slab test
  // never cuts off a hit the triangle test finds.
  return t0 <= t1 * 1.0000005 ? t0 : BVH_INF;
}

// The first hit of o + t d (object space) with tmin < t <= tmax: the
// watertight test (Woop, Benthin and Wald 2013) on each triangle of the
// leaves the ray meets, nearest child first. On a hit, tmax is its t, tri
// the triangle (global index) and bc the barycentrics of its corners 1, 2.
bool bvhIntersect(int obj, vec3 o, vec3 d, float tmin, inout float tmax, out int tri,
                  out vec2 bc) {
  tri = -1;
  bc = vec2(0.0);
  int kz = abs(d.x) > abs(d.y) ? (abs(d.x) > abs(d.z) ? 0 : 2) : (abs(d.y) > abs(d.z) ? 1 : 2);
  int kx = kz == 2 ? 0 : kz + 1, ky = kx == 2 ? 0 : kx + 1;
  if (d[kz] == 0.0) return false;
  vec3 sh = vec3(d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]);
  vec3 dd = vec3(abs(d.x) < 1e-30 ? 1e-30 : d.x, abs(d.y) < 1e-30 ? 1e-30 : d.y,
                 abs(d.z) < 1e-30 ? 1e-30 : d.z);
  vec3 inv = 1.0 / dd;
  int nbase = uBvhObj[obj].x, tbase = uBvhObj[obj].y;
  int stk[BVH_STACK];
  float stkT[BVH_STACK];
  int sp = 0;
  vec3 lo = vec3(0.0), hi = vec3(0.0);
  bvhRootBox(obj, lo, hi);
  if (bvhBox(lo, hi, o, inv, tmin, tmax) == BVH_INF) return false;
  int node = 0;
  bool found = false;
  for (int guard = 0; guard < 1000000; guard++) {
    uvec4 a = bvhNodeTexel(2 * (nbase + node)), b = bvhNodeTexel(2 * (nbase + node) + 1);
    if (b.w == 0u) {
      int c = int(a.w);
      uvec4 a0 = bvhNodeTexel(2 * (nbase + c)), b0 = bvhNodeTexel(2 * (nbase + c) + 1);
      uvec4 a1 = bvhNodeTexel(2 * (nbase + c + 1)), b1 = bvhNodeTexel(2 * (nbase + c + 1) + 1);
      float t0 = bvhBox(uintBitsToFloat(a0.xyz), uintBitsToFloat(b0.xyz), o, inv, tmin, tmax);
      float t1 = bvhBox(uintBitsToFloat(a1.xyz), uintBitsToFloat(b1.xyz), o, inv, tmin, tmax);
      if (t0 != BVH_INF && t1 != BVH_INF) {
        bool first0 = t0 <= t1;
        // The farther child waits; the stack holds one node a level, and
        // the check keeps a deeper tree than render_bvh.c builds from
        // writing past it.
        if (sp < BVH_STACK) {
          stk[sp] = first0 ? c + 1 : c;
          stkT[sp] = first0 ? t1 : t0;
          sp++;
        }
        node = first0 ? c : c + 1;
        continue;
      }
      if (t0 != BVH_INF) {
        node = c;
        continue;
      }
      if (t1 != BVH_INF) {
        node = c + 1;
        continue;
      }
    } else {
      int first = tbase + int(a.w), last = first + int(b.w);
      for (int g = first; g < last; g++) {
        vec3 A = texelFetch(uBvhTri, bvhAddr(3 * g, uBvhShift.y), 0).xyz - o;
        vec3 B = texelFetch(uBvhTri, bvhAddr(3 * g + 1, uBvhShift.y), 0).xyz - o;
        vec3 C = texelFetch(uBvhTri, bvhAddr(3 * g + 2, uBvhShift.y), 0).xyz - o;
        vec3 As = vec3(A[kx] - sh.x * A[kz], A[ky] - sh.y * A[kz], sh.z * A[kz]);
        vec3 Bs = vec3(B[kx] - sh.x * B[kz], B[ky] - sh.y * B[kz], sh.z * B[kz]);
        vec3 Cs = vec3(C[kx] - sh.x * C[kz], C[ky] - sh.y * C[kz], sh.z * C[kz]);
        float U = Cs.x * Bs.y - Cs.y * Bs.x;
        float V = As.x * Cs.y - As.y * Cs.x;
        float W = Bs.x * As.y - Bs.y * As.x;
        if ((U < 0.0 || V < 0.0 || W < 0.0) && (U > 0.0 || V > 0.0 || W > 0.0)) continue;
        float det = U + V + W;
        if (det == 0.0) continue;
        float t = (U * As.z + V * Bs.z + W * Cs.z) / det;
        if (!(t > tmin && t <= tmax)) continue;
        tmax = t;
        tri = g;
        bc = vec2(V, W) / det;
        found = true;
      }
    }
    // The next waiting node that still lies before the nearest hit.
    bool more = false;
    while (sp > 0) {
      sp--;
      if (stkT[sp] <= tmax) {
        node = stk[sp];
        more = true;
        break;
      }
    }
    if (!more) break;
  }
  return found;
}

// The interpolated vertex normal (object space, not normalized) and color.
vec3 bvhNormal(int obj, int tri, vec2 bc) {
  uvec3 v = texelFetch(uBvhCorner, bvhAddr(tri, uBvhShift.z), 0).xyz;
  int b = uBvhObj[obj].z;
  return (1.0 - bc.x - bc.y) * texelFetch(uBvhVert, bvhAddr(b + int(v.x), uBvhShift.w), 0).xyz +
         bc.x * texelFetch(uBvhVert, bvhAddr(b + int(v.y), uBvhShift.w), 0).xyz +
         bc.y * texelFetch(uBvhVert, bvhAddr(b + int(v.z), uBvhShift.w), 0).xyz;
}

vec3 bvhColor(int obj, int tri, vec2 bc) {
  int b = uBvhObj[obj].w;
  if (b < 0) return vec3(0.8);
  uvec3 v = texelFetch(uBvhCorner, bvhAddr(tri, uBvhShift.z), 0).xyz;
  return (1.0 - bc.x - bc.y) * texelFetch(uBvhVert, bvhAddr(b + int(v.x), uBvhShift.w), 0).xyz +
         bc.x * texelFetch(uBvhVert, bvhAddr(b + int(v.y), uBvhShift.w), 0).xyz +
         bc.y * texelFetch(uBvhVert, bvhAddr(b + int(v.z), uBvhShift.w), 0).xyz;
}

// World-space unit normal of a hit on instance k.
vec3 bvhWorldNormal(int k, int tri, vec2 bc) {
  vec3 n = toWorldV(k, bvhNormal(instInfo[k].x, tri, bc));
  return dot(n, n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
}

// traceInstance's exact hit (world space in and out): updates t, p, n, uv
// (the barycentrics) and bvhHitTri when instance k has a hit with
// tmin < t <= t.
bool bvhInstance(int k, vec3 ow, vec3 dw, float tmin, inout float t, inout vec3 p, inout vec3 n,
                 inout vec2 uv) {
  int tri;
  vec2 bc;
  if (!bvhIntersect(instInfo[k].x, toLocalP(k, ow), toLocalV(k, dw), tmin, t, tri, bc))
    return false;
  p = ow + t * dw;
  n = bvhWorldNormal(k, tri, bc);
  uv = bc;
  bvhHitTri = tri;
  return true;
}
