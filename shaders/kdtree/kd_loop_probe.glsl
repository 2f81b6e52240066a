// kd_loop_probe.glsl — the lavapipe loop-limit probe of every kd kernel (GLSL only;
// needs the tree buffer of kd_bindings.glsl).

// lavapipe ends a SIMD batch's loops after 65535 iterations in total, silently
// (VULKAN-FACTS; docs/vulkan.md "lavapipe's loop limit"): after that every loop
// exits at once. This probe runs a loop whose trip count (2) the compiler cannot
// know; when it is cut short the kernel's bit goes into the tree's
// KT_LOOP_LIMIT and the host fails the render with a clear message instead of
// returning wrong bits. Called at the end of main(); the CPU never sets the field.
void kdCheckLoopLimit(uint t, uint kernelBit) {
    uint want = tree[t * KD_TREE_U + KT_ZERO] + 2u;
    uint n = 0u;
    for (uint i = 0u; i < want; ++i) n = n + 1u;
    if (n != want) atomicOr(tree[t * KD_TREE_U + KT_LOOP_LIMIT], kernelBit);
}
