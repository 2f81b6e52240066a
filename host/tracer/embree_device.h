// embree_device.h — the one process-wide Embree device (BVH builder and tracer).
#pragma once

#include <embree3/rtcore.h>

namespace kdar {

// Created on first use, never released before exit; thread-safe.
RTCDevice embreeDevice();

}  // namespace kdar
