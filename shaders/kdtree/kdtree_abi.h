// kdtree_abi.h — the buffers the kd-tree kernels share (paper §4–§6, DESIGN.md §3–§5).
//
// Declared once for GLSL (std430) and C++. All buffers are plain float/uint
// arrays indexed with the strides below; one wave holds many subspace trees in
// the same arrays, each tree owning the ranges [nodeBase, nodeBase+nodeCap) and
// [sampleBase, sampleBase+sampleCap) (allocated by count → prefix sum → scatter;
// nothing grows). The only struct is the parameter block.
//
// Buffers (C++: members of the kernel struct; GLSL: `buffer` blocks, same names):
//   spos  float[s*8+d]  sample coordinates in [0,1)
//   sval  float[s*4+c]  r, g, b, luminance Y            (fakes: 0)
//   saux  float[s*4+c]  depth, velocity x, velocity y, reconstruction weight
//                       (the pixel volume it stands for, generation.h)
//   sflag uint[s]       KD_S_* bits, generation in bits 8..15
//   snext uint[s]       next sample in its leaf's list (KD_NONE ends)
//   sout  uint[s]       noise-removal verdict (1 = removed), written per sample
//   nlo, nhi, naniso float[n*8+d]  node box [lo, hi) and anisotropic vector a (a
//                       for Poisson tries T > 1 only; with T = 1 naniso is one record)
//   nstat float[n*4+c]  log2 error, ideal value f~, log2 volume (scaled units),
//                       log2 error density inherited from the parent (empty leaves)
//   nlink uint[n*4+c]   first child (children are n0, n0+1; KD_NONE = leaf),
//                       head of the sample list (leaves), sample count of the
//                       subtree (fakes included), parent (KD_NONE = root)
//   heapNode uint[max(n, p)], heapKey float[max(n, p)]  stage 1: max-heap of
//                       leaves, at nodeBase; stage 2: heapNode holds per-node
//                       sample counts where a pass needs them (reconstruction)
//                       and, steered, each stratum's generation-1 darts (as
//                       nplan), heapKey the plan's scratch (as nplan)
//   nplan uint[max(n, p)*2+c]  stage 2: the current generation's strata at nodeBase:
//                       leaf node, end of its darts in the generation (prefix
//                       sum); steered (steer.h), at imgBase: pixel record, end
//   tree  uint[t*KD_TREE_U+KT_*]   per-tree descriptor; treeF float[t*16+d]: core
//                       box lo (d), hi (8+d): the subspace itself, without extension
//   dpos  float[j*8+d], ddat uint[j*4+c], dval float[j*4], daux float[j*4]:
//                       the darts of one round, slot j = tree*K + k
//   simg  uint[(imgBase+p)*KD_IMG_WORDS+w]: per-subspace sub-image, one record per
//         pixel: accumulators (float m, int e) and counts (splat.h)
//   sspp  uint[imgBase+p]: samples per pixel of the sub-image
#ifndef KDAR_KDTREE_ABI_H
#define KDAR_KDTREE_ABI_H
#include "../prelude.h"

#define KD_MAXD 8u
#define KD_NONE 0xFFFFFFFFu

// Sample flags.
#define KD_S_OWN 1u        // inside the core of the tree's subspace: reconstructed
#define KD_S_EVAL 2u       // has a value (not a fake)
#define KD_S_NEW 4u        // thrown in stage 2 (counts toward the budget)
#define KD_S_NONFINITE 8u  // NaN or Inf value: always removed
#define KD_S_DIRECT 16u    // a KD_FLAG_DIRECT_KEEP record: already in its pixel's accumulators, in no leaf
#define KD_S_GEN_SHIFT 8u  // bits 8..15: the generation the sample was thrown in (generation.h)
#define KD_S_GEN_MASK 0xFF00u

// Dart flags (ddat[j*4+1]).
#define KD_D_VALID 1u

// Tree descriptor fields.
#define KD_TREE_U 36u
#define KT_NODE_BASE 0u
#define KT_SAMPLE_BASE 1u
#define KT_NODE_CAP 2u
#define KT_SAMPLE_CAP 3u
#define KT_NODE_COUNT 4u
#define KT_SAMPLE_COUNT 5u
#define KT_HEAP_COUNT 6u
#define KT_DART_COUNTER 7u   // darts thrown so far: the RNG index
#define KT_BUDGET 8u         // Bi: new own samples to evaluate
#define KT_OWN_DONE 9u
#define KT_SUBSPACE 12u      // RNG stream (subspace id; 0xFFFFFFFF in stage 1)
#define KT_REJECTED 13u
#define KT_ROUND_DARTS 14u
#define KT_IMG_BASE 16u
#define KT_PX0 17u
#define KT_PY0 18u
#define KT_PW 19u
#define KT_PH 20u
#define KT_OUTLIERS 21u
#define KT_NONFINITE 22u
#define KT_DROPPED 23u       // survivors the cells estimator could not give a cell
#define KT_ROUNDS 24u        // rounds that threw at least one dart
#define KT_LOOP_LIMIT 26u    // GPU only: KD_K_* bits of kernels whose loops lavapipe cut short
#define KT_ZERO 27u          // always 0 (the loop-limit probe reads it); 11: spare, 0
#define KT_HOLES 10u         // strata a generation gave no dart (its budget was below its strata)
#define KT_GEN 15u           // generation of the darts thrown now (stage 1: 0; generation.h)
#define KT_VIS 25u           // the error metric sees samples of generations < KT_VIS
#define KT_GEN_END 28u       // own samples done when the current generation ends
#define KT_PLAN_COUNT 29u    // strata of the current generation (nplan entries at KT_NODE_BASE; steered at KT_IMG_BASE)
#define KT_PLAN_NEXT 30u     // darts of the current generation handed out so far
#define KT_GEN_SIZE 31u      // darts of the current generation
#define KT_HASH 32u          // KD_FLAG_DIRECT: FNV-1a of the darts' flags, positions and values, in dart order
#define KT_PHASH 33u         // KD_FLAG_DIRECT: the same of flags and positions only (34, 35: spare, 0)
#define KD_FNV_BASIS 2166136261u
#define KD_FNV_PRIME 16777619u

// Kernel bits of KT_LOOP_LIMIT.
#define KD_K_SELECT 1u
#define KD_K_THROW 2u
#define KD_K_TRACE 4u
#define KD_K_INSERT 8u
#define KD_K_NOISE 16u
#define KD_K_SPLAT_SAMPLES 32u
#define KD_K_SPLAT_LEAVES 64u
#define KD_K_SPLAT_PIXELS 128u
#define KD_K_GENERATION 256u
#define KD_TREE_F 16u

#define KD_STACK 96u          // traversal stack: deeper subtrees are not searched
#define KD_KNN_MAX 16u
#define KD_KNN_LEAVES 8u      // default noise-removal leaf cap (P.ir.z)
#define KD_LEAF_MAX 32u       // survivors of one leaf the cells estimator's final split takes
#define KD_LEVEL_FLOOR 0.0625f  // relative error: deviations over max(level, this) in level-scaled units
#define KD_ERR_FLOOR 0.5f       // added to the relative error: bounds how far a flat leaf falls behind

// Parameters of one run (uniform block). ip: D, seed, split threshold (UΩ or
// UΩ₂), darts per tree per round K. iq: dart tries T, knn, index of t (KD_NONE
// when absent), flags (1 = Fdep, 2 = Fmot, 4 = cells estimator). ir: image
// width, height, noise-removal leaf cap (leaves visited per kNN search once k
// are found; 0 = exact search, default KD_KNN_LEAVES), stage-2 generations G.
// fp: rho, a_max, log2 feature volume phi, level scale (a power of two: 1 / the
// image's typical luminance, so the metric sees Y relative to it: scale invariant).
// fq: CoC scale (circle of confusion radius in pixels per unit of
// |1/focal - 1/depth|), focal distance, outlier tau, adaptivity a (the share of
// a generation's darts that follows the error, generation.h).
// scale[d]: scaled extent of dimension d (s·W, s·H, 1, ...).
struct KdParams {
    uvec4 ip;
    uvec4 iq;
    uvec4 ir;
    vec4 fp;
    vec4 fq;
    float scale[8];
};
KDAR_STATIC_ASSERT(sizeof(KdParams) == 112, "KdParams must match std430");

#define KD_FLAG_FDEP 1u
#define KD_FLAG_FMOT 2u
#define KD_FLAG_CELLS 4u     // reconstruct with the paper's cells (Eq. 10), not the density estimator
#define KD_FLAG_DIRECT 8u       // stage-2 darts go straight to their pixel's accumulators, not into the tree
                                // (one generation, density estimator, no kNN: nothing else reads them)
#define KD_FLAG_DIRECT_KEEP 16u // with KD_FLAG_DIRECT: also write each dart's record, unlinked (the accuracy shadow reads them)
#define KD_FLAG_STEER 32u       // with KD_FLAG_DIRECT and two generations: the second is steered by each pixel's
                                // neighbours and every stratum is the mean of all its darts (generation.h, "Steering")

// ---- Vulkan side (shaders/kd_*.comp, host/vk_kdtree/): binding numbers of the
// buffers above, in set 0, the same for every kd kernel (each declares all of
// them, shaders/kdtree/kd_bindings.glsl), and the push-constant blocks.
#define KD_B_SPOS 0
#define KD_B_SVAL 1
#define KD_B_SAUX 2
#define KD_B_SFLAG 3
#define KD_B_SNEXT 4
#define KD_B_SOUT 5
#define KD_B_NLO 6
#define KD_B_NHI 7
#define KD_B_NANISO 8
#define KD_B_NSTAT 9
#define KD_B_NLINK 10
#define KD_B_HEAPNODE 11
#define KD_B_HEAPKEY 12
#define KD_B_TREE 13
#define KD_B_TREEF 14
#define KD_B_DPOS 15
#define KD_B_DDAT 16
#define KD_B_DVAL 17
#define KD_B_DAUX 18
#define KD_B_SIMG 19
#define KD_B_SSPP 20
#define KD_B_NPLAN 21
#define KD_BINDINGS 22       // the wave's arrays (DeviceWave binds 0..21)
// Every kd kernel but kd_trace also reads the Sobol direction numbers
// (lds.h kdSobolDirection; dart.h kdSobolPoint), KD_SOBOL_TABLE_WORDS uints at
// dim·32 + k, one buffer per device (cpu_reference/kdtree/sobol_table.h).
// kd_trace has the 10 scene buffers from binding 22 on instead.
#define KD_B_SOBOL 22
#define KD_SOBOL_TABLE_WORDS 224u
#define KD_B_DLIST 23  // the dart list (below)
#define KD_KERNEL_BINDINGS 24
#define KD_B_SCENE 22
#define KD_TRACE_BINDINGS 32 // lavapipe's maxPerStageDescriptorStorageBuffers: no room for another

// Push constants of every kd kernel but kd_trace: the parameters and the
// invocation range (run.x = invocations, run.y = index of the first: dispatches
// longer than maxComputeWorkGroupCount are split). 128 bytes: the guaranteed
// minimum of maxPushConstantsSize.
struct KdPush {
    KdParams P;
    uvec4 run;
};
KDAR_STATIC_ASSERT(sizeof(KdPush) == 128, "KdPush must match std430 and fit 128 bytes");

// kd_trace.comp: dimsA = index in a sample of (x, y, t, u), dimsB = (v, ls, lt, -),
// TR_NONE when absent; run = (dart slots, first slot, K darts per tree, mode):
// mode bits: KD_TRACE_RAW = VulkanTracePath (values as traced, the shared
// tracer's bits; else the kd rounds, denormals flushed), KD_TRACE_NO_MOTION =
// the screen velocity is not computed (0: kd_wave.h's dartsReadMotion).
#define KD_TRACE_RAW 1u
#define KD_TRACE_NO_MOTION 2u
#define KD_TRACE_LISTED 4u  // the invocations are the dart list's entries (below), not every slot

// The dart list (Vulkan only, host/vk_kdtree/): each round, kd_trace_list
// appends the index of every valid dart slot, and kd_trace (and, with one
// try, kd_throw_one) runs one invocation per entry through
// vkCmdDispatchIndirect, instead of one per slot with the invalid ones
// returning. llvmpipe runs a returned invocation's code all the same
// (masked), and about half the slots of a round are empty (trees that select
// fewer darts than K, or none). Which invocation handles which slot does not
// change any slot's value, so the order of the appends (atomic, unordered)
// leaves every bit as it is. Words: the count; kd_trace's groups (x, y = 1,
// z = 1; x grows by one per KD_TRACE_LOCAL entries); the list kernels' groups
// (x grows by one per kd_trace_list's run.w entries: kd_throw_one's width);
// the entries appended over the whole render; the entries from word
// KD_DLIST_HEAD. Every kd kernel has it at KD_B_DLIST; kd_trace, whose 32
// bindings are full, reads no sample values and has it at sval's binding.
#define KD_DLIST_COUNT 0u
#define KD_DLIST_GROUPS 1u
#define KD_DLIST_LIST_GROUPS 4u
#define KD_DLIST_TOTAL 7u
#define KD_DLIST_HEAD 8u
#define KD_B_TRACE_DLIST KD_B_SVAL
#define KD_LISTED 1u  // KdPush run.w of kd_throw_one: invocation i throws the list's entry i
// kd_trace.comp's work-group width on every device, for both callers: one
// width, one pipeline and one compilation of the shading code per device.
#define KD_TRACE_LOCAL 32u
struct KdTracePush {
    uvec4 dimsA;
    uvec4 dimsB;
    uvec4 run;
};
KDAR_STATIC_ASSERT(sizeof(KdTracePush) == 48, "KdTracePush must match std430");

#endif
