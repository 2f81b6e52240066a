// prelude.h — the few words that differ between GLSL and C++.
//
// Every shared header under shaders/ starts with `#include "prelude.h"` and is
// written in the common subset of GLSL 4.60 and C++20:
//   * functions are declared `KDAR_FN [PRECISE] type name(...)`;
//   * reference parameters use INOUT(T) / OUT(T); by-value parameters are plain;
//   * float literals carry an `f` suffix (C++ would otherwise compute in double);
//   * no swizzles beyond .x .y .z .w, no GLSL built-ins outside the list that
//     cpu_reference/glsl_shim.h maps (see there), no transcendental built-ins
//     (use smath.h), dot/cross/normalize written out in a fixed order;
//   * no constant arrays indexed by a variable: lavapipe's code for one made
//     the Sobol darts 6x slower (docs/vulkan.md, "Branches on lavapipe").
// In C++ the headers are included after cpu_reference/glsl_shim.h, inside a
// namespace or a kernel struct whose members supply the buffers (so the same
// text reads the same buffers on both sides).
#ifndef KDAR_PRELUDE_H
#define KDAR_PRELUDE_H

#ifdef __cplusplus
#define KDAR_FN inline
#define INOUT(T) T&
#define OUT(T) T&
// C++ is compiled with -ffp-contract=off and no fast-math: every float
// operation is already evaluated as written, which is what GLSL `precise` asks for.
#define PRECISE
#define KDAR_STATIC_ASSERT(cond, msg) static_assert(cond, msg)
#define KDAR_DONT_UNROLL
// Integer read-modify-writes that several GPU invocations may do to one word
// (sub-image sums, counters). Integer addition and max are exact and
// commutative, so the result is the same in any order; the CPU reference runs
// the same calls one after another.
#define ATOMIC_ADD(ref, v) ((ref) += (v))
#define ATOMIC_MAX(ref, v) ((ref) = (ref) > (v) ? (ref) : (v))
#else
#define KDAR_FN
#define INOUT(T) inout T
#define OUT(T) out T
// `precise` does not cross function calls on Mesa (VULKAN-FACTS.md): helpers
// that must not be reassociated are declared `PRECISE type f(...)`.
#define PRECISE precise
#define KDAR_STATIC_ASSERT(cond, msg)
// A loop the compilers must not unroll (GL_EXT_control_flow_attributes: the
// including .comp enables it): one whose body inlines large code, such as a
// texture program, would otherwise be copied once per iteration.
#define KDAR_DONT_UNROLL [[dont_unroll]]
#define ATOMIC_ADD(ref, v) atomicAdd(ref, v)
#define ATOMIC_MAX(ref, v) atomicMax(ref, v)
#endif

#endif
