/* The 8-lane AVX2 build of the stream kernel (bvh_stream.h), for x86-64
 * processors that have AVX2; bvh_stream.c calls it only there. No FMA: the
 * lanes compute exactly what the scalar test does. */
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx,avx2"))), apply_to = function)
#else
#pragma GCC target("avx,avx2")
#endif
#include <immintrin.h>

#define FK_W 8
#define FK_NAME(x) x##_w8
#include "bvh_stream.h"

#if defined(__clang__)
#pragma clang attribute pop
#endif
#else
/* Not x86-64: bvh_stream.c maps the 8-lane entry point to the 4-lane one. */
typedef int bvh_stream_avx2_unused;
#endif
