#include "bihrt/embree/embree_device.hpp"

#include <memory>

namespace bihrt {

namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error code";
}

// Embree 3 exposes no query for the instruction set it selected, but its packet properties are
// tied to it: ray16 kernels exist only with AVX-512, ray8 with AVX or AVX2 (Embree picks AVX2
// whenever the CPU has it, and the packaged library is compiled for both).
const char* kernel_isa(int packet_width) {
  switch (packet_width) {
    case 16:
      return "avx512";
    case 8:
      return __builtin_cpu_supports("avx2") ? "avx2" : "avx";
    case 4:
      return __builtin_cpu_supports("sse4.2") ? "sse4.2" : "sse2";
    default:
      return "scalar";
  }
}

const char* tasking_name(ssize_t tasking) {
  switch (tasking) {
    case 0:
      return "internal";
    case 1:
      return "tbb";
    case 2:
      return "ppl";
    default:
      return "unknown";
  }
}

int widest_native_packet(RTCDevice device) {
  if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) return 16;
  if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) return 8;
  if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED)) return 4;
  return 1;
}

}  // namespace

EmbreeDevice::EmbreeDevice(RTCDevice device)
    : device_(device), packet_width_(widest_native_packet(device)) {
  rtcSetDeviceErrorFunction(device_, &EmbreeDevice::record_error, this);
}

EmbreeDevice::~EmbreeDevice() {
  // Scenes still alive keep the device alive inside Embree; they must not call back into us.
  rtcSetDeviceErrorFunction(device_, nullptr, nullptr);
  rtcReleaseDevice(device_);
}

Result<const EmbreeDevice*> EmbreeDevice::shared() {
  // A function-local static: created once, on first use, race-free by the language's rules.
  static const Result<std::unique_ptr<EmbreeDevice>> device =
      []() -> Result<std::unique_ptr<EmbreeDevice>> {
    RTCDevice handle = rtcNewDevice(nullptr);
    if (handle == nullptr)
      return Error{std::string("embree: cannot create a device: ") +
                   error_name(rtcGetDeviceError(nullptr))};
    return std::unique_ptr<EmbreeDevice>(new EmbreeDevice(handle));
  }();
  if (!device) return device.error();
  return device.value().get();
}

void EmbreeDevice::record_error(void* self, RTCError code, const char* message) {
  auto* device = static_cast<EmbreeDevice*>(self);
  const std::lock_guard lock(device->error_mutex_);
  device->last_error_ = error_name(code);
  if (message != nullptr) device->last_error_.append(", ").append(message);
}

std::string EmbreeDevice::last_error() const {
  const std::lock_guard lock(error_mutex_);
  return last_error_;
}

Result<void> EmbreeDevice::check(const char* what) const {
  // Embree keeps one error code per thread and device, so this sees only this thread's errors;
  // the callback's message says more than the code.
  const RTCError code = rtcGetDeviceError(device_);
  if (code == RTC_ERROR_NONE) return {};
  const std::string message = last_error();
  return Error{std::string("embree: ") + what + ": " +
               (message.empty() ? error_name(code) : message)};
}

std::string EmbreeDevice::description() const {
  std::string packets;
  for (int width : {4, 8, 16}) {
    if (width > packet_width_) break;
    if (!packets.empty()) packets += '/';
    packets += std::to_string(width);
  }
  return std::string("Embree ") + RTC_VERSION_STRING + ", " + kernel_isa(packet_width_) +
         " kernels, native packets " + (packets.empty() ? "none" : packets) + ", tasking " +
         tasking_name(rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_TASKING_SYSTEM));
}

}  // namespace bihrt
