/* gf-inspect on geometry images (formats/gimage.md): a summary, the checks
 * the spec makes (attributes, channel types, unit normals, stored bounds),
 * the welded topology of the image's mesh, and --png pictures of any
 * channel. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"
#include "gf/io.h"
#include "inspect.h"
#include "png_write.h"

#define MAX_PROBLEMS 16

typedef struct findings {
  const char *problems[MAX_PROBLEMS];
  char text[MAX_PROBLEMS][160];
  int count;
  size_t nonunit_normals;
  int bounds_match;
} findings;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void
problem(findings *f, const char *fmt, ...) {
  if (f->count >= MAX_PROBLEMS)
    return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(f->text[f->count], sizeof f->text[f->count], fmt, ap);
  va_end(ap);
  f->problems[f->count] = f->text[f->count];
  f->count++;
}

static void check(const gf_exr_info *info, const gf_gimage *g, findings *f) {
  memset(f, 0, sizeof *f);
  if (info->gimage_version < 0)
    problem(f, "no gfGimageVersion attribute");
  if (info->gimage_size < 0)
    problem(f, "no gfSize attribute");
  else if ((uint32_t)info->gimage_size != g->size)
    problem(f, "gfSize %d differs from the data window's %u", info->gimage_size, g->size);
  if (!info->has_source_hash)
    problem(f, "no gfSourceHash attribute (16 lower-case hex digits)");
  if (!info->software[0])
    problem(f, "no gfSoftware attribute");
  if (info->seam_step < 0)
    problem(f, "no gfSeamStep attribute");
  if (info->seam_aligned < 0)
    problem(f, "no gfSeamAligned attribute");
  f->bounds_match = info->has_bounds;
  if (!info->has_bounds) {
    problem(f, "no gfBoundsMin/gfBoundsMax attributes");
  } else {
    for (int k = 0; k < 3; k++)
      if (info->bounds_min[k] != (float)g->bbox_min[k] ||
          info->bounds_max[k] != (float)g->bbox_max[k])
        f->bounds_match = 0;
    if (!f->bounds_match)
      problem(f, "gfBoundsMin/gfBoundsMax differ from the positions' bounds");
  }
  int n = info->channel_count < GF_EXR_MAX_CHANNELS ? info->channel_count : GF_EXR_MAX_CHANNELS;
  for (int i = 0; i < n; i++) {
    static const char *known[] = {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "R", "G", "B"};
    int k = 0;
    while (k < 9 && strcmp(info->channels[i], known[k]))
      k++;
    if (k == 9)
      problem(f, "channel %s is not one the spec defines", info->channels[i]);
    else if (info->channel_types[i] != 2)
      problem(f, "channel %s is %s, the spec says FLOAT", info->channels[i],
              info->channel_types[i] == 1 ? "HALF" : "UINT");
  }
  if (g->normals) {
    size_t np = (size_t)g->size * g->size;
    for (size_t i = 0; i < np; i++) {
      const float *q = g->normals + 3 * i;
      double l = sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2]);
      if (!(fabs(l - 1) <= 1e-3))
        f->nonunit_normals++;
    }
    if (f->nonunit_normals)
      problem(f, "%zu normals are not unit length", f->nonunit_normals);
  }
}

static int write_png(const char *path, const gf_gimage *g, const char *channel, const char *out) {
  gf_error err = {0};
  uint32_t n = g->size;
  size_t np = (size_t)n * n;
  const char *ch = channel ? channel : "P";
  static const char *single[9] = {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "R", "G", "B"};
  for (int k = 0; k < 9; k++)
    if (strcmp(ch, single[k]) == 0) {
      const float *base = k < 3 ? g->positions : k < 6 ? g->normals : g->colors;
      if (!base) {
        tool_error("%s: the image has no %s channel", path, ch);
        return TOOL_EXIT_FAILURE;
      }
      base += k % 3;
      double lo = INFINITY, hi = -INFINITY;
      for (size_t i = 0; i < np; i++) {
        if (base[3 * i] < lo)
          lo = base[3 * i];
        if (base[3 * i] > hi)
          hi = base[3 * i];
      }
      if (tool_png_write_scalar(out, n, n, base, 3, 3 * (size_t)n, lo, hi, ch, &err))
        return tool_fail(&err);
      return TOOL_EXIT_OK;
    }
  const float *src = NULL;
  int mode = 0; /* 0 positions by the bounds, 1 normals, 2 linear colors */
  if (strcmp(ch, "P") == 0)
    src = g->positions, mode = 0;
  else if (strcmp(ch, "N") == 0)
    src = g->normals, mode = 1;
  else if (strcmp(ch, "RGB") == 0 || strcmp(ch, "color") == 0)
    src = g->colors, mode = 2;
  else {
    tool_error("%s: --channel %s: not a channel of a geometry image (P, N, RGB, or one of P.X P.Y "
               "P.Z N.X N.Y N.Z R G B)",
               path, ch);
    return TOOL_EXIT_FAILURE;
  }
  if (!src) {
    tool_error("%s: the image has no %s channels", path, ch);
    return TOOL_EXIT_FAILURE;
  }
  uint8_t *rgb = malloc(3 * np);
  if (!rgb) {
    tool_error("%s: out of memory", path);
    return TOOL_EXIT_FAILURE;
  }
  for (size_t i = 0; i < np; i++)
    for (int k = 0; k < 3; k++) {
      double v = src[3 * i + k];
      if (mode == 0) {
        double r = g->bbox_max[k] - g->bbox_min[k];
        v = r > 0 ? (v - g->bbox_min[k]) / r : 0.5;
        rgb[3 * i + k] = (uint8_t)(v * 255 + 0.5);
      } else if (mode == 1) {
        v = 0.5 * (v + 1);
        rgb[3 * i + k] = (uint8_t)((v < 0 ? 0 : v > 1 ? 1 : v) * 255 + 0.5);
      } else {
        rgb[3 * i + k] = tool_srgb8(v);
      }
    }
  /* The legend: each channel's ramp with the values its ends stand for
   * (positions by the box, local frame; normals -1 .. 1; linear colour). */
  static const char *names[3][3] = {{"X", "Y", "Z"}, {"X", "Y", "Z"}, {"R", "G", "B"}};
  tool_png_channel legend[3];
  for (int k = 0; k < 3; k++) {
    legend[k] = (tool_png_channel){names[mode][k], k, mode == 2, 0, 1};
    if (mode == 0) {
      double r = g->bbox_max[k] - g->bbox_min[k];
      legend[k].lo = r > 0 ? g->bbox_min[k] : g->bbox_min[k] - 0.5;
      legend[k].hi = r > 0 ? g->bbox_max[k] : g->bbox_min[k] + 0.5;
    } else if (mode == 1) {
      legend[k].lo = -1;
    }
  }
  static const char *labels[3] = {"P (local frame) as RGB", "N as RGB", "RGB (linear)"};
  gf_status s = tool_png_write_channels(out, n, n, rgb, 3 * (size_t)n, labels[mode], 3, legend,
                                        NULL, &err);
  free(rgb);
  return s ? tool_fail(&err) : TOOL_EXIT_OK;
}

int inspect_gimage_exr(const char *path, const void *data, size_t size, const inspect_options *o) {
  gf_error err = {0};
  gf_exr_info info;
  gf_gimage *g = NULL;
  const char *shown = path; /* "-" in the report */
  path = tool_input_name(path);
  if (gf_exr_read_info(data, size, path, &info, &err) ||
      gf_gimage_read_memory(data, size, path, &g, &err)) {
    return tool_fail(&err);
  }
  findings f;
  check(&info, g, &f);
  gf_gimage_topology topo;
  if (gf_gimage_topology_of(g, &topo, &err)) {
    gf_gimage_free(g);
    return tool_fail(&err);
  }
  int watertight = topo.boundary_edges == 0 && topo.nonmanifold_edges == 0;
  double d[3], diag = 0;
  for (int k = 0; k < 3; k++)
    d[k] = g->bbox_max[k] - g->bbox_min[k], diag += d[k] * d[k];
  diag = sqrt(diag);
  char hash[17];
  snprintf(hash, sizeof hash, "%016llx", (unsigned long long)info.source_hash);
  int nch = info.channel_count < GF_EXR_MAX_CHANNELS ? info.channel_count : GF_EXR_MAX_CHANNELS;
  if (o->json) {
    tool_json j;
    json_begin(&j, stdout, 0);
    json_object_begin(&j);
    json_key(&j, "file"), json_string(&j, shown);
    json_key(&j, "kind"), json_string(&j, "gimage");
    json_key(&j, "size"), json_uint(&j, g->size);
    json_key(&j, "channels");
    json_array_begin(&j);
    for (int i = 0; i < nch; i++)
      json_string(&j, info.channels[i]);
    json_array_end(&j);
    json_key(&j, "has_normals"), json_bool(&j, g->normals != NULL);
    json_key(&j, "has_colors"), json_bool(&j, g->colors != NULL);
    json_key(&j, "compression"), json_string(&j, info.compression_name);
    if (info.gimage_version >= 0) {
      json_format_version(&j, info.gimage_version / 100, info.gimage_version % 100);
    } else {
      json_key(&j, "format_version");
      json_null(&j);
    }
    json_key(&j, "software"), json_string(&j, info.software);
    json_key(&j, "source_hash");
    if (info.has_source_hash)
      json_string(&j, hash);
    else
      json_null(&j);
    json_key(&j, "bbox_min"), json_doubles(&j, g->bbox_min, 3);
    json_key(&j, "bbox_max"), json_doubles(&j, g->bbox_max, 3);
    json_key(&j, "origin"), json_doubles(&j, g->origin, 3);
    json_key(&j, "diagonal"), json_double(&j, diag);
    json_key(&j, "bounds_match"), json_bool(&j, f.bounds_match);
    json_key(&j, "seam_step");
    if (info.seam_step >= 0)
      json_int(&j, info.seam_step);
    else
      json_null(&j);
    json_key(&j, "seam_aligned");
    if (info.seam_aligned >= 0)
      json_bool(&j, info.seam_aligned);
    else
      json_null(&j);
    json_key(&j, "welded_vertices"), json_uint(&j, topo.welded_vertices);
    json_key(&j, "degenerate_triangles"), json_uint(&j, topo.degenerate_triangles);
    json_key(&j, "edges"), json_uint(&j, topo.edges);
    json_key(&j, "boundary_edges"), json_uint(&j, topo.boundary_edges);
    json_key(&j, "nonmanifold_edges"), json_uint(&j, topo.nonmanifold_edges);
    json_key(&j, "inconsistent_edges"), json_uint(&j, topo.inconsistent_edges);
    json_key(&j, "watertight"), json_bool(&j, watertight);
    json_key(&j, "nonunit_normals"), json_uint(&j, f.nonunit_normals);
    json_key(&j, "valid"), json_bool(&j, f.count == 0);
    json_key(&j, "problems");
    json_array_begin(&j);
    for (int i = 0; i < f.count; i++)
      json_string(&j, f.problems[i]);
    json_array_end(&j);
    json_object_end(&j);
    json_end(&j);
  } else if (!o->args->quiet) {
    FILE *out = INSPECT_OUT;
    char version[32] = "unversioned";
    if (info.gimage_version >= 0)
      snprintf(version, sizeof version, "%d.%d", info.gimage_version / 100,
               info.gimage_version % 100);
    fprintf(out, "%s: geometry image %u x %u (format %s, %s compression)\n", path, g->size, g->size,
           version, info.compression_name);
    fprintf(out, "  channels      ");
    for (int i = 0; i < nch; i++)
      fprintf(out, "%s%s", i ? " " : "", info.channels[i]);
    fprintf(out, "\n  bbox          [%.9g %.9g %.9g] .. [%.9g %.9g %.9g], diagonal %.6g (relative to "
           "the origin)\n",
           g->bbox_min[0], g->bbox_min[1], g->bbox_min[2], g->bbox_max[0], g->bbox_max[1],
           g->bbox_max[2], diag);
    fprintf(out, "  origin        %.17g %.17g %.17g\n", g->origin[0], g->origin[1], g->origin[2]);
    if (info.has_source_hash)
      fprintf(out, "  source hash   %s\n", hash);
    if (info.software[0])
      fprintf(out, "  software      %s\n", info.software);
    if (info.seam_step >= 0)
      fprintf(out, "  seam          step %d, %s\n", info.seam_step,
             info.seam_aligned == 1 ? "mates copied (watertight along the cut)"
                                    : "not aligned with the pixels");
    fprintf(out, "  mesh          %zu welded vertices, %zu edges, %zu degenerate triangles\n",
           topo.welded_vertices, topo.edges, topo.degenerate_triangles);
    fprintf(out, "  watertight    %s (%zu boundary, %zu non-manifold, %zu inconsistent edges)\n",
           watertight ? "yes" : "no", topo.boundary_edges, topo.nonmanifold_edges,
           topo.inconsistent_edges);
    if (!f.count)
      fprintf(out, "  problems      none\n");
    for (int i = 0; i < f.count; i++)
      fprintf(out, "  problem       %s\n", f.problems[i]);
  }
  int rc = TOOL_EXIT_OK;
  if (o->png)
    rc = write_png(path, g, o->channel, o->png);
  if (f.count && rc == TOOL_EXIT_OK) {
    tool_error("%s: %d problem%s with the geometry image", path, f.count, f.count == 1 ? "" : "s");
    rc = TOOL_EXIT_FAILURE;
  }
  gf_gimage_free(g);
  return rc;
}
