// subspace_image.cpp — packShare / unpackShare (subspace_image.h). The layout:
// a header (magic, version, image count), the totals, then per image its fixed
// fields and its two arrays, each preceded by its length. Every length is
// checked against what is left before anything is read.
#include "sampler/subspace_image.h"

#include <cstring>

#include "kdar/error.h"
#include "cpu_reference/kdtree/kd_wave.h"  // KD_IMG_WORDS

namespace kdar::sampler {

namespace {

constexpr uint64_t kMagic = 0x6b64617273686172ull;  // "kdarshar"
constexpr uint64_t kVersion = 1;

class Writer {
public:
    explicit Writer(std::vector<uint8_t>& out) : out_(out) {}
    template <class T> void put(const T& v) {
        const size_t at = out_.size();
        out_.resize(at + sizeof(T));
        std::memcpy(out_.data() + at, &v, sizeof(T));
    }
    void putWords(const std::vector<uint32_t>& v) {
        put(uint64_t(v.size()));
        const size_t at = out_.size();
        out_.resize(at + v.size() * 4);
        if (!v.empty()) std::memcpy(out_.data() + at, v.data(), v.size() * 4);
    }

private:
    std::vector<uint8_t>& out_;
};

class Reader {
public:
    Reader(const std::vector<uint8_t>& in, const std::string& from) : in_(in), from_(from) {}
    template <class T> T get() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, in_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    std::vector<uint32_t> getWords(uint64_t expected) {
        const uint64_t n = get<uint64_t>();
        if (n != expected) fail("an array of " + std::to_string(n) + " words where " + std::to_string(expected) + " belong");
        need(n * 4);
        std::vector<uint32_t> v(n);
        if (n) std::memcpy(v.data(), in_.data() + at_, n * 4);
        at_ += n * 4;
        return v;
    }
    bool done() const { return at_ == in_.size(); }
    [[noreturn]] void fail(const std::string& what) const {
        throw Error("the share received from " + from_ + " is malformed at byte " + std::to_string(at_) + ": " + what);
    }

private:
    void need(uint64_t n) const {
        if (n > in_.size() - at_) fail("it ends early (" + std::to_string(in_.size()) + " bytes)");
    }
    const std::vector<uint8_t>& in_;
    const std::string& from_;
    size_t at_ = 0;
};

}  // namespace

std::vector<uint8_t> packShare(const WaveTotals& t, const std::vector<SubspaceImage>& images) {
    std::vector<uint8_t> out;
    Writer w(out);
    w.put(kMagic);
    w.put(kVersion);
    w.put(uint64_t(images.size()));
    for (uint64_t v : {t.rounds, t.darts, t.stalled, t.waves, uint64_t(t.peakBytes), uint64_t(t.heldAtPeak)}) w.put(v);
    for (double v : {t.stage2Seconds, t.reconstructSeconds, t.splatSeconds}) w.put(v);
    for (const SubspaceImage& im : images) {
        for (uint32_t v : {im.subspace, im.px0, im.py0, im.pw, im.ph}) w.put(v);
        for (uint64_t v : {im.rejected, im.outliers, im.nonfinite, im.dropped, im.generations, im.holes, im.own,
                           im.hash, im.positionHash})
            w.put(v);
        w.putWords(im.records);
        w.putWords(im.spp);
    }
    return out;
}

void unpackShare(const std::vector<uint8_t>& bytes, const std::string& from, WaveTotals& t,
                 std::vector<SubspaceImage>& images) {
    Reader r(bytes, from);
    if (r.get<uint64_t>() != kMagic) r.fail("it does not start with a kdar share's magic number");
    if (const uint64_t v = r.get<uint64_t>(); v != kVersion)
        r.fail("version " + std::to_string(v) + ", this kdar reads version " + std::to_string(kVersion));
    const uint64_t n = r.get<uint64_t>();
    t.rounds = r.get<uint64_t>();
    t.darts = r.get<uint64_t>();
    t.stalled = r.get<uint64_t>();
    t.waves = r.get<uint64_t>();
    t.peakBytes = size_t(r.get<uint64_t>());
    t.heldAtPeak = size_t(r.get<uint64_t>());
    t.stage2Seconds = r.get<double>();
    t.reconstructSeconds = r.get<double>();
    t.splatSeconds = r.get<double>();
    for (uint64_t i = 0; i < n; ++i) {
        SubspaceImage im;
        im.subspace = r.get<uint32_t>();
        im.px0 = r.get<uint32_t>();
        im.py0 = r.get<uint32_t>();
        im.pw = r.get<uint32_t>();
        im.ph = r.get<uint32_t>();
        for (uint64_t* v : {&im.rejected, &im.outliers, &im.nonfinite, &im.dropped, &im.generations, &im.holes,
                            &im.own, &im.hash, &im.positionHash})
            *v = r.get<uint64_t>();
        const uint64_t pixels = uint64_t(im.pw) * im.ph;
        im.records = r.getWords(pixels * KD_IMG_WORDS);
        im.spp = r.getWords(pixels);
        images.push_back(std::move(im));
    }
    if (!r.done()) r.fail("bytes follow the last sub-image");
}

}  // namespace kdar::sampler
