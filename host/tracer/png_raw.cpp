// png_raw.cpp — see png_raw.h. libpng reports errors by longjmp, so the
// decoding runs in a function whose frame holds only trivially destructible
// state between setjmp and the last libpng call; the C++ containers are filled
// afterwards.
#include "tracer/png_raw.h"

#include <png.h>

#include <csetjmp>
#include <cstdlib>
#include <cstring>

namespace kdar {

namespace {

struct Source {
    const unsigned char* data;
    std::size_t size, pos;
    char message[256];
};

void readFromMemory(png_structp png, png_bytep out, png_size_t n) {
    Source* src = static_cast<Source*>(png_get_io_ptr(png));
    if (n > src->size - src->pos) png_error(png, "the file ends inside the image data");
    std::memcpy(out, src->data + src->pos, n);
    src->pos += n;
}

void onError(png_structp png, png_const_charp msg) {
    Source* src = static_cast<Source*>(png_get_error_ptr(png));
    std::strncpy(src->message, msg ? msg : "error", sizeof src->message - 1);
    src->message[sizeof src->message - 1] = '\0';
    png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

// Decodes into a malloc'd buffer of w·h·3 samples (bytes, or big-endian 16-bit
// pairs); returns it, or nullptr with src->message set.
unsigned char* decode(Source* src, std::uint64_t maxPixels, png_uint_32* w, png_uint_32* h, int* depth, bool* grey) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, src, onError, onWarning);
    if (!png) {
        std::strcpy(src->message, "out of memory");
        return nullptr;
    }
    png_infop info = png_create_info_struct(png);
    unsigned char* volatile pixels = nullptr;
    png_bytep* volatile rows = nullptr;
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        std::strcpy(src->message, "out of memory");
        return nullptr;
    }
    if (setjmp(png_jmpbuf(png))) {  // src->message holds libpng's reason (onError)
        std::free(pixels);
        std::free(rows);
        png_destroy_read_struct(&png, &info, nullptr);
        return nullptr;
    }
    png_set_read_fn(png, src, readFromMemory);
    png_read_info(png, info);
    *w = png_get_image_width(png, info);
    *h = png_get_image_height(png, info);
    const int colour = png_get_color_type(png, info);
    *grey = colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA;
    if (std::uint64_t(*w) * *h > maxPixels) png_error(png, "the image has more pixels than kdar reads");
    if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
    // Grey below 8 bits widened (not png_set_expand, which would turn a tRNS
    // chunk into alpha); alpha channels dropped.
    if (colour == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (colour & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
    png_read_update_info(png, info);
    *depth = png_get_bit_depth(png, info);
    const std::size_t rowBytes = png_get_rowbytes(png, info);
    if (png_get_channels(png, info) != 3 || rowBytes != std::size_t(*w) * 3 * (*depth / 8))
        png_error(png, "an unexpected sample layout after expansion");
    pixels = static_cast<unsigned char*>(std::malloc(rowBytes * *h));
    rows = static_cast<png_bytep*>(std::malloc(sizeof(png_bytep) * *h));
    if (!pixels || !rows) png_error(png, "out of memory");
    for (png_uint_32 y = 0; y < *h; ++y) rows[y] = pixels + rowBytes * y;
    png_read_image(png, rows);
    png_read_end(png, nullptr);
    std::free(rows);
    png_destroy_read_struct(&png, &info, nullptr);
    return pixels;
}

}  // namespace

bool readPngRaw(const std::string& bytes, std::uint64_t maxPixels, PngRaw& out, std::string& why) {
    if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0) {
        why = "not a PNG file (no PNG signature)";
        return false;
    }
    Source src{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0, {0}};
    png_uint_32 w = 0, h = 0;
    int depth = 8;
    bool grey = false;
    unsigned char* pixels = decode(&src, maxPixels, &w, &h, &depth, &grey);
    if (!pixels) {
        why = std::string("libpng: ") + src.message;
        return false;
    }
    out.width = int(w);
    out.height = int(h);
    out.bitDepth = depth;
    out.grey = grey;
    const std::size_t n = std::size_t(w) * h * 3;
    out.rgb.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        out.rgb[i] = depth == 16 ? std::uint16_t((pixels[2 * i] << 8) | pixels[2 * i + 1]) : pixels[i];
    std::free(pixels);
    return true;
}

}  // namespace kdar
