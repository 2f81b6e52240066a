// kd_bindings.glsl — the buffers of kdtree_abi.h as GLSL storage blocks (GLSL only).
//
// Every kd kernel includes this first, then the shared headers it runs, so the
// kernel text reads the same names as its C++ twin (cpu_reference/kdtree/kernels.h,
// whose struct members are these buffers). All blocks are declared by every
// kernel (one descriptor-set layout for all of them; kd_trace, which defines
// KD_TRACE_KERNEL, has its scene buffers where the others have the Sobol
// table); a kernel touches only the ranges its header comment names. The
// parameters are push constants (KdPush).

#include "../rng.h"
#include "../lds.h"
#include "smath.h"
#include "kdtree_abi.h"

layout(std430, set = 0, binding = KD_B_SPOS) buffer KdSpos { float spos[]; };
#ifdef KD_TRACE_KERNEL  // kd_trace: the dart list where the others have sval (kdtree_abi.h)
layout(std430, set = 0, binding = KD_B_TRACE_DLIST) buffer KdDlist { uint dlist[]; };
#else
layout(std430, set = 0, binding = KD_B_SVAL) buffer KdSval { float sval[]; };
#endif
layout(std430, set = 0, binding = KD_B_SAUX) buffer KdSaux { float saux[]; };
layout(std430, set = 0, binding = KD_B_SFLAG) buffer KdSflag { uint sflag[]; };
layout(std430, set = 0, binding = KD_B_SNEXT) buffer KdSnext { uint snext[]; };
layout(std430, set = 0, binding = KD_B_SOUT) buffer KdSout { uint sout[]; };
layout(std430, set = 0, binding = KD_B_NLO) buffer KdNlo { float nlo[]; };
layout(std430, set = 0, binding = KD_B_NHI) buffer KdNhi { float nhi[]; };
layout(std430, set = 0, binding = KD_B_NANISO) buffer KdNaniso { float naniso[]; };
layout(std430, set = 0, binding = KD_B_NSTAT) buffer KdNstat { float nstat[]; };
layout(std430, set = 0, binding = KD_B_NLINK) buffer KdNlink { uint nlink[]; };
layout(std430, set = 0, binding = KD_B_HEAPNODE) buffer KdHeapNode { uint heapNode[]; };
layout(std430, set = 0, binding = KD_B_HEAPKEY) buffer KdHeapKey { float heapKey[]; };
layout(std430, set = 0, binding = KD_B_TREE) buffer KdTree { uint tree[]; };
layout(std430, set = 0, binding = KD_B_TREEF) buffer KdTreeF { float treeF[]; };
layout(std430, set = 0, binding = KD_B_DPOS) buffer KdDpos { float dpos[]; };
layout(std430, set = 0, binding = KD_B_DDAT) buffer KdDdat { uint ddat[]; };
layout(std430, set = 0, binding = KD_B_DVAL) buffer KdDval { float dval[]; };
layout(std430, set = 0, binding = KD_B_DAUX) buffer KdDaux { float daux[]; };
layout(std430, set = 0, binding = KD_B_SIMG) buffer KdSimg { uint simg[]; };
layout(std430, set = 0, binding = KD_B_SSPP) buffer KdSspp { uint sspp[]; };
layout(std430, set = 0, binding = KD_B_NPLAN) buffer KdNplan { uint nplan[]; };
#ifndef KD_TRACE_KERNEL  // kd_trace has its scene there (kdtree_abi.h)
layout(std430, set = 0, binding = KD_B_SOBOL) readonly buffer KdSobol { uint ksobol[]; };
layout(std430, set = 0, binding = KD_B_DLIST) buffer KdDlist { uint dlist[]; };
#endif
