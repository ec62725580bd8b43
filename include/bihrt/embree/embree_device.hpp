// EmbreeDevice: the one Intel Embree 3 device of the process, and what it can do.
//
// Embree's documentation recommends one device per application: each device owns a thread
// pool and its kernel selection, so several would only compete for the same cores. The device
// reports errors through a callback; ours records the last one instead of printing, because the
// library never prints, and the Embree backend turns it into an Error where it can return one.
#pragma once

#include <embree3/rtcore.h>

#include <mutex>
#include <string>

#include "bihrt/result.hpp"

namespace bihrt {

class EmbreeDevice {
 public:
  /// The process's device, created on first use (thread-safe). An error if Embree cannot run
  /// here, e.g. a CPU below the lowest instruction set the library was compiled for.
  static Result<const EmbreeDevice*> shared();

  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
  ~EmbreeDevice();

  RTCDevice handle() const { return device_; }

  /// Rays per packet of the widest native packet kernel, 16, 8 or 4; 1 if none (an Embree
  /// built without packet support), in which case batches are traced ray by ray.
  int packet_width() const { return packet_width_; }

  /// The message of the last error Embree reported on any thread, or "" if none yet.
  std::string last_error() const;

  /// Success, or an Error "embree: <what>: <message>" if Embree flagged an error on this thread
  /// since the last check. Clears the thread's error code.
  Result<void> check(const char* what) const;

  /// One line for benchmark headers: the version, the instruction set of the kernels in use
  /// and the packet widths, e.g. "Embree 3.13.5, avx512 kernels, packets 4/8/16, tasking tbb".
  std::string description() const;

 private:
  explicit EmbreeDevice(RTCDevice device);
  static void record_error(void* self, RTCError code, const char* message);

  RTCDevice device_;
  int packet_width_ = 1;
  mutable std::mutex error_mutex_;
  std::string last_error_;
};

}  // namespace bihrt
