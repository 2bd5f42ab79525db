/* The interactive window of gf-view (window.h): GLFW, an orbit camera, and
 * instance editing from the keyboard. A frame is drawn only after an event
 * changed something, so an idle window costs nothing. */
#include "window.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- Replayed events (--play), parsed the same with or without GLFW ------- */

enum { EV_KEY, EV_DRAG, EV_WHEEL };
/* The keys the window handles, by their --play names. */
static const char *const play_keys[] = {"tab", "left", "right", "up",  "down", "pageup", "pagedown",
                                        "r",   "t",    "l",     "esc", "q",    "0",      "1",
                                        "2",   "3",    "4",     "5",   "6",    "7",      "8"};
enum { PLAY_KEY_COUNT = sizeof play_keys / sizeof *play_keys };

typedef struct play_event {
  int kind;
  int key; /* EV_KEY: index into play_keys */
  int shift;
  double dx, dy;
} play_event;

/* Parses one event of `len` bytes at `t`; 0 on success. */
static int play_parse_one(const char *t, size_t len, play_event *e) {
  char buf[64];
  if (len == 0 || len >= sizeof buf)
    return -1;
  memcpy(buf, t, len);
  buf[len] = 0;
  memset(e, 0, sizeof *e);
  char *end;
  if (!strncmp(buf, "drag:", 5)) {
    e->kind = EV_DRAG;
    e->dx = strtod(buf + 5, &end);
    if (end == buf + 5 || *end != ':')
      return -1;
    const char *y = end + 1;
    e->dy = strtod(y, &end);
    return end == y || *end || !(fabs(e->dx) <= 1e5 && fabs(e->dy) <= 1e5) ? -1 : 0;
  }
  if (!strncmp(buf, "wheel:", 6)) {
    e->kind = EV_WHEEL;
    e->dy = strtod(buf + 6, &end);
    return end == buf + 6 || *end || !(fabs(e->dy) <= 100) ? -1 : 0;
  }
  const char *name = buf;
  if (!strncmp(buf, "shift-", 6))
    e->shift = 1, name = buf + 6;
  for (int k = 0; k < PLAY_KEY_COUNT; k++)
    if (!strcmp(name, play_keys[k])) {
      e->kind = EV_KEY;
      e->key = k;
      return 0;
    }
  return -1;
}

/* Parses the whole list into events (NULL: count only); returns the count,
 * or -1 with the bad event in bad. */
static int play_parse(const char *play, play_event *events, char *bad, size_t bad_size) {
  int count = 0;
  const char *t = play;
  for (;;) {
    const char *c = strchr(t, ',');
    size_t len = c ? (size_t)(c - t) : strlen(t);
    play_event e;
    if (play_parse_one(t, len, &e)) {
      if (bad && bad_size)
        snprintf(bad, bad_size, "%.*s", (int)(len < 63 ? len : 63), t);
      return -1;
    }
    if (events)
      events[count] = e;
    count++;
    if (!c)
      return count;
    t = c + 1;
  }
}

int window_play_check(const char *play, char *bad, size_t bad_size) {
  return play_parse(play, NULL, bad, bad_size) < 0 ? -1 : 0;
}

#ifdef GFV_NO_WINDOW

int window_available(void) {
  return 0;
}

gf_status window_run(scene *s, const view_object *objects, const window_options *o,
                     window_report *report, gf_error *err) {
  (void)s, (void)objects, (void)o, (void)report;
  return gf_error_set(err, GF_ERR_UNSUPPORTED, "built without GLFW: no window");
}

#else

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#define PI 3.14159265358979323846

int window_available(void) {
  return 1;
}

typedef struct win_state {
  scene *s;
  int dirty;   /* the scene or the view changed */
  int refresh; /* the window system asks for the picture again */
  int selected;
  int retitle; /* the selection changed: a new title, but no frame */
  int dragging;
  double last_x, last_y;
  double yaw, pitch, distance; /* the eye around the target */
  int quiet;
} win_state;

/* The orbit's frame: up (the camera's, unit) and two unit axes a, b across
 * it, a built on whichever of x or y is farther from up. */
static void orbit_frame(const double cup[3], double up[3], double a[3], double b[3]) {
  double l = sqrt(cup[0] * cup[0] + cup[1] * cup[1] + cup[2] * cup[2]);
  for (int i = 0; i < 3; i++)
    up[i] = cup[i] / l;
  double ref[3] = {fabs(up[0]) < 0.9 ? 1.0 : 0.0, fabs(up[0]) < 0.9 ? 0.0 : 1.0, 0.0};
  a[0] = up[1] * ref[2] - up[2] * ref[1];
  a[1] = up[2] * ref[0] - up[0] * ref[2];
  a[2] = up[0] * ref[1] - up[1] * ref[0];
  l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  for (int i = 0; i < 3; i++)
    a[i] /= l;
  b[0] = up[1] * a[2] - up[2] * a[1];
  b[1] = up[2] * a[0] - up[0] * a[2];
  b[2] = up[0] * a[1] - up[1] * a[0];
}

static void camera_from_orbit(win_state *w) {
  scene_camera *c = &w->s->camera;
  double cp = cos(w->pitch), sp = sin(w->pitch);
  /* Orbit about the world's y axis when up is +y, else about the camera's up:
   * express the offset in a frame built on c->up. */
  double up[3], a[3], b[3];
  orbit_frame(c->up, up, a, b);
  for (int i = 0; i < 3; i++)
    c->eye[i] =
        c->target[i] + w->distance * (cp * (cos(w->yaw) * a[i] + sin(w->yaw) * b[i]) + sp * up[i]);
  w->dirty = 1;
}

static void orbit_from_camera(win_state *w) {
  scene_camera *c = &w->s->camera;
  double d[3], up[3], a[3], b[3];
  orbit_frame(c->up, up, a, b);
  for (int i = 0; i < 3; i++)
    d[i] = c->eye[i] - c->target[i];
  w->distance = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  double x = 0, y = 0, z = 0;
  for (int i = 0; i < 3; i++)
    x += d[i] * a[i], y += d[i] * b[i], z += d[i] * up[i];
  w->yaw = atan2(y, x);
  w->pitch = asin(fmax(-1.0, fmin(1.0, z / w->distance)));
}

static void on_key(GLFWwindow *win, int key, int scancode, int action, int mods) {
  (void)scancode;
  if (action != GLFW_PRESS && action != GLFW_REPEAT)
    return;
  win_state *w = glfwGetWindowUserPointer(win);
  scene *s = w->s;
  scene_instance *in = &s->instances[w->selected];
  double r[3], u[3], f[3];
  scene_camera_frame(s, r, u, f);
  double step = 0.05 * w->distance, sign = mods & GLFW_MOD_SHIFT ? -1 : 1;
  const double *axis = NULL;
  double amount = 0;
  switch (key) {
  case GLFW_KEY_ESCAPE:
  case GLFW_KEY_Q: glfwSetWindowShouldClose(win, GLFW_TRUE); return;
  case GLFW_KEY_TAB:
    w->selected = (w->selected + (sign > 0 ? 1 : s->instance_count - 1)) % s->instance_count;
    if (!w->quiet)
      fprintf(stderr, "gf-view: instance %d selected (%s)\n", w->selected,
              s->objects[s->instances[w->selected].object].name);
    w->retitle = 1;
    return;
  case GLFW_KEY_LEFT: axis = r, amount = -step; break;
  case GLFW_KEY_RIGHT: axis = r, amount = step; break;
  case GLFW_KEY_UP: axis = u, amount = step; break;
  case GLFW_KEY_DOWN: axis = u, amount = -step; break;
  case GLFW_KEY_PAGE_UP: axis = f, amount = step; break;
  case GLFW_KEY_PAGE_DOWN: axis = f, amount = -step; break;
  case GLFW_KEY_R:
    scene_instance_rotate(in, u, 10 * sign);
    w->dirty = 1;
    return;
  case GLFW_KEY_T:
    scene_instance_rotate(in, r, 10 * sign);
    w->dirty = 1;
    return;
  case GLFW_KEY_L:
    s->lookup = (scene_lookup)(((int)s->lookup + 1) % 3);
    w->dirty = 1;
    return;
  default:
    /* Setting the depth it already has changes nothing: no frame. */
    if (key >= GLFW_KEY_0 && key <= GLFW_KEY_8 && s->depth != key - GLFW_KEY_0) {
      s->depth = key - GLFW_KEY_0;
      w->dirty = 1;
    }
    return;
  }
  for (int i = 0; i < 3; i++)
    in->translate[i] += amount * axis[i];
  w->dirty = 1;
}

static void on_button(GLFWwindow *win, int button, int action, int mods) {
  (void)mods;
  win_state *w = glfwGetWindowUserPointer(win);
  if (button != GLFW_MOUSE_BUTTON_LEFT)
    return;
  w->dragging = action == GLFW_PRESS;
  glfwGetCursorPos(win, &w->last_x, &w->last_y);
}

/* A drag of (dx, dy) pixels: 0.01 radians a pixel, the pitch kept off the
 * poles so that the orbit frame stays defined. */
static void orbit_by(win_state *w, double dx, double dy) {
  w->yaw -= dx * 0.01;
  w->pitch += dy * 0.01;
  if (w->pitch > 1.5)
    w->pitch = 1.5;
  if (w->pitch < -1.5)
    w->pitch = -1.5;
  camera_from_orbit(w);
}

static void zoom_by(win_state *w, double steps) {
  w->distance *= pow(0.9, steps);
  camera_from_orbit(w);
}

static void on_cursor(GLFWwindow *win, double x, double y) {
  win_state *w = glfwGetWindowUserPointer(win);
  if (!w->dragging)
    return;
  orbit_by(w, x - w->last_x, y - w->last_y);
  w->last_x = x, w->last_y = y;
}

static void on_scroll(GLFWwindow *win, double dx, double dy) {
  (void)dx;
  win_state *w = glfwGetWindowUserPointer(win);
  zoom_by(w, dy);
}

/* The GLFW key of each play_keys entry, in its order. */
static const int play_glfw_keys[PLAY_KEY_COUNT] = {
    GLFW_KEY_TAB,     GLFW_KEY_LEFT,      GLFW_KEY_RIGHT, GLFW_KEY_UP, GLFW_KEY_DOWN,
    GLFW_KEY_PAGE_UP, GLFW_KEY_PAGE_DOWN, GLFW_KEY_R,     GLFW_KEY_T,  GLFW_KEY_L,
    GLFW_KEY_ESCAPE,  GLFW_KEY_Q,         GLFW_KEY_0,     GLFW_KEY_1,  GLFW_KEY_2,
    GLFW_KEY_3,       GLFW_KEY_4,         GLFW_KEY_5,     GLFW_KEY_6,  GLFW_KEY_7,
    GLFW_KEY_8};

static void on_key(GLFWwindow *win, int key, int scancode, int action, int mods);

/* Replays one event through the handlers the user's input goes through. */
static void play_one(GLFWwindow *win, win_state *w, const play_event *e) {
  switch (e->kind) {
  case EV_KEY:
    on_key(win, play_glfw_keys[e->key], 0, GLFW_PRESS, e->shift ? GLFW_MOD_SHIFT : 0);
    break;
  case EV_DRAG: orbit_by(w, e->dx, e->dy); break;
  default: zoom_by(w, e->dy); break;
  }
}

static void on_resize(GLFWwindow *win, int width, int height) {
  (void)width, (void)height;
  win_state *w = glfwGetWindowUserPointer(win);
  w->dirty = 1;
}

/* The window system lost the picture (uncovered, restored): draw it again. */
static void on_refresh(GLFWwindow *win) {
  win_state *w = glfwGetWindowUserPointer(win);
  w->refresh = 1;
}

static void on_glfw_error(int code, const char *what) {
  (void)code, (void)what;
}

gf_status window_run(scene *s, const view_object *objects, const window_options *o,
                     window_report *report, gf_error *err) {
  memset(report, 0, sizeof *report);
  play_event *events = NULL;
  int event_count = 0;
  if (o->play) {
    char bad[64];
    event_count = play_parse(o->play, NULL, bad, sizeof bad);
    if (event_count < 0)
      return gf_error_set(err, GF_ERR_ARGUMENT, "--play: '%s' is not an event", bad);
    if (!(events = malloc((size_t)event_count * sizeof *events)))
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
    play_parse(o->play, events, NULL, 0);
  }
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    free(events);
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "cannot open a window (no display?): use --snapshot");
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow *win = glfwCreateWindow(o->width, o->height, "gf-view", NULL, NULL);
  if (!win) {
    glfwTerminate();
    free(events);
    return gf_error_set(err, GF_ERR_UNSUPPORTED, "cannot create an OpenGL 3.3 core window");
  }
  glfwMakeContextCurrent(win);
  gl_pin_driver_libraries();
  glfwSwapInterval(0);
  gl_renderer *r = NULL;
  gf_status st = gl_renderer_create(s, objects, &r, err);
  if (st) {
    glfwDestroyWindow(win);
    glfwTerminate();
    free(events);
    return st;
  }
  report->gpu_bytes = gl_renderer_memory(r);
  snprintf(report->renderer, sizeof report->renderer, "%s", gl_renderer_info(r)->renderer);
  win_state w;
  memset(&w, 0, sizeof w);
  w.s = s;
  w.dirty = 1;
  w.quiet = o->quiet;
  orbit_from_camera(&w);
  glfwSetWindowUserPointer(win, &w);
  glfwSetKeyCallback(win, on_key);
  glfwSetMouseButtonCallback(win, on_button);
  glfwSetCursorPosCallback(win, on_cursor);
  glfwSetScrollCallback(win, on_scroll);
  glfwSetFramebufferSizeCallback(win, on_resize);
  glfwSetWindowRefreshCallback(win, on_refresh);
  if (!o->quiet)
    fprintf(stderr,
            "gf-view: %s, %.1f MB of GL memory: drag to orbit, wheel to zoom, Tab selects, "
            "arrows and PageUp/PageDown move, R/T rotate, L lookup, 0-8 depth, Esc quits\n",
            report->renderer, report->gpu_bytes / 1e6);
  int next_event = 0;
  while (!glfwWindowShouldClose(win)) {
    if (w.dirty || w.refresh || o->exit_after > 0) {
      int fw, fh;
      glfwGetFramebufferSize(win, &fw, &fh);
      if (fw > 0 && fh > 0) {
        double t0 = glfwGetTime();
        gl_renderer_draw(r, s, 0, fw, fh);
        glFinish();
        double ms = (glfwGetTime() - t0) * 1e3;
        glfwSwapBuffers(win);
        report->frames++;
        report->refresh_frames += !w.dirty && w.refresh && o->exit_after <= 0;
        report->last_frame_ms = ms;
      }
      w.dirty = w.refresh = 0;
      w.retitle = 1;
      if (o->exit_after > 0 && report->frames >= o->exit_after)
        break;
    }
    if (w.retitle) {
      snprintf(report->title, sizeof report->title,
               "gf-view %s - %s, depth %d, instance %d (%s) - %.1f ms", s->path,
               scene_lookup_name(s->lookup), s->depth, w.selected,
               s->objects[s->instances[w.selected].object].name, report->last_frame_ms);
      glfwSetWindowTitle(win, report->title);
      w.retitle = 0;
    }
    if (events) {
      /* One replayed event, then the frame it causes (if any) above. */
      glfwPollEvents();
      if (next_event == event_count)
        break;
      play_one(win, &w, &events[next_event++]);
      report->events = next_event;
    } else if (o->exit_after > 0) {
      glfwPollEvents();
    } else {
      glfwWaitEvents();
    }
  }
  report->selected = w.selected;
  GLenum e = glGetError();
  gl_renderer_free(r);
  glfwDestroyWindow(win);
  glfwTerminate();
  free(events);
  if (e != GL_NO_ERROR)
    return gf_error_set(err, GF_ERR_INTERNAL, "GL error 0x%x in the window", e);
  return GF_OK;
}

#endif
