/* gf/gf.h - the whole public API of libgf, in pipeline order. */
#ifndef GF_GF_H
#define GF_GF_H
#include "gf/status.h"
#include "gf/io.h"
#include "gf/parallel.h"
#include "gf/mesh.h"
#include "gf/param.h"
#include "gf/gimage.h"
#include "gf/bvh.h"
#include "gf/field.h"
#include "gf/pack.h"
#include "gf/trace.h"
#endif
