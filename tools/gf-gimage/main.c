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
    {OPT_TEXTURE_MESH, 0, "texture-mesh", "MESH",
     "the original mesh whose uv address --texture, or a glTF with its own texture"},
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
  static const struct {
    const char *name;
    gf_gimage_compression value;
  } codes[] = {{"zip", GF_GIMAGE_COMPRESSION_ZIP},   {"none", GF_GIMAGE_COMPRESSION_NONE},
               {"zips", GF_GIMAGE_COMPRESSION_ZIPS}, {"piz", GF_GIMAGE_COMPRESSION_PIZ},
               {"rle", GF_GIMAGE_COMPRESSION_RLE}};
  for (size_t i = 0; i < sizeof codes / sizeof *codes; i++)
    if (strcmp(v, codes[i].name) == 0)
      return (int)codes[i].value;
  tool_usage_error("--compression: unknown compression '%s' (zip, zips, piz, rle or none)", v);
}

/* A PNG as linear RGB floats, through libpng's simplified API (which
 * undoes the sRGB encoding when asked for linear output). Returns
 * TOOL_EXIT_OK, or TOOL_EXIT_FAILURE after saying why. */
static int read_texture(const char *path, gf_gimage_texture *tex, float **store) {
  png_image im;
  memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path)) {
    tool_error("%s: cannot read the texture: %s", path, im.message);
    return TOOL_EXIT_FAILURE;
  }
  if (im.width == 0 || im.height == 0 || im.width > 16384 || im.height > 16384) {
    tool_error("%s: texture of %u x %u pixels (at most 16384 x 16384)", path, im.width, im.height);
    png_image_free(&im);
    return TOOL_EXIT_FAILURE;
  }
  im.format = PNG_FORMAT_LINEAR_RGB;
  size_t count = (size_t)im.width * im.height * 3;
  uint16_t *px = malloc(count * sizeof *px);
  float *rgb = malloc(count * sizeof *rgb);
  if (!px || !rgb || !png_image_finish_read(&im, NULL, px, 0, NULL)) {
    tool_error("%s: cannot decode the texture: %s", path, px && rgb ? im.message : "out of memory");
    free(px), free(rgb);
    png_image_free(&im);
    return TOOL_EXIT_FAILURE;
  }
  for (size_t i = 0; i < count; i++)
    rgb[i] = px[i] / 65535.0f;
  free(px);
  tex->width = im.width;
  tex->height = im.height;
  tex->rgb = rgb;
  *store = rgb;
  return TOOL_EXIT_OK;
}

/* What the command line asks for, besides the shared options. */
typedef struct settings {
  const char *in;   /* the input mesh's path, "-" for standard input */
  const char *name; /* the input, for messages */
  uint32_t size;
  int size_given;
  double target; /* --target-error, or -1 */
  int use_rms;   /* --metric rms */
  uint32_t max_size;
  int max_size_given, metric_given;
  int no_error;
  int compression; /* a gf_gimage_compression */
  unsigned omit;   /* GF_MESH_NORMAL, GF_MESH_COLOR */
  const char *texture, *texture_mesh;
} settings;

typedef struct trial {
  uint32_t size;
  double seconds;
  gf_gimage_error_report err;
} trial;

#define MAX_TRIED 64

/* Everything one run holds; released by run_free(). */
typedef struct run_state {
  const settings *set;
  const tool_args *args;
  gf_mesh *mesh;
  gf_mesh *texture_mesh; /* --texture-mesh, or NULL */
  gf_gimage_texture texture;
  float *texture_store;
  gf_gimage_options gopt;
  gf_gimage_error_options eopt;
  tool_progress progress;
  gf_gimage *img;
  gf_gimage_report rep;
  trial final;
  trial tried[MAX_TRIED]; /* --target-error's sizes, in the order tried */
  int ntried;
  double read_seconds, write_seconds;
} run_state;

static void parse_args(int argc, char **argv, tool_args *args, settings *set) {
  tool_init(args, &info, argc, argv);
  memset(set, 0, sizeof *set);
  set->size = GF_GIMAGE_DEFAULT_SIZE;
  set->max_size = 1025;
  set->target = -1;
  const char *value;
  int id;
  while ((id = tool_next_option(args, &value))) {
    switch (id) {
    case OPT_SIZE:
      set->size =
          (uint32_t)tool_parse_long("--size", value, GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE);
      set->size_given = 1;
      break;
    case OPT_TARGET: set->target = tool_parse_double("--target-error", value, 1e-9, 1); break;
    case OPT_METRIC:
      if (strcmp(value, "rms") == 0)
        set->use_rms = 1;
      else if (strcmp(value, "hausdorff") == 0)
        set->use_rms = 0;
      else
        tool_usage_error("--metric: '%s' is not hausdorff or rms", value);
      set->metric_given = 1;
      break;
    case OPT_MAX_SIZE:
      set->max_size = (uint32_t)tool_parse_long("--max-size", value, GF_GIMAGE_MIN_SIZE,
                                                GF_GIMAGE_MAX_MEASURED_SIZE);
      set->max_size_given = 1;
      break;
    case OPT_NO_NORMALS: set->omit |= GF_MESH_NORMAL; break;
    case OPT_NO_COLOR: set->omit |= GF_MESH_COLOR; break;
    case OPT_TEXTURE: set->texture = value; break;
    case OPT_TEXTURE_MESH: set->texture_mesh = value; break;
    case OPT_COMPRESSION: set->compression = parse_compression(value); break;
    case OPT_NO_ERROR: set->no_error = 1; break;
    default: break;
    }
  }
}

/* The combinations the options exclude (exit 2). */
static void check_args(const tool_args *args, settings *set) {
  if (args->operand_count != 1)
    tool_usage_error("expected one input mesh, got %d", args->operand_count);
  tool_check_output_ext(args, "OUT.exr", "exr", 1);
  if (set->target > 0 && set->size_given)
    tool_usage_error("--size and --target-error exclude each other");
  if (set->target < 0 && (set->metric_given || set->max_size_given))
    tool_usage_error("--metric and --max-size apply to --target-error only");
  if (set->target > 0 && set->no_error)
    tool_usage_error("--target-error needs the error: drop --no-error");
  if (set->texture && !set->texture_mesh)
    tool_usage_error("--texture needs --texture-mesh (the original textured mesh)");
  if (set->texture_mesh && (set->omit & GF_MESH_COLOR))
    tool_usage_error("%s and --no-color exclude each other",
                     set->texture ? "--texture" : "--texture-mesh");
  set->in = args->operands[0];
  set->name = tool_input_name(set->in);
}

/* The mesh, and the texture with its mesh when asked. */
static int read_inputs(run_state *st) {
  const settings *set = st->set;
  gf_error err = {0};
  double t0 = tool_seconds();
  /* A parameterized mesh's duplicated vertices are its cut, and a textured
   * mesh's are its texture seams: glTF input keeps every vertex as stored
   * (a .glb gf-param wrote gives the image its .obj gives). */
  gf_mesh_read_options ro = {0};
  ro.gltf_keep_vertices = 1;
  if (gf_mesh_read(set->in, &ro, &st->mesh, &err))
    return tool_fail(&err);
  st->read_seconds = tool_seconds() - t0;
  if (!st->mesh->uv) {
    tool_error("%s: the mesh has no uv: a geometry image needs a parameterization onto the unit "
               "square (run gf-param first)",
               set->name);
    return TOOL_EXIT_FAILURE;
  }
  if (!set->texture_mesh)
    return TOOL_EXIT_OK;
  if (gf_mesh_read(set->texture_mesh, &ro, &st->texture_mesh, &err))
    return tool_fail(&err);
  if (set->texture)
    return read_texture(set->texture, &st->texture, &st->texture_store);
  /* No --texture: a glTF --texture-mesh's own base-colour texture. */
  gf_mesh_texture *bc = NULL;
  if (gf_mesh_read_base_color(set->texture_mesh, NULL, &bc, &err))
    return tool_fail(&err);
  st->texture = (gf_gimage_texture){bc->width, bc->height, bc->rgb};
  st->texture_store = bc->rgb;
  bc->rgb = NULL;
  gf_mesh_texture_free(bc);
  return TOOL_EXIT_OK;
}

/* Resamples at size n; measures when asked. A failure's message names the
 * input (the writer names the output itself). */
static gf_status build(run_state *st, uint32_t n, int measure, gf_gimage **out, trial *t,
                       gf_error *err) {
  st->gopt.size = n;
  double t0 = tool_seconds();
  gf_status s = gf_gimage_build(st->mesh, &st->gopt, out, &st->rep, err);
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
    gf_error_prefix(err, st->set->name);
  return s;
}

static double metric_of(const trial *t, int rms) {
  return rms ? t->err.rms : t->err.hausdorff;
}

/* --target-error: sizes k*L+1 keep the seam on pixels. The error is taken to
 * fall with N (it does, but for noise): grow k geometrically until E is met,
 * then bisect between the last miss and the first hit. */
static int search_size(run_state *st, uint32_t *size) {
  const settings *set = st->set;
  gf_error err = {0};
  uint32_t step = 0;
  if (gf_gimage_seam_step(st->mesh, &step, &err)) {
    gf_error_prefix(&err, set->name);
    return tool_fail(&err);
  }
  uint32_t L = step ? step : 1;
  long kmax = (long)(set->max_size - 1) / L;
  if (kmax < 1) {
    tool_error("%s: --max-size %u is below the seam step %u plus one", set->name, set->max_size, L);
    return TOOL_EXIT_FAILURE;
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
    if (build(st, (uint32_t)(k * L + 1), 1, &g, &t, &err))
      return tool_fail(&err);
    gf_gimage_free(g);
    if (st->ntried < MAX_TRIED)
      st->tried[st->ntried++] = t;
    if (st->args->verbose)
      tool_note(st->args, "%s: size %u: hausdorff %.4g, rms %.4g", set->name, t.size,
                t.err.hausdorff, t.err.rms);
    if (metric_of(&t, set->use_rms) <= set->target) {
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
    for (int i = 0; i < st->ntried; i++)
      if (metric_of(&st->tried[i], set->use_rms) < best)
        best = metric_of(&st->tried[i], set->use_rms);
    tool_progress_end(&st->progress);
    tool_error("%s: no size up to %u meets --target-error %g (%s %.4g at best)", set->name,
               (unsigned)(kmax * L + 1), set->target, set->use_rms ? "rms" : "hausdorff", best);
    return TOOL_EXIT_FAILURE;
  }
  *size = (uint32_t)(hi * L + 1);
  return TOOL_EXIT_OK;
}

/* The default size must keep the seam on pixels: 257 does for L <= 256, a
 * larger L gets L + 1. */
static int default_size(run_state *st, uint32_t *size) {
  gf_error err = {0};
  uint32_t step = 0;
  if (gf_gimage_seam_step(st->mesh, &step, &err)) {
    gf_error_prefix(&err, st->set->name);
    return tool_fail(&err);
  }
  if (step > GF_GIMAGE_DEFAULT_SIZE - 1 && step < GF_GIMAGE_MAX_SIZE) {
    *size = step + 1;
    tool_note(st->args, "%s: seam step %u: using --size %u so that the image is watertight",
              st->set->name, step, *size);
  }
  return TOOL_EXIT_OK;
}

static int choose_size(run_state *st, uint32_t *size, int *measure) {
  const settings *set = st->set;
  *size = set->size;
  *measure = !set->no_error;
  int rc = TOOL_EXIT_OK;
  if (set->target > 0)
    rc = search_size(st, size);
  else if (!set->size_given)
    rc = default_size(st, size);
  if (rc == TOOL_EXIT_OK && *measure && *size > GF_GIMAGE_MAX_MEASURED_SIZE) {
    tool_note(st->args, "%s: the error is not measured above %d pixels a side (memory)", set->name,
              GF_GIMAGE_MAX_MEASURED_SIZE);
    *measure = 0;
  }
  return rc;
}

/* The image at its size, measured when asked, with the texture's colors. */
static int resample(run_state *st, uint32_t size, int measure) {
  gf_error err = {0};
  if (build(st, size, measure, &st->img, &st->final, &err)) {
    tool_progress_end(&st->progress);
    return tool_fail(&err);
  }
  tool_progress_end(&st->progress);
  if (st->set->texture_mesh) {
    double t0 = tool_seconds();
    if (gf_gimage_apply_texture(st->img, st->texture_mesh, &st->texture, st->gopt.threads, &err))
      return tool_fail(&err);
    st->final.seconds += tool_seconds() - t0;
  }
  return TOOL_EXIT_OK;
}

static void warn_seam(const run_state *st, uint32_t size) {
  const gf_gimage_report *rep = &st->rep;
  if (rep->seam_aligned || st->args->quiet)
    return;
  if (rep->seam_step > 1 && (size - 1) % rep->seam_step)
    tool_error("warning: %s: the seam step %u does not divide N-1 = %u: the image is not "
               "watertight along the cut (use a size k*%u+1, e.g. %u)",
               st->set->name, rep->seam_step, size - 1, rep->seam_step,
               ((size - 1) / rep->seam_step + 1) * rep->seam_step + 1);
  else
    tool_error("warning: %s: %zu of %zu seam segments could not be matched pixel to pixel: "
               "the image is not watertight along the cut",
               st->set->name, rep->seam_segments - rep->seam_segments_copied, rep->seam_segments);
}

static int write_image(run_state *st) {
  gf_gimage_write_options wo = {0};
  wo.compression = (gf_gimage_compression)st->set->compression;
  wo.software = "gf-gimage " GF_VERSION_STRING;
  wo.seam_step = st->rep.seam_step;
  wo.seam_aligned = st->rep.seam_aligned;
  gf_error err = {0};
  double t0 = tool_seconds();
  if (gf_gimage_write(st->args->output, st->img, &wo, &err))
    return tool_fail(&err);
  st->write_seconds = tool_seconds() - t0;
  return TOOL_EXIT_OK;
}

/* The one-line summary on stderr. */
static void note_result(const run_state *st, int measured) {
  const trial *f = &st->final;
  if (st->args->quiet)
    return;
  tool_verbose(st->args, "read %.3f s, resample%s %.3f s, write %.3f s, %d threads",
               st->read_seconds, measured ? " and measure" : "", f->seconds, st->write_seconds,
               st->gopt.threads);
  if (!measured)
    tool_note(st->args, "%s: %ux%u from %zu faces in %.3f s", st->args->output, f->size, f->size,
              st->mesh->face_count, f->seconds);
  else
    tool_note(st->args,
              "%s: %ux%u from %zu faces in %.3f s; hausdorff %.3g, rms %.3g of the diagonal "
              "(psnr %.1f dB), normals %.2f deg",
              st->args->output, f->size, f->size, st->mesh->face_count, f->seconds,
              f->err.hausdorff, f->err.rms, f->err.psnr, f->err.normal_error_deg);
}

/* --target-error's part of the report: the target and every size tried. */
static void report_search(tool_json *j, const run_state *st) {
  const report_field search[] = {
      REPORT_D("target_error", st->set->target),
      REPORT_S("metric", st->set->use_rms ? "rms" : "hausdorff"),
  };
  report_fields(j, search, REPORT_COUNT(search));
  json_key(j, "tried");
  json_array_begin(j);
  for (int i = 0; i < st->ntried; i++) {
    const report_field t[] = {
        REPORT_U("size", st->tried[i].size),
        REPORT_D("hausdorff", st->tried[i].err.hausdorff),
        REPORT_D("rms", st->tried[i].err.rms),
    };
    json_object_begin(j);
    report_fields(j, t, REPORT_COUNT(t));
    json_object_end(j);
  }
  json_array_end(j);
}

/* --json: one object on stdout. */
static void report_json(const run_state *st, int measured) {
  const gf_gimage_error_report *e = &st->final.err;
  const gf_gimage_report *rep = &st->rep;
  char version[16];
  snprintf(version, sizeof version, "%d.%d", GF_GIMAGE_FORMAT_VERSION / 100,
           GF_GIMAGE_FORMAT_VERSION % 100);
  const report_field head[] = {
      REPORT_S("format_version", version),
      REPORT_U("vertices", st->mesh->vertex_count),
      REPORT_U("faces", st->mesh->face_count),
      REPORT_U("size", st->final.size),
      REPORT_D("seconds", st->final.seconds),
      REPORT_D("read_seconds", st->read_seconds),
      REPORT_D("write_seconds", st->write_seconds),
      REPORT_I("threads", st->gopt.threads),
      REPORT_B("normals", st->img->normals != NULL),
      REPORT_B("colors", st->img->colors != NULL),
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
      REPORT_D("uv_area", rep->uv_area),
      REPORT_U("zero_area_faces", rep->zero_area_faces),
      REPORT_U("snapped_pixels", rep->snapped_pixels),
      REPORT_U("outside_pixels", rep->outside_pixels),
      REPORT_U("boundary_edges", rep->boundary_edges),
      REPORT_U("open_boundary_edges", rep->open_boundary_edges),
      REPORT_U("seam_step", rep->seam_step),
      REPORT_U("seam_segments", rep->seam_segments),
      REPORT_U("seam_segments_copied", rep->seam_segments_copied),
      REPORT_U("seam_pixels", rep->seam_pixels),
      REPORT_D("seam_max_gap", rep->seam_max_gap),
      REPORT_B("seam_aligned", rep->seam_aligned),
  };
  tool_json j;
  report_begin(&j, st->set->in, st->args->output);
  report_fields(&j, head, REPORT_COUNT(head));
  if (measured)
    report_fields(&j, error, REPORT_COUNT(error));
  report_fields(&j, raster, REPORT_COUNT(raster));
  if (st->set->target > 0)
    report_search(&j, st);
  report_end(&j);
}

static void run_free(run_state *st) {
  gf_gimage_free(st->img);
  gf_mesh_free(st->mesh);
  gf_mesh_free(st->texture_mesh);
  free(st->texture_store);
}

static int run(run_state *st) {
  int rc = read_inputs(st);
  if (rc != TOOL_EXIT_OK)
    return rc;
  st->gopt.omit = st->set->omit;
  st->gopt.threads = tool_threads(st->args);
  st->eopt.threads = st->gopt.threads;
  tool_progress_begin(&st->progress, st->args, "measuring");
  st->eopt.progress = tool_progress_callback;
  st->eopt.progress_user = &st->progress;
  uint32_t size;
  int measure;
  if ((rc = choose_size(st, &size, &measure)) != TOOL_EXIT_OK ||
      (rc = resample(st, size, measure)) != TOOL_EXIT_OK)
    return rc;
  warn_seam(st, size);
  if ((rc = write_image(st)) != TOOL_EXIT_OK)
    return rc;
  note_result(st, measure);
  if (st->args->json)
    report_json(st, measure);
  return TOOL_EXIT_OK;
}

int main(int argc, char **argv) {
  tool_args args;
  settings set;
  parse_args(argc, argv, &args, &set);
  check_args(&args, &set);
  run_state st;
  memset(&st, 0, sizeof st);
  st.set = &set;
  st.args = &args;
  int rc = run(&st);
  run_free(&st);
  free(args.operands);
  return rc;
}
