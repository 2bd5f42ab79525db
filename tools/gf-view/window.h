/* tools/gf-view/window.h - the interactive window (GLFW). */
#ifndef GF_VIEW_WINDOW_H
#define GF_VIEW_WINDOW_H

#include "gf/status.h"
#include "render_gl.h"
#include "scene.h"

/* 1 when this build has the window (GLFW was found). */
int window_available(void);

/* Opens a width x height window with an OpenGL 3.3 core context, uploads
 * the objects and runs until the window is closed, or after `exit_after`
 * drawn frames when that is > 0. Frames are drawn only when something
 * changed. The mouse orbits (left button) and zooms (wheel) the camera;
 * keys select and move instances, switch the lookup and the depth (the
 * key list is printed on stderr unless quiet). Edits s as the user moves
 * things. */
gf_status window_run(scene *s, const view_object *objects, int width, int height, int exit_after,
                     int quiet, gf_error *err);

#endif
