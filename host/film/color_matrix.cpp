// color_matrix.cpp — see color_matrix.h.
#include "film/color_matrix.h"

namespace kdar {

void applyColorMatrix(Image& image, const glm::mat3& m) {
    const glm::dmat3 d(m);
    for (size_t p = 0; p < image.pixelCount(); ++p) {
        float* v = &image.rgb[p * 3];
        const glm::dvec3 out = d * glm::dvec3(v[0], v[1], v[2]);
        for (int c = 0; c < 3; ++c) v[c] = float(out[c]);
    }
    image.flushDenormals();
}

}  // namespace kdar
