// kernels.h — the kd-tree kernels of shaders/kdtree/ compiled as C++ (paper §4–§6).
//
// The shared headers are included inside struct Kernels, whose members are the
// buffers of shaders/kdtree/kdtree_abi.h: the kernel text reads the same names on
// both sides. Nothing here reimplements kernel math. One Kernels value may be
// used by many threads at once: its members are only read; each invocation
// writes the buffer ranges its header comment names.
#pragma once

#include <cstdint>

#include "cpu_reference/glsl_shim.h"

namespace kdar::kd {
using namespace kdar::glsl;
#include "shaders/rng.h"
#include "shaders/lds.h"
#include "shaders/kdtree/smath.h"
#include "shaders/kdtree/kdtree_abi.h"

struct Kernels {
    KdParams P;
    float* spos;
    float* sval;
    float* saux;
    uint* sflag;
    uint* snext;
    uint* sout;
    float* nlo;
    float* nhi;
    float* naniso;
    float* nstat;
    uint* nlink;
    uint* heapNode;
    float* heapKey;
    uint* tree;
    float* treeF;
    float* dpos;
    uint* ddat;
    float* dval;
    float* daux;
    uint* simg;
    uint* sspp;
    uint* nplan;
    const uint* ksobol;  // KD_B_SOBOL: sobol_table.h

#include "shaders/kdtree/tree_nodes.h"
#include "shaders/kdtree/tree_split.h"
#include "shaders/kdtree/steer.h"
#include "shaders/kdtree/generation.h"
#include "shaders/kdtree/dart.h"
#include "shaders/kdtree/insert.h"
#include "shaders/kdtree/noise.h"
#include "shaders/kdtree/splat.h"
};

}  // namespace kdar::kd
