// embree_device.cpp — see embree_device.h.
#include "tracer/embree_device.h"

#include <string>

#include "kdar/error.h"

namespace kdar {

RTCDevice embreeDevice() {
    static RTCDevice device = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (!d) throw Error("Embree: cannot create a device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
        return d;
    }();
    return device;
}

}  // namespace kdar
