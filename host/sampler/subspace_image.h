// subspace_image.h — what one subspace's stage 2 leaves for the image: its
// sub-image (splat.h records over its pixel rectangle, as the splat kernel
// wrote them) and its counters. A render is the fold of these in subspace
// order (kd_image.h), wherever each was computed: this is the unit a
// distributed render moves between workers, packed as bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace kdar::sampler {

struct SubspaceImage {
    uint32_t subspace = 0;
    uint32_t px0 = 0, py0 = 0, pw = 0, ph = 0;  // the pixel rectangle
    std::vector<uint32_t> records;  // pw·ph·KD_IMG_WORDS words (mantissa/exponent pairs, splat.h)
    std::vector<uint32_t> spp;      // pw·ph samples per pixel
    uint64_t rejected = 0, outliers = 0, nonfinite = 0, dropped = 0, generations = 0, holes = 0, own = 0;
    // FNV-1a chains over the subspace's samples (flags, positions, values) and
    // over positions and flags only; the render's hashes chain these per id.
    uint64_t hash = 0, positionHash = 0;

    std::size_t bytes() const { return (records.size() + spp.size()) * sizeof(uint32_t) + sizeof(*this); }
};

// What a worker's waves add up to besides the sub-images.
struct WaveTotals {
    uint64_t rounds = 0, darts = 0, stalled = 0, waves = 0;
    std::size_t peakBytes = 0, heldAtPeak = 0;  // the worker's peak and the samples it held then
    double stage2Seconds = 0.0, reconstructSeconds = 0.0, splatSeconds = 0.0;
};

// One worker's share as bytes (little-endian words, as this machine's; every
// worker of one render runs the same build) and back. unpackShare throws
// kdar::Error naming `from` for a truncated or inconsistent buffer.
std::vector<uint8_t> packShare(const WaveTotals& totals, const std::vector<SubspaceImage>& images);
void unpackShare(const std::vector<uint8_t>& bytes, const std::string& from, WaveTotals& totals,
                 std::vector<SubspaceImage>& images);

}  // namespace kdar::sampler
