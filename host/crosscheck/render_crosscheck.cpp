// render_crosscheck.cpp — see render_crosscheck.h.
#include "crosscheck/render_crosscheck.h"

#include <chrono>
#include <cstring>

#include <fmt/format.h>

#include "kdar/error.h"
#include "kdar/wave_backend.h"
#include "sampler/kd_config.h"
#include "sampler/stage1.h"

namespace kdar {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, 4) == 0; }

}  // namespace

std::optional<ImageDifference> firstImageDifference(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) throw Error("crosscheck: the two images differ in size");
    std::optional<ImageDifference> first;
    auto plane = [&](const std::string& name, const std::vector<float>& x, const std::vector<float>& y, int channels) {
        if (x.size() != y.size()) throw Error("crosscheck: image plane " + name + " differs in size");
        for (std::size_t i = 0; i < x.size(); ++i) {
            if (sameBits(x[i], y[i])) continue;
            if (!first) {
                first = ImageDifference{};
                const std::size_t p = i / std::size_t(channels);
                first->x = int(p % std::size_t(a.width));
                first->y = int(p / std::size_t(a.width));
                first->channel = int(i % std::size_t(channels));
                first->cpu = x[i];
                first->gpu = y[i];
                first->plane = name;
            }
            first->differing++;
        }
    };
    plane("rgb", a.rgb, b.rgb, 3);
    for (const auto& [name, values] : a.aovs) {
        auto it = b.aovs.find(name);
        if (it == b.aovs.end()) throw Error("crosscheck: the device image lacks AOV " + name);
        plane(name, values, it->second, 1);
    }
    return first;
}

RenderCrosscheck crosscheckRender(const Scene& scene, const RenderSpace& space, const SamplerSettings& s,
                                  VulkanRenderDevice& device, const RenderCrosscheckOptions& o) {
    RenderCrosscheck r;
    r.device = device.context().info().name;
    r.pixels = std::size_t(s.width) * std::size_t(s.height);
    if (o.traceSamples > 0)
        r.trace = crosscheckTrace(scene, space, CrosscheckOptions{s.width, s.height, o.traceSpp, s.seed, o.traceSamples},
                                  device.context());

    // Stage 1 on the CPU, its sample positions re-traced on the device.
    {
        const sampler::KdConfig cfg = sampler::makeConfig(space, s);
        sampler::Stage1 s1 = sampler::runStage1(device.stage1Integrand(), s, cfg);
        const kd::Wave& w = s1.wave;
        const std::size_t D = std::size_t(cfg.D), n = w.field(0, KT_SAMPLE_COUNT);
        std::vector<float> points(n * D);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t d = 0; d < D; ++d) points[i * D + d] = w.spos[i * KD_MAXD + d];
        r.stage1 = crosscheckPoints(scene, space, s.width, s.height, s.seed, points, 0, device.context());
        r.stage1.stage = "stage1";
        r.subspaces = s1.subspaces.size();
    }

    // Every wave, stage by stage; then the final image against a CPU-only render.
    CpuWaveBackend cpu(device.stage1Integrand());
    CrosscheckBackend cross(cpu, device.waveBackend());
    RenderResult onDevice;
    auto t0 = std::chrono::steady_clock::now();
    try {
        onDevice = renderKdTree(device.stage1Integrand(), s, cross);
    } catch (const WaveDivergence& d) {
        r.wave = d.difference();
    }
    r.deviceSeconds = secondsSince(t0);
    r.waves = cross.wavesCompared();
    r.waveStages = cross.stagesCompared();
    r.waveBytes = cross.bytesCompared();
    if (r.wave) return r;
    t0 = std::chrono::steady_clock::now();
    RenderResult reference = renderKdTree(device.stage1Integrand(), s);
    r.cpuSeconds = secondsSince(t0);
    r.imageCompared = true;
    r.image = firstImageDifference(reference.image, onDevice.image);
    r.imagePath = "checked";
    if (r.image) return r;
    RenderResult plain = renderKdTree(device.stage1Integrand(), s, device.waveBackend());  // as `kdar render`
    r.image = firstImageDifference(reference.image, plain.image);
    r.imagePath = "plain";
    return r;
}

std::string formatRenderCrosscheck(const RenderCrosscheck& r) {
    std::string out;
    auto verdict = [](bool same) { return same ? "bit-identical" : "DIFFERENT"; };
    if (r.trace)
        out += fmt::format("trace:  {} ({} random-sampler samples, C++ shared tracer vs trace kernel)\n",
                           verdict(r.trace->identical()), r.trace->samples);
    out += fmt::format("stage1: {} ({} stage-1 samples re-traced on the device)\n", verdict(r.stage1.identical()),
                       r.stage1.samples);
    out += fmt::format("waves:  {} ({} subspace(s) in {} wave(s), {} stage comparisons, {:.1f} MiB of arrays)\n",
                       verdict(!r.wave), r.subspaces, r.waves + (r.wave ? 1 : 0), r.waveStages,
                       r.waveBytes / 1048576.0);
    if (r.imageCompared)
        out += fmt::format("image:  {} ({} pixels, rgb and every AOV, device path checked stage by stage and "
                           "plain; CPU reference {:.2f} s, checked device path {:.2f} s)\n",
                           verdict(!r.image), r.pixels, r.cpuSeconds, r.deviceSeconds);
    else
        out += "image:  not compared (an earlier stage differs)\n";
    if (r.identical()) {
        out += fmt::format("bit-identical on {}\n", r.device);
        return out;
    }
    out += fmt::format("NOT bit-identical on {}\n", r.device);
    if (r.trace && !r.trace->identical()) out += formatCrosscheck(*r.trace);
    if (!r.stage1.identical()) out += formatCrosscheck(r.stage1);
    if (r.wave) out += formatWaveDifference(*r.wave);
    if (r.image)
        out += fmt::format("first image difference ({} device render): {} pixel ({}, {}) channel {}: cpu {:.9g} "
                           "vs device {:.9g}; {} value(s) differ\n",
                           r.imagePath, r.image->plane, r.image->x, r.image->y, r.image->channel, r.image->cpu,
                           r.image->gpu, r.image->differing);
    return out;
}

}  // namespace kdar
