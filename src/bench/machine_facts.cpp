#include "bihrt/bench/machine_facts.hpp"

#include <fstream>
#include <string>
#include <utility>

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
  // Instruction-set extensions this build was compiled for (BIHRT_NATIVE), as the compiler says.
  constexpr std::pair<bool, const char*> kExtensions[] = {
#ifdef __SSE4_2__
      {true, "SSE4.2"},
#endif
#ifdef __AVX__
      {true, "AVX"},
#endif
#ifdef __AVX2__
      {true, "AVX2"},
#endif
#ifdef __FMA__
      {true, "FMA"},
#endif
#ifdef __AVX512F__
      {true, "AVX-512F"},
#endif
      {false, ""}};
  std::string isa;
  for (const auto& [present, name] : kExtensions) {
    if (!present) continue;
    if (!isa.empty()) isa += ' ';
    isa += name;
  }
  return isa.empty() ? "baseline x86-64" : isa;
}

}  // namespace bihrt
