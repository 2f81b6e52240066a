// image_check.h — validates an Image's buffers before it is written or compared.
#pragma once

#include <string>

#include "kdar/image.h"

namespace kdar {

// Throws kdar::Error("<context>: <what is wrong>") unless width and height are
// positive, rgb holds width*height*3 values and every AOV has a non-empty name
// other than R, G, B and holds width*height values.
void checkImageConsistent(const Image& img, const std::string& context);

}  // namespace kdar
