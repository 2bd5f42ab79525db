/* gf-gimage: resample a parameterized mesh (gf-param's output) into an N x N
 * geometry image (Gu, Gortler and Hoppe 2002) written as OpenEXR, and
 * measure how far its surface is from the mesh. */
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"
#include "gf/io.h"
#include "gf/mesh.h"
#include "report.h"
#include "tool.h"

enum {
  OPT_SIZE = 100,
  OPT_TARGET,
  OPT_METRIC,
  OPT_MAX_SIZE,
  OPT_NO_NORMALS,
  OPT_NO_COLOR,
  OPT_TEXTURE,
  OPT_TEXTURE_MESH,
  OPT_COMPRESSION,
  OPT_NO_ERROR
};

static const tool_option options[] = {
    TOOL_OPT_HELP,
    TOOL_OPT_VERSION,
    TOOL_OPT_QUIET,
    TOOL_OPT_VERBOSE,
    TOOL_OPT_OUTPUT("write the geometry image to FILE (.exr; - for standard output)"),
    TOOL_OPT_JSON("print the sizes, timings and errors as one JSON object on stdout"),
    TOOL_OPT_THREADS,
    TOOL_OPT_PROGRESS,
    {OPT_SIZE, 's', "size", "N", "N x N pixels (default 257, or L+1 for a seam step L > 256)"},
    {OPT_TARGET, 0, "target-error", "E",
     "pick the smallest size whose error meets E (a fraction of the diagonal)"},
    {OPT_METRIC, 0, "metric", "M", "the error --target-error bounds: hausdorff (default) or rms"},
    {OPT_MAX_SIZE, 0, "max-size", "N", "the largest size --target-error tries (default 1025)"},
    {OPT_NO_NORMALS, 0, "no-normals", NULL, "leave out the normal channels N.X N.Y N.Z"},
    {OPT_NO_COLOR, 0, "no-color", NULL, "leave out the color channels R G B"},
    {OPT_TEXTURE, 0, "texture", "PNG", "colors from a texture, looked up through --texture-mesh"},
    {OPT_TEXTURE_MESH, 0, "texture-mesh", "MESH", "the original mesh whose uv address --texture"},
    {OPT_COMPRESSION, 0, "compression", "C",
     "EXR compression: zip (default), zips, piz, rle or none"},
    {OPT_NO_ERROR, 0, "no-error", NULL, "do not measure the error against the mesh"},
    {0, 0, NULL, NULL, NULL}};

static const tool_info info = {
    "gf-gimage", "[OPTIONS] IN -o OUT.exr",
    "Resample a mesh parameterized onto the unit square into an N x N geometry image (OpenEXR).",
    "IN must have uv in [0,1]^2 with no flipped triangle (gf-param's output). Pixel (x, y)\n"
    "holds the surface point at uv = (x/(N-1), y/(N-1)) in channels P.X P.Y P.Z, with unit\n"
    "normals N.X N.Y N.Z and, when IN has vertex colors or a texture is given, R G B.\n"
    "Where the cut's two sides meet on the border, mated pixels are made bitwise equal, so\n"
    "the image of a closed mesh is watertight when the seam step L divides N-1 (as the\n"
    "default size always does). The error of the image's surface against IN (Hausdorff,\n"
    "RMS, PSNR, normals) is measured and shown unless --no-error.",
    options};

static int parse_compression(const char *v) {
  static const char *names[] = {"zip", "none", "zips", "piz", "rle"};
  for (int i = 0; i < 5; i++)
    if (strcmp(v, names[i]) == 0)
      return i;
  tool_usage_error("--compression: unknown compression '%s' (zip, zips, piz, rle or none)", v);
}

/* A PNG as linear RGB floats, through libpng's simplified API (which
 * undoes the sRGB encoding when asked for linear output). */
static int read_texture(const char *path, gf_gimage_texture *tex, float **store) {
  png_image im;
  memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path)) {
    tool_error("%s: cannot read the texture: %s", path, im.message);
    return -1;
  }
  if (im.width == 0 || im.height == 0 || im.width > 16384 || im.height > 16384) {
    tool_error("%s: texture of %u x %u pixels (at most 16384 x 16384)", path, im.width, im.height);
    png_image_free(&im);
    return -1;
  }
  im.format = PNG_FORMAT_LINEAR_RGB;
  size_t count = (size_t)im.width * im.height * 3;
  uint16_t *px = malloc(count * sizeof *px);
  float *rgb = malloc(count * sizeof *rgb);
  if (!px || !rgb || !png_image_finish_read(&im, NULL, px, 0, NULL)) {
    tool_error("%s: cannot decode the texture: %s", path, px && rgb ? im.message : "out of memory");
    free(px), free(rgb);
    png_image_free(&im);
    return -1;
  }
  for (size_t i = 0; i < count; i++)
    rgb[i] = px[i] / 65535.0f;
  free(px);
  tex->width = im.width;
  tex->height = im.height;
  tex->rgb = rgb;
  *store = rgb;
  return 0;
}

typedef struct trial {
  uint32_t size;
  double seconds;
  gf_gimage_error_stats err;
} trial;

typedef struct run_state {
  const char *name; /* of the input, for messages */
  const gf_mesh *mesh;
  gf_gimage_options gopt;
  gf_gimage_error_options eopt;
  const tool_args *args;
} run_state;

/* Resamples at size n; measures when asked. A failure's message names the
 * input (the writer names the output itself). */
static gf_status build(run_state *st, uint32_t n, int measure, gf_gimage **out,
                       gf_gimage_report *rep, trial *t, gf_error *err) {
  st->gopt.size = n;
  double t0 = tool_seconds();
  gf_status s = gf_gimage_from_mesh(st->mesh, &st->gopt, out, rep, err);
  t->size = n;
  t->seconds = tool_seconds() - t0;
  memset(&t->err, 0, sizeof t->err);
  if (!s && measure) {
    s = gf_gimage_measure_error(*out, st->mesh, &st->eopt, &t->err, err);
    if (s) {
      gf_gimage_free(*out);
      *out = NULL;
    }
  }
  if (s)
    gf_error_prefix(err, st->name);
  return s;
}

static double metric_of(const trial *t, int rms) {
  return rms ? t->err.rms : t->err.hausdorff;
}

int main(int argc, char **argv) {
  tool_args args;
  tool_init(&args, &info, argc, argv);
  const char *value;
  int id;
  uint32_t size = GF_GIMAGE_DEFAULT_SIZE;
  int size_given = 0, use_rms = 0, no_error = 0, compression = 0;
  uint32_t max_size = 1025;
  double target = -1;
  unsigned omit = 0;
  const char *texture = NULL, *texture_mesh = NULL;
  while ((id = tool_next_option(&args, &value))) {
    switch (id) {
    case OPT_SIZE:
      size = (uint32_t)tool_parse_long("--size", value, GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE);
      size_given = 1;
      break;
    case OPT_TARGET: target = tool_parse_double("--target-error", value, 1e-9, 1); break;
    case OPT_METRIC:
      if (strcmp(value, "rms") == 0)
        use_rms = 1;
      else if (strcmp(value, "hausdorff") == 0)
        use_rms = 0;
      else
        tool_usage_error("--metric: '%s' is not hausdorff or rms", value);
      break;
    case OPT_MAX_SIZE:
      max_size = (uint32_t)tool_parse_long("--max-size", value, GF_GIMAGE_MIN_SIZE,
                                           GF_GIMAGE_MAX_MEASURED_SIZE);
      break;
    case OPT_NO_NORMALS: omit |= GF_MESH_NORMAL; break;
    case OPT_NO_COLOR: omit |= GF_MESH_COLOR; break;
    case OPT_TEXTURE: texture = value; break;
    case OPT_TEXTURE_MESH: texture_mesh = value; break;
    case OPT_COMPRESSION: compression = parse_compression(value); break;
    case OPT_NO_ERROR: no_error = 1; break;
    default: break;
    }
  }
  if (args.operand_count != 1)
    tool_usage_error("expected one input mesh, got %d", args.operand_count);
  if (!args.output)
    tool_usage_error("no output file (-o OUT.exr, or -o - for standard output)");
  if (args.json && strcmp(args.output, "-") == 0)
    tool_usage_error("--json and -o - both want standard output");
  if (target > 0 && size_given)
    tool_usage_error("--size and --target-error exclude each other");
  if (target > 0 && no_error)
    tool_usage_error("--target-error needs the error: drop --no-error");
  if (texture && !texture_mesh)
    tool_usage_error("--texture needs --texture-mesh (the original textured mesh)");
  if (texture_mesh && !texture)
    tool_usage_error("--texture-mesh needs --texture");
  if (texture && (omit & GF_MESH_COLOR))
    tool_usage_error("--texture and --no-color exclude each other");
  const char *in = args.operands[0];

  gf_error err = {0};
  gf_mesh *mesh = NULL;
  double t_read = tool_seconds();
  if (gf_mesh_read(in, NULL, &mesh, &err))
    return tool_fail(&err);
  t_read = tool_seconds() - t_read;
  const char *name = strcmp(in, "-") == 0 ? "standard input" : in;
  if (!mesh->uv) {
    tool_error("%s: the mesh has no uv: a geometry image needs a parameterization onto the unit "
               "square (run gf-param first)",
               name);
    gf_mesh_free(mesh);
    return TOOL_EXIT_FAILURE;
  }
  gf_mesh *tmesh = NULL;
  gf_gimage_texture tex = {0};
  float *tex_store = NULL;
  if (texture) {
    if (gf_mesh_read(texture_mesh, NULL, &tmesh, &err)) {
      gf_mesh_free(mesh);
      return tool_fail(&err);
    }
    if (read_texture(texture, &tex, &tex_store)) {
      gf_mesh_free(mesh), gf_mesh_free(tmesh);
      return TOOL_EXIT_FAILURE;
    }
  }

  run_state st;
  memset(&st, 0, sizeof st);
  st.name = name;
  st.mesh = mesh;
  st.args = &args;
  st.gopt.omit = omit;
  st.gopt.threads = tool_threads(&args);
  st.eopt.threads = st.gopt.threads;
  tool_progress prog;
  tool_progress_begin(&prog, &args, "measuring");
  st.eopt.progress = tool_progress_callback;
  st.eopt.progress_user = &prog;

  int rc = TOOL_EXIT_OK;
  gf_gimage *img = NULL;
  gf_gimage_report rep;
  trial final = {0};
  trial tried[64];
  int ntried = 0;
  uint32_t step = 0;
  if (target > 0) {
    /* Sizes k*L+1 keep the seam on pixels. The error is taken to fall with
     * N (it does, but for noise): grow k geometrically until E is met, then
     * bisect between the last miss and the first hit. */
    if (gf_gimage_seam_step(mesh, &step, &err)) {
      gf_error_prefix(&err, name);
      rc = tool_fail(&err);
      goto out;
    }
    uint32_t L = step ? step : 1;
    long kmax = (long)(max_size - 1) / L;
    if (kmax < 1) {
      tool_error("%s: --max-size %u is below the seam step %u plus one", name, max_size, L);
      rc = TOOL_EXIT_FAILURE;
      goto out;
    }
    long lo = 0, hi = -1; /* k = lo misses (0: none tried), k = hi meets */
    long k = (16 + L - 1) / L;
    if (k < 1)
      k = 1;
    if (k > kmax)
      k = kmax;
    for (;;) {
      gf_gimage *g = NULL;
      trial t;
      if (build(&st, (uint32_t)(k * L + 1), 1, &g, &rep, &t, &err)) {
        rc = tool_fail(&err);
        goto out;
      }
      gf_gimage_free(g);
      if (ntried < 64)
        tried[ntried++] = t;
      if (args.verbose)
        tool_note(&args, "%s: size %u: hausdorff %.4g, rms %.4g", name, t.size, t.err.hausdorff,
                  t.err.rms);
      if (metric_of(&t, use_rms) <= target) {
        hi = k;
        if (hi - lo <= 1)
          break;
        k = (lo + hi) / 2;
      } else {
        lo = k;
        if (hi < 0) {
          if (k == kmax)
            break;
          k = k * 2 > kmax ? kmax : k * 2;
        } else {
          if (hi - lo <= 1)
            break;
          k = (lo + hi) / 2;
        }
      }
    }
    if (hi < 0) {
      double best = INFINITY;
      for (int i = 0; i < ntried; i++)
        if (metric_of(&tried[i], use_rms) < best)
          best = metric_of(&tried[i], use_rms);
      tool_progress_end(&prog);
      tool_error("%s: no size up to %u meets --target-error %g (%s %.4g at best)", name,
                 (unsigned)(kmax * L + 1), target, use_rms ? "rms" : "hausdorff", best);
      rc = TOOL_EXIT_FAILURE;
      goto out;
    }
    size = (uint32_t)(hi * L + 1);
  }
  if (target <= 0 && !size_given) {
    /* The default must keep the seam on pixels: 257 does for L <= 256, a
     * larger L gets L + 1. */
    if (gf_gimage_seam_step(mesh, &step, &err)) {
      gf_error_prefix(&err, name);
      rc = tool_fail(&err);
      goto out;
    }
    if (step > GF_GIMAGE_DEFAULT_SIZE - 1 && step < GF_GIMAGE_MAX_SIZE) {
      size = step + 1;
      tool_note(&args, "%s: seam step %u: using --size %u so that the image is watertight", name,
                step, size);
    }
  }
  if (!no_error && size > GF_GIMAGE_MAX_MEASURED_SIZE) {
    tool_note(&args, "%s: the error is not measured above %d pixels a side (memory)", name,
              GF_GIMAGE_MAX_MEASURED_SIZE);
    no_error = 1;
  }
  if (build(&st, size, !no_error, &img, &rep, &final, &err)) {
    tool_progress_end(&prog);
    rc = tool_fail(&err);
    goto out;
  }
  tool_progress_end(&prog);
  if (texture) {
    double t0 = tool_seconds();
    if (gf_gimage_apply_texture(img, tmesh, &tex, st.gopt.threads, &err)) {
      rc = tool_fail(&err);
      goto out;
    }
    final.seconds += tool_seconds() - t0;
  }
  if (!rep.seam_aligned && !args.quiet) {
    if (rep.seam_step > 1 && (size - 1) % rep.seam_step)
      tool_error("warning: %s: the seam step %u does not divide N-1 = %u: the image is not "
                 "watertight along the cut (use a size k*%u+1, e.g. %u)",
                 name, rep.seam_step, size - 1, rep.seam_step,
                 ((size - 1) / rep.seam_step + 1) * rep.seam_step + 1);
    else
      tool_error("warning: %s: %zu of %zu seam segments could not be matched pixel to pixel: "
                 "the image is not watertight along the cut",
                 name, rep.seam_segments - rep.seam_segments_copied, rep.seam_segments);
  }
  gf_gimage_write_options wo = {0};
  wo.compression = (gf_gimage_compression)compression;
  wo.software = "gf-gimage " GF_VERSION_STRING;
  wo.seam_step = rep.seam_step;
  wo.seam_aligned = rep.seam_aligned;
  double t_write = tool_seconds();
  if (gf_gimage_write(args.output, img, &wo, &err)) {
    rc = tool_fail(&err);
    goto out;
  }
  t_write = tool_seconds() - t_write;

  if (!args.quiet) {
    if (no_error)
      tool_note(&args, "%s: %ux%u from %zu faces in %.3f s", args.output, size, size,
                mesh->face_count, final.seconds);
    else
      tool_note(&args,
                "%s: %ux%u from %zu faces in %.3f s; hausdorff %.3g, rms %.3g of the diagonal "
                "(psnr %.1f dB), normals %.2f deg",
                args.output, size, size, mesh->face_count, final.seconds, final.err.hausdorff,
                final.err.rms, final.err.psnr, final.err.normal_error_deg);
  }
  if (args.json) {
    const gf_gimage_error_stats *e = &final.err;
    const report_field head[] = {
        REPORT_U("vertices", mesh->vertex_count),
        REPORT_U("faces", mesh->face_count),
        REPORT_U("size", size),
        REPORT_D("seconds", final.seconds),
        REPORT_D("read_seconds", t_read),
        REPORT_D("write_seconds", t_write),
        REPORT_I("threads", st.gopt.threads),
        REPORT_B("normals", img->normals != NULL),
        REPORT_B("colors", img->colors != NULL),
    };
    const report_field error[] = {
        REPORT_D("hausdorff", e->hausdorff),
        REPORT_D("rms", e->rms),
        REPORT_D("psnr", e->psnr),
        REPORT_D("normal_error_deg", e->normal_error_deg),
        REPORT_D("normal_error_max_deg", e->normal_error_max_deg),
        REPORT_D("hausdorff_image_to_mesh", e->hausdorff_image_to_mesh),
        REPORT_D("hausdorff_mesh_to_image", e->hausdorff_mesh_to_image),
        REPORT_D("rms_image_to_mesh", e->rms_image_to_mesh),
        REPORT_D("rms_mesh_to_image", e->rms_mesh_to_image),
        REPORT_D("diagonal", e->diagonal),
        REPORT_U("error_samples", e->image_samples + e->mesh_samples),
    };
    const report_field raster[] = {
        REPORT_D("uv_area", rep.uv_area),
        REPORT_U("zero_area_faces", rep.zero_area_faces),
        REPORT_U("snapped_pixels", rep.snapped_pixels),
        REPORT_U("outside_pixels", rep.outside_pixels),
        REPORT_U("boundary_edges", rep.boundary_edges),
        REPORT_U("open_boundary_edges", rep.open_boundary_edges),
        REPORT_U("seam_step", rep.seam_step),
        REPORT_U("seam_segments", rep.seam_segments),
        REPORT_U("seam_segments_copied", rep.seam_segments_copied),
        REPORT_U("seam_pixels", rep.seam_pixels),
        REPORT_D("seam_max_gap", rep.seam_max_gap),
        REPORT_B("seam_aligned", rep.seam_aligned),
    };
    tool_json j;
    report_begin(&j, in, args.output);
    report_fields(&j, head, REPORT_COUNT(head));
    if (!no_error)
      report_fields(&j, error, REPORT_COUNT(error));
    report_fields(&j, raster, REPORT_COUNT(raster));
    if (target > 0) {
      const report_field search[] = {
          REPORT_D("target_error", target),
          REPORT_S("metric", use_rms ? "rms" : "hausdorff"),
      };
      report_fields(&j, search, REPORT_COUNT(search));
      json_key(&j, "tried");
      json_array_begin(&j);
      for (int i = 0; i < ntried; i++) {
        const report_field t[] = {
            REPORT_U("size", tried[i].size),
            REPORT_D("hausdorff", tried[i].err.hausdorff),
            REPORT_D("rms", tried[i].err.rms),
        };
        json_object_begin(&j);
        report_fields(&j, t, REPORT_COUNT(t));
        json_object_end(&j);
      }
      json_array_end(&j);
    }
    report_end(&j);
  }
out:
  gf_gimage_free(img);
  gf_mesh_free(mesh);
  gf_mesh_free(tmesh);
  free(tex_store);
  free(args.operands);
  return rc;
}
