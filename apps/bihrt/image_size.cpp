#include "image_size.hpp"

#include <exception>

#include "cli.hpp"

namespace bihrt::cli {

ImageSize parse_size(const std::string& text, const char* flag) {
  const std::size_t x = text.find('x');
  const auto side = [&](const std::string& part) {
    std::size_t used = 0;
    long value = -1;
    try {
      value = std::stol(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || value < 1 || value > kMaxImageSide)
      throw UserError(std::string(flag) + " '" + text +
                      "': expected WIDTHxHEIGHT, each from 1 to " + std::to_string(kMaxImageSide) +
                      ", e.g. 800x600");
    return static_cast<int>(value);
  };
  if (x == std::string::npos)
    throw UserError(std::string(flag) + " '" + text + "': expected WIDTHxHEIGHT, e.g. 800x600");
  return {side(text.substr(0, x)), side(text.substr(x + 1))};
}

}  // namespace bihrt::cli
