// kd_trace_list.comp — the dart list of a round (kdtree_abi.h, KD_DLIST_*):
// the valid dart slots, for the indirect dispatches of kd_trace and (one try:
// the list is made after kd_select, valid slots stay valid) kd_throw_one. Vulkan only, and no
// C++ twin on purpose: the CPU reference loops over the slots and skips the
// invalid ones (kd_rounds.cpp), which is what the list does for the device;
// it decides which invocation traces a slot, never a value. Tests: every
// Vulkan crosscheck (bitwise), KdKernels.TheTraceRunsOnlyTheValidDarts
// (tests/kd_kernels_test.cpp).
// Invocation j = dart slot j (kdRun: the split dispatch's range): a valid slot
// takes the next entry (atomic: the order is the scheduler's); each
// KD_TRACE_LOCAL-th entry adds a work group to kd_trace's indirect dispatch,
// each kdRun.w-th one to kd_throw_one's. The host zeroes the count and the
// groups before (vkCmdFillBuffer).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"

void main() {
    uint j = kdInvocation();
    if (j == KD_NONE) return;
    if ((ddat[j * 4u + 1u] & KD_D_VALID) == 0u) return;
    uint at = atomicAdd(dlist[KD_DLIST_COUNT], 1u);
    if (at % KD_TRACE_LOCAL == 0u) atomicAdd(dlist[KD_DLIST_GROUPS], 1u);
    if (at % kdRun.w == 0u) atomicAdd(dlist[KD_DLIST_LIST_GROUPS], 1u);
    atomicAdd(dlist[KD_DLIST_TOTAL], 1u);
    dlist[KD_DLIST_HEAD + at] = j;
}
