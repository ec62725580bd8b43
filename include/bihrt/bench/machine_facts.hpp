// What a benchmark ran on: the CPU, and the instruction set the library was compiled for, so
// that published numbers say which machine and which build produced them.
#pragma once

#include <string>

namespace bihrt {

/// The "model name" of /proc/cpuinfo, or "unknown CPU" where there is none.
std::string cpu_model();

/// The vector extensions this library was compiled to use, from the compiler's predefined
/// macros ("SSE4.2 AVX AVX2 FMA", "AVX-512F" ...), or "baseline x86-64" for none beyond SSE2.
std::string compiled_isa();

}  // namespace bihrt
