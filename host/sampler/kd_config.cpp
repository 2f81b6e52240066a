// kd_config.cpp — see kd_config.h.
#include "sampler/kd_config.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "kdar/error.h"

namespace kdar::sampler {

// Chosen by measurement (docs/sampler.md, "Image scale"): relMSE against a
// 1024-spp reference at 80x60, 16 spp. Motion-only space (x y t):
// s = 1/16: 1.14e-3, 1/4: 6.8e-4, 1: 2.1e-3. Full D = 7 default scene:
// s = 1/16: 5.5e-2, 1/4: 1.1e-2, 1: 4.6e-3 (random: 7.0e-3).
float defaultImageScale(const RenderSpace& space) {
    return space.D() == 3 && space.has(Dim::Time) ? 0.25f : 1.0f;
}

KdConfig makeConfig(const RenderSpace& space, const SamplerSettings& s) {
    auto bad = [](const std::string& m) { throw Error("kd-tree sampler: " + m); };
    if (s.width <= 0 || s.height <= 0) bad("resolution must be positive");
    if (s.spp <= 0) bad("spp must be at least 1");
    if (!(s.omega >= 0.0 && s.omega <= 1.0)) bad("omega must be in [0, 1]");
    if (s.u0 < 2) bad("u0 must be at least 2");
    if (s.u2 < 1 || s.u2 > 16) bad("u2 must be in 1..16");
    if (s.darts < 0 || s.darts > 1024) bad("darts must be in 1..1024, or 0 (chosen by the plan)");
    if (!(s.rho > 0.0f && s.rho <= 1.0f)) bad("rho must be in (0, 1]");
    if (s.dartTries < 1 || s.dartTries > 4096) bad("dartTries must be in 1..4096");
    if (s.knn < 0 || s.knn > 16) bad("knn must be in 0..16");
    if (!(s.outlierTau > 0.0f)) bad("outlierTau must be positive");
    // Beyond 2^±10 the scaled squared distances leave float's normal range at
    // 2^24-pixel sides (every dart accepted at 1e30, denormals at 1e-19).
    if (!(s.imageScale == 0.0f || (s.imageScale >= kMinImageScale && s.imageScale <= kMaxImageScale)))
        bad("imageScale must be 0 (chosen by the scene) or in [1/1024, 1024]");
    if (s.generations < 1 || s.generations > 8) bad("generations must be in 1..8");
    if (!(s.adaptivity >= 0.0f && s.adaptivity <= 1.0f)) bad("adaptivity must be in [0, 1]");
    const int D = space.D();
    if (D < 2 || D > 7 || space.indexOf(Dim::X) != 0 || space.indexOf(Dim::Y) != 1)
        bad("render space must be x, y first and 2..7 dimensions");
    KdConfig c;
    c.D = D;
    c.imageScale = s.imageScale > 0.0f ? s.imageScale : defaultImageScale(space);
    for (int d = 0; d < 8; ++d) c.scale[d] = 1.0f;
    c.scale[0] = c.imageScale * float(s.width);
    c.scale[1] = c.imageScale * float(s.height);
    kd::KdParams& p = c.params;
    // K: the plan's (kd_plan.cpp, which chooses it when s.darts is 0).
    p.ip = kd::uvec4(uint32_t(D), s.seed, uint32_t(s.u2), uint32_t(std::max(s.darts, 1)));
    uint32_t flags = 0;
    const int td = space.indexOf(Dim::Time);
    if (space.has(Dim::LensU) && s.lensRadius > 0.0f && s.focalDistance > 0.0f && s.pixelsPerTangent > 0.0f)
        flags |= KD_FLAG_FDEP;
    if (td >= 0) flags |= KD_FLAG_FMOT;
    if (s.reconstruction == Reconstruction::Cells) flags |= KD_FLAG_CELLS;
    if (directStage2(s)) flags |= KD_FLAG_DIRECT | (s.accuracyShadow ? KD_FLAG_DIRECT_KEEP : 0u);
    if (steeredStage2(s)) flags |= KD_FLAG_STEER;
    p.iq = kd::uvec4(uint32_t(s.dartTries), uint32_t(s.knn), td >= 0 ? uint32_t(td) : KD_NONE, flags);
    p.ir = kd::uvec4(uint32_t(s.width), uint32_t(s.height), KD_KNN_LEAVES, uint32_t(stage2Generations(s)));
    const float log2Phi = 4.0f + 2.0f * std::log2(c.imageScale);  // 16 pixels of s² each
    // fp.w, the level scale, comes from the stage-1 seeds (stage1.cpp); 1 until then.
    p.fp = kd::vec4(s.rho, 3.0f, log2Phi, 1.0f);
    // CoC radius in pixels = lens radius · |1/focal − 1/depth| · pixels per unit tangent.
    p.fq = kd::vec4(s.lensRadius * s.pixelsPerTangent, s.focalDistance > 0.0f ? s.focalDistance : 1.0f, s.outlierTau,
                    s.adaptivity);
    for (int d = 0; d < 8; ++d) p.scale[d] = c.scale[d];
    c.stage1 = p;
    c.stage1.ip.z = uint32_t(s.u0);
    c.stage1.ip.w = 1u;
    c.stage1.ir.w = 0u;  // stage 1 has no generations: its darts see every value
    c.stage1.iq.w &= ~uint32_t(KD_FLAG_DIRECT | KD_FLAG_DIRECT_KEEP | KD_FLAG_STEER);  // stage 1 keeps and splits: its leaves are the subspaces
    return c;
}

}  // namespace kdar::sampler
