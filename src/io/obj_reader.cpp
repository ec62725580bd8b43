// The OBJ reader: one forward pass of pointer scanning over a buffer (see bihrt/io/obj.hpp).
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "bihrt/io/obj.hpp"
#include "file_bytes.hpp"

namespace bihrt {

namespace {

// The three kinds of element a face corner can refer to.
enum class Attribute { position, texcoord, normal };

std::string attribute_name(Attribute attribute) {
  switch (attribute) {
    case Attribute::position:
      return "vertex";
    case Attribute::texcoord:
      return "texture coordinate";
    case Attribute::normal:
      return "normal";
  }
  return "";
}

std::string attribute_plural(Attribute attribute) {
  return attribute == Attribute::position ? "vertices" : attribute_name(attribute) + "s";
}

// "vertex index 9 out of range (4 vertices)"
std::string out_of_range(Attribute attribute, std::int64_t index, std::size_t count,
                         std::string_view qualifier) {
  return attribute_name(attribute) + " index " + std::to_string(index) + " out of range (" +
         std::to_string(count) + " " + attribute_plural(attribute) + std::string(qualifier) + ")";
}

// A positive index beyond the elements read so far. OBJ numbers elements in file order but does
// not require them to precede the faces using them, so these are checked once the file is read.
struct ForwardReference {
  std::int64_t index;
  std::uint32_t line;
  Attribute attribute;
};

constexpr bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

class ObjParser {
 public:
  ObjParser(std::string_view text, std::string_view file_name)
      : p_(text.data()), end_(text.data() + text.size()), file_(file_name) {}

  Result<ObjMesh> parse() {
    while (p_ != end_) {
      if (!parse_statement()) return std::move(*error_);
    }
    if (!check_forward_references()) return std::move(*error_);
    return std::move(mesh_);
  }

 private:
  bool parse_statement() {
    skip_blanks();
    if (p_ == end_) return true;
    if (*p_ == '\n') return end_line();
    const std::string_view keyword = token();
    if (keyword == "v") return parse_vertex();
    if (keyword == "f") return parse_face();
    // Texture coordinates and normals are only counted, so that corners referring to them can
    // be range-checked; everything else is ignored, including keywords this reader does not know.
    if (keyword == "vt") ++texcoord_count_;
    if (keyword == "vn") ++normal_count_;
    skip_line();
    return true;
  }

  bool parse_vertex() {
    float xyz[3] = {};
    int count = 0;
    for (skip_blanks(); !at_line_end(); skip_blanks()) {
      float value = 0.0f;
      if (!parse_float(value)) return false;
      // A w, or the vertex colours some exporters append, are checked as numbers and dropped.
      if (count < 3) xyz[count] = value;
      ++count;
    }
    if (count < 3) return fail("vertex with " + std::to_string(count) + " coordinates (3 needed)");
    mesh_.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    return end_line();
  }

  bool parse_face() {
    const std::uint32_t face_line = line_;
    corners_.clear();
    for (skip_blanks(); !at_line_end(); skip_blanks()) {
      std::uint32_t position = 0;
      if (!parse_corner(position)) return false;
      corners_.push_back(position);
    }
    if (corners_.size() < 3)
      return fail("face with " + std::to_string(corners_.size()) + " vertices (at least 3 needed)");
    for (std::size_t i = 1; i + 1 < corners_.size(); ++i) {
      mesh_.faces.push_back({corners_[0], corners_[i], corners_[i + 1]});
      mesh_.face_lines.push_back(face_line);
    }
    return end_line();
  }

  // One corner in any of the forms i, i/j, i//k, i/j/k; only the position index is kept.
  bool parse_corner(std::uint32_t& position) {
    const char* start = p_;
    std::uint32_t ignored = 0;
    if (!parse_index(Attribute::position, mesh_.positions.size(), position)) return false;
    if (p_ != end_ && *p_ == '/') {
      ++p_;
      if (!is_token_end(p_) && *p_ != '/' &&
          !parse_index(Attribute::texcoord, texcoord_count_, ignored))
        return false;
      if (p_ != end_ && *p_ == '/') {
        ++p_;
        if (!is_token_end(p_) && !parse_index(Attribute::normal, normal_count_, ignored))
          return false;
      }
    }
    if (!is_token_end(p_)) return fail("bad face vertex '" + token_from(start) + "'");
    return true;
  }

  // A 1-based index, or a negative one counting back from the `count` elements read so far.
  bool parse_index(Attribute attribute, std::size_t count, std::uint32_t& index) {
    const char* start = p_;
    std::int64_t value = 0;
    const auto [ptr, ec] = std::from_chars(p_, end_, value);
    if (ec != std::errc{}) return fail("bad face vertex '" + token_from(start) + "'");
    p_ = ptr;
    if (value == 0) return fail("index 0 (OBJ indices start at 1)");
    const auto available = static_cast<std::int64_t>(count);
    if (value < 0) {
      if (-value > available) return fail(out_of_range(attribute, value, count, " so far"));
      value += available + 1;
    } else if (value > available) {
      if (value > std::numeric_limits<std::uint32_t>::max())
        return fail(out_of_range(attribute, value, count, " so far"));
      forward_.push_back({value, line_, attribute});
    }
    index = static_cast<std::uint32_t>(value - 1);
    return true;
  }

  bool parse_float(float& value) {
    const char* start = p_;
    // std::from_chars takes no leading '+', which some exporters write.
    if (*p_ == '+') ++p_;
    auto [ptr, ec] = std::from_chars(p_, end_, value);
    if (ec == std::errc::result_out_of_range) {
      // Too small for a float is a legitimate zero or subnormal; too large is an error below.
      double wide = 0.0;
      const auto widened = std::from_chars(p_, end_, wide);
      ptr = widened.ptr;
      ec = widened.ec;
      value = static_cast<float>(wide);
    }
    if (ec != std::errc{} || !is_token_end(ptr))
      return fail("bad number '" + token_from(start) + "'");
    if (!std::isfinite(value)) return fail("number '" + token_from(start) + "' is not finite");
    p_ = ptr;
    return true;
  }

  bool check_forward_references() {
    for (const ForwardReference& ref : forward_) {
      const std::size_t count = ref.attribute == Attribute::position   ? mesh_.positions.size()
                                : ref.attribute == Attribute::texcoord ? texcoord_count_
                                                                       : normal_count_;
      if (ref.index > static_cast<std::int64_t>(count)) {
        line_ = ref.line;
        return fail(out_of_range(ref.attribute, ref.index, count, ""));
      }
    }
    return true;
  }

  // A backslash right before the end of a line joins the next line to this one.
  bool is_continuation(const char* q) const {
    if (q == end_ || *q != '\\') return false;
    ++q;
    if (q != end_ && *q == '\r') ++q;
    return q != end_ && *q == '\n';
  }
  bool is_token_end(const char* q) const {
    return q == end_ || is_blank(*q) || *q == '\n' || is_continuation(q);
  }
  bool at_line_end() const { return p_ == end_ || *p_ == '\n'; }

  void skip_blanks() {
    while (p_ != end_) {
      if (is_blank(*p_)) {
        ++p_;
      } else if (is_continuation(p_)) {
        p_ = static_cast<const char*>(std::memchr(p_, '\n', std::size_t(end_ - p_))) + 1;
        ++line_;
      } else {
        return;
      }
    }
  }

  bool end_line() {
    if (p_ != end_) {
      ++p_;
      ++line_;
    }
    return true;
  }

  void skip_line() {
    while (p_ != end_) {
      const auto* newline = static_cast<const char*>(std::memchr(p_, '\n', std::size_t(end_ - p_)));
      if (newline == nullptr) {
        p_ = end_;
        return;
      }
      const char* last = newline;
      if (last != p_ && last[-1] == '\r') --last;
      const bool continued = last != p_ && last[-1] == '\\';
      p_ = newline + 1;
      ++line_;
      if (!continued) return;
    }
  }

  std::string_view token() {
    const char* start = p_;
    while (!is_token_end(p_)) ++p_;
    return {start, std::size_t(p_ - start)};
  }

  // The whitespace-delimited token starting at `start`, shortened for an error message.
  std::string token_from(const char* start) const {
    const char* stop = start;
    while (!is_token_end(stop) && stop - start < 40) ++stop;
    return std::string(start, stop);
  }

  bool fail(const std::string& what) {
    error_ = error_at(std::string(file_), line_, what);
    return false;
  }

  const char* p_;
  const char* end_;
  std::string_view file_;
  std::uint32_t line_ = 1;
  ObjMesh mesh_;
  std::size_t texcoord_count_ = 0;
  std::size_t normal_count_ = 0;
  std::vector<std::uint32_t> corners_;  // of the current face, reused to avoid allocating
  std::vector<ForwardReference> forward_;
  std::optional<Error> error_;
};

}  // namespace

Result<ObjMesh> parse_obj(std::string_view text, std::string_view file_name) {
  return ObjParser(text, file_name).parse();
}

Result<ObjMesh> read_obj(const std::filesystem::path& path) {
  auto text = detail::read_file_bytes(path);
  if (!text) return text.error();
  return parse_obj(*text, path.string());
}

}  // namespace bihrt
