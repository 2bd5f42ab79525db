/* tools/gf-view/window.h - the interactive window (GLFW). */
#ifndef GF_VIEW_WINDOW_H
#define GF_VIEW_WINDOW_H

#include <stddef.h>

#include "gf/status.h"
#include "render_gl.h"
#include "scene.h"

/* 1 when this build has the window (GLFW was found). */
int window_available(void);

/* How the window runs. */
typedef struct window_options {
  int width, height;
  int exit_after;   /* > 0: close after this many drawn frames, drawing continuously */
  const char *play; /* NULL, or events to replay (window_play_check), then close */
  int quiet;        /* print nothing on stderr */
} window_options;

/* What the window did, for --json. */
typedef struct window_report {
  int frames;           /* frames drawn */
  int refresh_frames;   /* of which drawn only because the window system asked (expose) */
  int events;           /* replayed events handled */
  double last_frame_ms; /* the last frame's draw time, to glFinish */
  char title[320];      /* the window's last title */
  size_t gpu_bytes;     /* the scene's GL memory */
  char renderer[128];
  int selected; /* the selected instance */
} window_report;

/* Checks a --play list: comma-separated events, each a key (tab,
 * shift-tab, left, right, up, down, pageup, pagedown, r, shift-r, t,
 * shift-t, l, 0 to 8, esc, q), drag:DX:DY (a left-button drag of DX, DY
 * pixels) or wheel:DY (DY wheel steps). Returns 0 when valid, else -1 with
 * the bad event copied into bad. */
int window_play_check(const char *play, char *bad, size_t bad_size);

/* Opens a window with an OpenGL 3.3 core context, uploads the objects and
 * runs until the window is closed, after `exit_after` drawn frames, or
 * after the `play` events have been handled (one at a time, through the
 * same handlers as the user's input, each followed by the frame it causes).
 * Frames are drawn only when something changed. The mouse orbits (left
 * button) and zooms (wheel) the camera; keys select and move instances,
 * switch the lookup and the depth (the key list is printed on stderr
 * unless quiet). Edits s as the user moves things. */
gf_status window_run(scene *s, const view_object *objects, const window_options *o,
                     window_report *report, gf_error *err);

#endif
