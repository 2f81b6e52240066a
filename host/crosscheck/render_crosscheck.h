// render_crosscheck.h — `kdar crosscheck SCENE [render options]`: the whole
// Vulkan kd-tree path against the CPU reference on the same inputs, stage by
// stage (DESIGN.md §5, docs/vulkan.md "Crosscheck"):
//   trace   the trace kernel vs the C++ shared tracer on random-sampler points
//   stage1  stage 1 runs on the CPU for both paths (shared tracer); its sample
//           positions are re-traced by the trace kernel and must give the same
//           bits, i.e. the device would have initialized the same way
//   waves   every stage (build, rounds, noise, splat) of every wave, all arrays
//           (CrosscheckBackend); stops at the first difference
//   image   the device path's final image, once as checked stage by stage and
//           once from a plain render (no copies between stages, as `kdar render`
//           runs), vs an independent CPU-reference render
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "crosscheck/crosscheck.h"
#include "crosscheck/wave_crosscheck.h"
#include "kdar/sampler.h"
#include "scene/scene.h"
#include "vk_kdtree/vulkan_render_device.h"

namespace kdar {

struct RenderCrosscheckOptions {
    std::size_t traceSamples = 16384;  // random-sampler points for the trace stage (0: skip it)
    int traceSpp = 1;
};

struct ImageDifference {
    int x = 0, y = 0, channel = 0;
    float cpu = 0.0f, gpu = 0.0f;
    std::size_t differing = 0;  // values (rgb + AOVs) that differ
    std::string plane;          // "rgb" or the AOV name
};

struct RenderCrosscheck {
    std::string device;
    std::optional<CrosscheckReport> trace;
    CrosscheckReport stage1;               // stage-1 sample values, CPU vs device
    std::size_t subspaces = 0;             // stage 1's subspace count
    std::size_t waves = 0, waveStages = 0;
    std::uint64_t waveBytes = 0;
    std::optional<WaveDifference> wave;    // first difference of a wave stage
    bool imageCompared = false;
    std::optional<ImageDifference> image;  // first difference of the final images
    std::string imagePath;                 // which device image differed: "checked" or "plain"
    std::size_t pixels = 0;
    double cpuSeconds = 0.0, deviceSeconds = 0.0;

    bool identical() const {
        return (!trace || trace->identical()) && stage1.identical() && !wave && imageCompared && !image;
    }
};

// Renders `scene` with settings `s` on `device` (kd-tree sampler) and on the CPU
// reference, comparing as above.
RenderCrosscheck crosscheckRender(const Scene& scene, const RenderSpace& space, const SamplerSettings& s,
                                  VulkanRenderDevice& device, const RenderCrosscheckOptions& options = {});

// One line per stage, then "bit-identical" or "NOT bit-identical" and the first difference.
std::string formatRenderCrosscheck(const RenderCrosscheck& r);

// Where two images of the same size first differ bitwise (rgb, then AOVs by name)
// and how many values differ; nullopt when equal. (film/compare.h gives the
// error metrics; this gives the location the crosscheck reports.)
std::optional<ImageDifference> firstImageDifference(const Image& cpu, const Image& gpu);

}  // namespace kdar
