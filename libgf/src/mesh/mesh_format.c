/* Mesh format names and sniffing (gf/mesh.h): which reader a file goes to,
 * from its name, its extension or its first bytes. */
#include <ctype.h>
#include <stdint.h>
#include <string.h>

#include "gf/mesh.h"
#include "mesh_io_gltf.h"
#include "mesh_scan.h"

const char *gf_mesh_format_name(gf_mesh_format format) {
  switch (format) {
  case GF_MESH_FORMAT_OBJ: return "obj";
  case GF_MESH_FORMAT_PLY: return "ply";
  case GF_MESH_FORMAT_OFF: return "off";
  case GF_MESH_FORMAT_STL: return "stl";
  case GF_MESH_FORMAT_DRACO: return "drc";
  case GF_MESH_FORMAT_GLTF: return "gltf";
  case GF_MESH_FORMAT_AUTO: break;
  }
  return "auto";
}

int mesh_name_is(const char *a, const char *b) {
  for (; *a && *b; a++, b++)
    if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
      return 0;
  return *a == *b;
}

gf_mesh_format gf_mesh_format_from_name(const char *name, int *ok) {
  static const struct {
    const char *name;
    gf_mesh_format format;
  } names[] = {
      {"obj", GF_MESH_FORMAT_OBJ},   {"ply", GF_MESH_FORMAT_PLY},   {"off", GF_MESH_FORMAT_OFF},
      {"stl", GF_MESH_FORMAT_STL},   {"drc", GF_MESH_FORMAT_DRACO}, {"draco", GF_MESH_FORMAT_DRACO},
      {"gltf", GF_MESH_FORMAT_GLTF}, {"glb", GF_MESH_FORMAT_GLTF},  {"auto", GF_MESH_FORMAT_AUTO}};
  if (ok)
    *ok = 0;
  if (!name)
    return GF_MESH_FORMAT_AUTO;
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (mesh_name_is(name, names[i].name)) {
      if (ok)
        *ok = 1;
      return names[i].format;
    }
  return GF_MESH_FORMAT_AUTO;
}

gf_mesh_format gf_mesh_format_from_path(const char *path) {
  if (!path)
    return GF_MESH_FORMAT_AUTO;
  const char *slash = strrchr(path, '/');
  const char *dot = strrchr(slash ? slash + 1 : path, '.');
  if (!dot || !dot[1])
    return GF_MESH_FORMAT_AUTO;
  int ok;
  gf_mesh_format f = gf_mesh_format_from_name(dot + 1, &ok);
  return ok && !mesh_name_is(dot + 1, "auto") ? f : GF_MESH_FORMAT_AUTO;
}

/* The header keyword of OFF and its variants: [ST][C][N][4][n]OFF. Returns
 * its length when `p` starts with one followed by white space or the end. */
size_t mesh_off_keyword(const char *p, const char *end) {
  const char *q = p;
  if (end - q >= 2 && q[0] == 'S' && q[1] == 'T')
    q += 2;
  if (q < end && *q == 'C')
    q++;
  if (q < end && *q == 'N')
    q++;
  if (q < end && *q == '4')
    q++;
  if (q < end && *q == 'n')
    q++;
  if (!starts_with(q, end, "OFF"))
    return 0;
  q += 3;
  if (q < end && !is_ws((unsigned char)*q))
    return 0;
  return (size_t)(q - p);
}

/* OBJ statement keywords (the full list of the OBJ spec, plus OpenMesh's vc). */
static int obj_keyword(const char *s, size_t n) {
  static const char *const kw[] = {
      "v",      "vt",         "vn",        "vp",     "f",        "l",        "p",    "o",
      "g",      "s",          "usemtl",    "mtllib", "cstype",   "deg",      "bmat", "step",
      "curv",   "curv2",      "surf",      "parm",   "trim",     "hole",     "scrv", "sp",
      "end",    "con",        "mg",        "bevel",  "c_interp", "d_interp", "lod",  "usemap",
      "maplib", "shadow_obj", "trace_obj", "ctech",  "stech",    "vc",       "call", "csh"};
  for (size_t i = 0; i < sizeof kw / sizeof kw[0]; i++)
    if (strlen(kw[i]) == n && memcmp(kw[i], s, n) == 0)
      return 1;
  return 0;
}

/* OBJ has no magic: it is OBJ when the first lines (up to 64 KiB or 64
 * statements) are text, every statement starts with an OBJ keyword and one of
 * them is geometry. */
static int sniff_obj(const unsigned char *d, size_t size) {
  size_t limit = size < 65536 ? size : 65536;
  int statements = 0, geometry = 0;
  size_t i = 0;
  while (i < limit && statements < 64) {
    while (i < limit && is_space(d[i]))
      i++;
    if (i < limit && d[i] != '\n' && d[i] != '#') {
      size_t k = i;
      while (k < limit && !is_ws(d[k]))
        k++;
      if (k == limit && limit < size)
        break; /* keyword cut by the window */
      if (!obj_keyword((const char *)d + i, k - i))
        return 0;
      statements++;
      if (d[i] == 'v' || d[i] == 'f')
        geometry = 1;
    }
    for (; i < limit && d[i] != '\n'; i++)
      if (d[i] == 0 || (d[i] < 0x20 && !is_space(d[i])))
        return 0;
    i++;
  }
  return geometry;
}

gf_mesh_format gf_mesh_format_sniff(const void *data, size_t size) {
  const unsigned char *d = data;
  const char *c = data, *end = c + size;
  if (!data || size == 0)
    return GF_MESH_FORMAT_AUTO;
  if (starts_with(c, end, "DRACO"))
    return GF_MESH_FORMAT_DRACO;
  if (mesh_gltf_sniff(data, size)) /* the GLB magic, or JSON with "asset" */
    return GF_MESH_FORMAT_GLTF;
  if (starts_with(c, end, "ply\n") || starts_with(c, end, "ply\r\n"))
    return GF_MESH_FORMAT_PLY;
  /* A binary STL's size is fixed by its count, whatever its 80-byte header
   * says (some start with "solid"). */
  if (size >= 84) {
    uint64_t n = mesh_stl_count(d);
    if (84 + 50 * n == (uint64_t)size)
      return GF_MESH_FORMAT_STL;
  }
  /* OFF may be preceded by comment lines and white space. */
  const char *p = c;
  for (;;) {
    while (p < end && is_ws((unsigned char)*p))
      p++;
    if (p < end && *p == '#') {
      while (p < end && *p != '\n')
        p++;
      continue;
    }
    break;
  }
  if (mesh_off_keyword(p, end))
    return GF_MESH_FORMAT_OFF;
  if (starts_with(c, end, "solid") && (size == 5 || is_ws(d[5])))
    return GF_MESH_FORMAT_STL;
  if (sniff_obj(d, size))
    return GF_MESH_FORMAT_OBJ;
  return GF_MESH_FORMAT_AUTO;
}
