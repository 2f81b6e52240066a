// spirv_registry.h — the SPIR-V of every kernel, embedded at build time.
#pragma once

#include <cstddef>
#include <cstdint>

namespace kdar {

struct SpirvBlob {
    const char* name;        // the .comp file's stem, e.g. "trace"
    const std::uint32_t* code;
    std::size_t sizeBytes;
};

// nullptr when no kernel of that name was built.
const SpirvBlob* findSpirv(const char* name);

}  // namespace kdar
