#include "bihrt/bench/machine_facts.hpp"

#include <fstream>

namespace bihrt {

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::size_t begin = line.find_first_not_of(" \t", colon + 1);
    if (begin != std::string::npos) return line.substr(begin);
  }
  return "unknown CPU";
}

std::string compiled_isa() {
  std::string isa;
  const auto add = [&](const char* name) {
    if (!isa.empty()) isa += ' ';
    isa += name;
  };
#ifdef __SSE4_2__
  add("SSE4.2");
#endif
#ifdef __AVX__
  add("AVX");
#endif
#ifdef __AVX2__
  add("AVX2");
#endif
#ifdef __FMA__
  add("FMA");
#endif
#ifdef __AVX512F__
  add("AVX-512F");
#endif
  return isa.empty() ? "baseline x86-64" : isa;
}

}  // namespace bihrt
