/* gf/gf.h - the whole public API of libgf, in pipeline order. */
#ifndef GF_GF_H
#define GF_GF_H
#include "gf/status.h"
#include "gf/io.h"
#include "gf/mesh.h"
#endif
