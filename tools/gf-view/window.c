/* The interactive window of gf-view (window.h): GLFW, an orbit camera, and
 * instance editing from the keyboard. A frame is drawn only after an event
 * changed something, so an idle window costs nothing. */
#include "window.h"

#ifdef GFV_NO_WINDOW

int window_available(void) {
  return 0;
}

gf_status window_run(scene *s, const view_object *objects, int width, int height, int exit_after,
                     int quiet, gf_error *err) {
  (void)s, (void)objects, (void)width, (void)height, (void)exit_after, (void)quiet;
  return gf_error_set(err, GF_ERR_UNSUPPORTED, "built without GLFW: no window");
}

#else

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846

int window_available(void) {
  return 1;
}

typedef struct win_state {
  scene *s;
  int dirty;
  int selected;
  int dragging;
  double last_x, last_y;
  double yaw, pitch, distance; /* the eye around the target */
  int quiet;
} win_state;

static void camera_from_orbit(win_state *w) {
  scene_camera *c = &w->s->camera;
  double cp = cos(w->pitch), sp = sin(w->pitch);
  /* Orbit about the world's y axis when up is +y, else about the camera's up:
   * express the offset in a frame built on c->up. */
  double up[3] = {c->up[0], c->up[1], c->up[2]};
  double l = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
  for (int i = 0; i < 3; i++)
    up[i] /= l;
  double ref[3] = {fabs(up[0]) < 0.9 ? 1.0 : 0.0, fabs(up[0]) < 0.9 ? 0.0 : 1.0, 0.0};
  double a[3] = {up[1] * ref[2] - up[2] * ref[1], up[2] * ref[0] - up[0] * ref[2],
                 up[0] * ref[1] - up[1] * ref[0]};
  l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  for (int i = 0; i < 3; i++)
    a[i] /= l;
  double b[3] = {up[1] * a[2] - up[2] * a[1], up[2] * a[0] - up[0] * a[2],
                 up[0] * a[1] - up[1] * a[0]};
  for (int i = 0; i < 3; i++)
    c->eye[i] =
        c->target[i] + w->distance * (cp * (cos(w->yaw) * a[i] + sin(w->yaw) * b[i]) + sp * up[i]);
  w->dirty = 1;
}

static void orbit_from_camera(win_state *w) {
  scene_camera *c = &w->s->camera;
  double d[3], up[3] = {c->up[0], c->up[1], c->up[2]};
  double l = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
  for (int i = 0; i < 3; i++)
    up[i] /= l, d[i] = c->eye[i] - c->target[i];
  w->distance = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  double ref[3] = {fabs(up[0]) < 0.9 ? 1.0 : 0.0, fabs(up[0]) < 0.9 ? 0.0 : 1.0, 0.0};
  double a[3] = {up[1] * ref[2] - up[2] * ref[1], up[2] * ref[0] - up[0] * ref[2],
                 up[0] * ref[1] - up[1] * ref[0]};
  l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  for (int i = 0; i < 3; i++)
    a[i] /= l;
  double b[3] = {up[1] * a[2] - up[2] * a[1], up[2] * a[0] - up[0] * a[2],
                 up[0] * a[1] - up[1] * a[0]};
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
    if (key >= GLFW_KEY_0 && key <= GLFW_KEY_8) {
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

static void on_cursor(GLFWwindow *win, double x, double y) {
  win_state *w = glfwGetWindowUserPointer(win);
  if (!w->dragging)
    return;
  w->yaw -= (x - w->last_x) * 0.01;
  w->pitch += (y - w->last_y) * 0.01;
  if (w->pitch > 1.5)
    w->pitch = 1.5;
  if (w->pitch < -1.5)
    w->pitch = -1.5;
  w->last_x = x, w->last_y = y;
  camera_from_orbit(w);
}

static void on_scroll(GLFWwindow *win, double dx, double dy) {
  (void)dx;
  win_state *w = glfwGetWindowUserPointer(win);
  w->distance *= pow(0.9, dy);
  camera_from_orbit(w);
}

static void on_resize(GLFWwindow *win, int width, int height) {
  (void)width, (void)height;
  win_state *w = glfwGetWindowUserPointer(win);
  w->dirty = 1;
}

static void on_glfw_error(int code, const char *what) {
  (void)code, (void)what;
}

gf_status window_run(scene *s, const view_object *objects, int width, int height, int exit_after,
                     int quiet, gf_error *err) {
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit())
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "cannot open a window (no display?): use --snapshot");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow *win = glfwCreateWindow(width, height, "gf-view", NULL, NULL);
  if (!win) {
    glfwTerminate();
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
    return st;
  }
  win_state w;
  memset(&w, 0, sizeof w);
  w.s = s;
  w.dirty = 1;
  w.quiet = quiet;
  orbit_from_camera(&w);
  glfwSetWindowUserPointer(win, &w);
  glfwSetKeyCallback(win, on_key);
  glfwSetMouseButtonCallback(win, on_button);
  glfwSetCursorPosCallback(win, on_cursor);
  glfwSetScrollCallback(win, on_scroll);
  glfwSetFramebufferSizeCallback(win, on_resize);
  if (!quiet)
    fprintf(stderr,
            "gf-view: %s: drag to orbit, wheel to zoom, Tab selects, arrows and "
            "PageUp/PageDown move, R/T rotate, L lookup, 0-8 depth, Esc quits\n",
            gl_renderer_info(r)->renderer);
  int frames = 0;
  while (!glfwWindowShouldClose(win)) {
    if (w.dirty || exit_after > 0) {
      int fw, fh;
      glfwGetFramebufferSize(win, &fw, &fh);
      if (fw > 0 && fh > 0) {
        double t0 = glfwGetTime();
        gl_renderer_draw(r, s, 0, fw, fh);
        glFinish();
        double ms = (glfwGetTime() - t0) * 1e3;
        char title[256];
        snprintf(title, sizeof title, "gf-view %s - %s, depth %d - %.1f ms", s->path,
                 scene_lookup_name(s->lookup), s->depth, ms);
        glfwSetWindowTitle(win, title);
        glfwSwapBuffers(win);
        frames++;
      }
      w.dirty = 0;
      if (exit_after > 0 && frames >= exit_after)
        break;
    }
    if (exit_after > 0)
      glfwPollEvents();
    else
      glfwWaitEvents();
  }
  GLenum e = glGetError();
  gl_renderer_free(r);
  glfwDestroyWindow(win);
  glfwTerminate();
  if (e != GL_NO_ERROR)
    return gf_error_set(err, GF_ERR_INTERNAL, "GL error 0x%x in the window", e);
  return GF_OK;
}

#endif
