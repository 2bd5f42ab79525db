/* Mesh input (gf/mesh.h): the checks that stand
 * between an untrusted file and the C++ readers (mesh_io_adapter.h).
 *
 * OpenMesh's readers parse the OBJ, PLY, OFF and STL files, but they trust
 * their input: a PLY header without end_header loops forever, a header count
 * of 10^12 or a face of 4 billion corners turns into a huge loop or
 * allocation, an unknown list property desynchronises the binary reader, the
 * text readers silently zero or drop any value iostreams cannot parse (nan,
 * inf, 1e39), the OBJ reader opens the files `mtllib` names and quietly
 * removes repeated corners from faces, the OFF reader ignores comments and
 * reads header flags only from files it opens itself, and the STL reader
 * keys a std::map on coordinates (undefined order for NaN).
 *
 * So each format is scanned here first, completely and strictly, in one pass
 * over the bytes, with the line or byte offset of every problem; every count
 * is checked against the file's size and the element limit before anything
 * is allocated for it.
 *
 * OBJ and PLY (the formats meshes come in, and gf's own outputs): the scan
 * builds the mesh itself in that one pass (binary64 positions as the file
 * holds them, everything else exactly as OpenMesh's read below gave it,
 * tests/test_mesh_direct.c checks bit for bit on every mesh file the
 * repository holds). OFF and STL, and OBJ and PLY as that test's reference:
 * the scan hands OpenMesh an input it reads correctly:
 *   OBJ  the same text, with `mtllib`/`usemtl`/`vc` lines and trailing
 *        comments blanked, faces that repeat a vertex blanked (added back
 *        afterwards exactly as stored) and non-finite coordinates replaced
 *        by 0 (restored afterwards);
 *   PLY  a canonical binary little-endian PLY holding only what gf keeps
 *        (x y z, nx ny nz, u v, red green blue as float32/uchar, the faces),
 *        whatever the input's encoding, types and extra elements;
 *   OFF  a canonical ASCII OFF (comments gone, one record a line, face
 *        colours dropped, non-finite coordinates as 0 and restored);
 *   STL  binary STL (ASCII is converted).
 * After the read, the counts OpenMesh produced are checked against the scan.
 *
 * This file is the driver: it checks the caller's contract, picks the
 * reader and hands over; each format's scanner is mesh_read_<format>.c, their
 * shared tools mesh_scan.c (mesh_scan.h), glTF mesh_read_gltf*.c. */
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_io_adapter.h"
#include "mesh_io_gltf.h"
#include "mesh_scan.h"

/* After OpenMesh's read: its counts against the scan's, the scan's
 * binary64 positions (and non-finite patches) in place of its float32 ones,
 * and OBJ's colours and kept-back faces. */
static gf_status restore_scanned(scan *s, gf_mesh_format format, gf_mesh *m) {
  const char *name = s->name;
  /* The scan saw every vertex and face; OpenMesh must agree (STL welds
   * vertices and drops triangles whose corners weld together). */
  int agree = format == GF_MESH_FORMAT_STL
                  ? m->face_count <= s->triangles
                  : m->vertex_count == s->vertices && m->face_count == s->triangles;
  if (!agree)
    return gf_error_set(s->err, GF_ERR_INTERNAL,
                        "%s: OpenMesh read %zu vertices and %zu faces where %zu and %zu were "
                        "expected",
                        name, m->vertex_count, m->face_count, s->vertices, s->triangles);
  for (size_t i = 0; i < s->patch_count; i++)
    m->positions[3 * s->patches[i].vertex + (size_t)s->patches[i].component] = s->patches[i].value;
  if (s->pos && s->pos_count == m->vertex_count) {
    /* The scan's binary64 positions replace OpenMesh's float32 ones (and
     * the patches). Both list the vertices in file order: every finite
     * coordinate OpenMesh read must be the float32 rounding of the scan's
     * (one float step apart at most, where rounding the decimal to double
     * first rounds the other way), or the orders differ. */
    for (size_t i = 0; i < 3 * s->pos_count; i++) {
      double d = s->pos[i], f = m->positions[i];
      float r = (float)d;
      if (isfinite(d) && isfinite(f) && isfinite(r) && f != r && f != nextafterf(r, INFINITY) &&
          f != nextafterf(r, -INFINITY))
        return gf_error_set(s->err, GF_ERR_INTERNAL,
                            "%s: vertex %zu: OpenMesh read coordinate %.9g where the file holds "
                            "%.17g: the vertex orders differ",
                            name, i / 3, f, d);
    }
    memcpy(m->positions, s->pos, 3 * s->pos_count * sizeof(double));
  }
  if (format != GF_MESH_FORMAT_OBJ)
    return GF_OK;
  /* OpenMesh indexes OBJ colours by vertex only when every v line has one. */
  if (m->colors && s->obj_colored_lines != s->vertices) {
    free(m->colors);
    m->colors = NULL;
  }
  return scan_obj_merge(s, m);
}

/* OBJ, PLY, OFF and STL: the strict scan, then either the mesh the scan
 * built (OBJ and PLY: one pass over the bytes) or OpenMesh's read of what it
 * hands over and the restoration of what OpenMesh cannot read (OFF, STL,
 * and OBJ and PLY when `reference`: the oracle the direct reads are tested
 * against, tests/test_mesh_direct.c). */
gf_status mesh_read_scanned(const void *data, size_t size, const char *name,
                            gf_mesh_format format, size_t max_elements, int reference,
                            gf_mesh **out, gf_error *err) {
  *out = NULL;
  scan s = {0};
  s.name = name;
  s.data = size ? data : "";
  s.size = size;
  s.max_elements = max_elements;
  s.err = err;
  s.reference = reference || (format != GF_MESH_FORMAT_OBJ && format != GF_MESH_FORMAT_PLY);
  gf_mesh *m = NULL;
  gf_status st;
  switch (format) {
  case GF_MESH_FORMAT_OBJ: st = scan_obj(&s); break;
  case GF_MESH_FORMAT_PLY: st = scan_ply(&s); break;
  case GF_MESH_FORMAT_OFF: st = scan_off(&s); break;
  default:
    assert(format == GF_MESH_FORMAT_STL);
    st = scan_stl(&s);
    break;
  }
  if (!st && !s.reference) {
    if (format == GF_MESH_FORMAT_OBJ)
      st = scan_obj_build(&s);
    if (!st) {
      *out = s.mesh;
      s.mesh = NULL;
    }
    scan_free(&s);
    return st;
  }
  if (st ||
      (st = mesh_openmesh_read(s.input ? s.input : s.data, s.input ? s.input_size : s.size, format,
                               name, max_elements, &m, err)) ||
      (st = restore_scanned(&s, format, m)))
    goto fail;
  *out = m;
  m = NULL;
fail:
  gf_mesh_free(m);
  scan_free(&s);
  return st;
}

/* Checks the caller's contract and hands the bytes to their format's reader.
 * `dir`: the folder a .gltf's relative URIs resolve in, or NULL for none. */
static gf_status read_memory(const void *data, size_t size, const char *name,
                             const gf_mesh_read_options *options, const char *dir, gf_mesh **out,
                             gf_error *err) {
  *out = NULL;
  if (!name)
    name = "mesh";
  if (!data && size)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: no data", name);
  gf_mesh_read_options o = {0};
  if (options)
    o = *options;
  size_t max_elements = GF_MESH_MAX_ELEMENTS;
  if (o.max_elements && o.max_elements < max_elements)
    max_elements = o.max_elements;
  size_t max_bytes = o.max_bytes ? o.max_bytes : (size_t)4 << 30;
  if (size > max_bytes)
    return gf_error_set(err, GF_ERR_LIMIT, "%s: %zu bytes exceed the limit of %zu", name, size,
                        max_bytes);
  gf_mesh_format format = o.format;
  if (format == GF_MESH_FORMAT_AUTO)
    format = gf_mesh_format_sniff(data, size);
  if (format == GF_MESH_FORMAT_AUTO)
    return gf_error_set(err, GF_ERR_FORMAT,
                        size ? "%s: not a mesh file (OBJ, PLY, OFF, STL, Draco or glTF)"
                             : "%s: an empty file, not a mesh",
                        name);
  if (format == GF_MESH_FORMAT_DRACO) {
    if (size < 5 || memcmp(data, "DRACO", 5) != 0)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: byte 0: not a Draco file (no 'DRACO' magic)",
                          name);
    return mesh_draco_read(data, size, name, max_elements, out, err);
  }
  if (format == GF_MESH_FORMAT_GLTF)
    return mesh_gltf_read(data, size, name, dir, &o, max_elements, out, err);
  if (format < GF_MESH_FORMAT_OBJ || format > GF_MESH_FORMAT_DRACO)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: unknown mesh format %d", name, (int)format);

  return mesh_read_scanned(data, size, name, format, max_elements, 0, out, err);
}

gf_status gf_mesh_read_memory(const void *data, size_t size, const char *name,
                              const gf_mesh_read_options *options, gf_mesh **out, gf_error *err) {
  return read_memory(data, size, name, options, NULL, out, err);
}

gf_status gf_mesh_read(const char *path, const gf_mesh_read_options *options, gf_mesh **out,
                       gf_error *err) {
  *out = NULL;
  void *data = NULL;
  size_t size = 0;
  const char *name = NULL;
  char *dir = NULL; /* a .gltf's external files resolve in its own folder */
  gf_status st = mesh_read_input(path, options, &data, &size, &name, &dir, err);
  if (st)
    return st;
  st = read_memory(data, size, name, options, dir, out, err);
  free(dir);
  gf_free(data);
  return st;
}
