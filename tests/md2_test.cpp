#include "bihrt/io/md2.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "bihrt/io/animation_source.hpp"
#include "bihrt/strategies.hpp"
#include "cli_runner.hpp"
#include "strategy_checks.hpp"
#include "temp_dir.hpp"

namespace bihrt {
namespace {

using test::TempDir;

// Debian's assimp-testmodels (scripts/setup.sh installs it).
const std::string kFaerie = "/usr/share/assimp/models/MD2/faerie.md2";
const std::string kSydney = "/usr/share/assimp/models/MD2/sydney.md2";

std::string file_bytes(const std::string& path) {
  std::string bytes = test::read_text(path);
  EXPECT_FALSE(bytes.empty()) << path << " is missing: run scripts/setup.sh";
  return bytes;
}

std::int32_t field(const std::string& bytes, std::size_t offset) {
  std::int32_t value;
  std::memcpy(&value, bytes.data() + offset, 4);
  return value;
}
void set_field(std::string& bytes, std::size_t offset, std::int32_t value) {
  std::memcpy(bytes.data() + offset, &value, 4);
}

// The header fields of qfiles.h: num_xyz at 24, num_tris at 32, num_frames at 40, ofs_tris at
// 52, ofs_frames at 56, framesize at 16.
struct Md2Header {
  std::int32_t vertices, triangles, frames, triangle_offset, frame_offset, frame_size;
};
Md2Header header_of(const std::string& bytes) {
  return {field(bytes, 24), field(bytes, 32), field(bytes, 40),
          field(bytes, 52), field(bytes, 56), field(bytes, 16)};
}

// Vertex v of frame f decoded by hand: byte * scale + translate, then z up turned to y up.
Vec3 md2_vertex(const std::string& bytes, const Md2Header& h, std::size_t f, std::size_t v) {
  const std::size_t frame = std::size_t(h.frame_offset) + f * std::size_t(h.frame_size);
  float scale[3], translate[3], p[3];
  std::memcpy(scale, bytes.data() + frame, 12);
  std::memcpy(translate, bytes.data() + frame + 12, 12);
  for (int c = 0; c < 3; ++c)
    p[c] =
        float(std::uint8_t(bytes[frame + 40 + 4 * v + std::size_t(c)])) * scale[c] + translate[c];
  return {p[0], p[2], -p[1]};
}

class Md2Models : public ::testing::TestWithParam<std::string> {};

TEST_P(Md2Models, CountsAndVerticesMatchTheFile) {
  const std::string bytes = file_bytes(GetParam());
  const Md2Header h = header_of(bytes);
  auto loaded = load_animation(GetParam());
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Animation& a = loaded->animation;
  EXPECT_EQ(a.triangle_count(), std::size_t(h.triangles));
  EXPECT_EQ(a.vertex_count(), std::size_t(h.vertices));
  EXPECT_EQ(a.keyframe_count(), std::size_t(h.frames));
  // The first triangle's vertex indices, as int16 at ofs_tris.
  for (std::size_t c = 0; c < 3; ++c) {
    std::uint16_t index;
    std::memcpy(&index, bytes.data() + h.triangle_offset + 2 * c, 2);
    EXPECT_EQ(a.faces()[0][c], index);
  }
  for (std::size_t f : {std::size_t(0), std::size_t(h.frames / 2), std::size_t(h.frames - 1)})
    for (std::size_t v : {std::size_t(0), std::size_t(h.vertices - 1)})
      EXPECT_EQ(a.keyframe(f)[v], md2_vertex(bytes, h, f, v)) << "frame " << f << " vertex " << v;
  // A character animation: it moves, but no vertex leaves the union of the frames' boxes, and
  // the figure is taller (y, once turned) than it is deep.
  EXPECT_GT(a.motion_stats().max_step, 0.0);
  const BBox box = a.keyframe_bounds(0);
  EXPECT_GT(box.max.y - box.min.y, box.max.z - box.min.z);
}

INSTANTIATE_TEST_SUITE_P(AssimpTestModels, Md2Models, ::testing::Values(kFaerie, kSydney),
                         [](const auto& param) {
                           return param.param == kFaerie ? std::string("faerie")
                                                         : std::string("sydney");
                         });

std::string md2_error(const std::string& bytes, std::uint64_t max_bytes = kDefaultMaxLoadBytes) {
  auto loaded = parse_md2(bytes, "bad.md2", max_bytes);
  EXPECT_FALSE(loaded) << "parsed although it should not";
  if (loaded) return "";
  const std::string message = loaded.error().message;
  EXPECT_EQ(message.rfind("bad.md2: byte ", 0), 0u) << message;
  return message;
}

TEST(Md2Errors, TruncatedBadMagicAndVersion) {
  const std::string bytes = file_bytes(kFaerie);
  EXPECT_NE(md2_error("").find("byte 0: 0 bytes, shorter than the 68-byte MD2 header"),
            std::string::npos);
  EXPECT_NE(md2_error(bytes.substr(0, 67)).find("shorter than the 68-byte"), std::string::npos);
  // Cut inside the frames: they run past its end.
  const Md2Header h = header_of(bytes);
  EXPECT_NE(md2_error(bytes.substr(0, std::size_t(h.frame_offset) + 1000))
                .find("byte 40: 198 frames of 1504 bytes at byte 9864 run past the end of the file "
                      "(10864 bytes)"),
            std::string::npos);
  // Cut inside the triangles.
  EXPECT_NE(md2_error(bytes.substr(0, std::size_t(h.triangle_offset) + 20))
                .find("byte 32: 654 triangles"),
            std::string::npos);
  std::string magic = bytes;
  magic[3] = '3';
  EXPECT_NE(parse_md2(magic, "bad.md2").error().message.find("not an MD2 file"), std::string::npos);
  std::string version = bytes;
  set_field(version, 4, 7);
  EXPECT_NE(md2_error(version).find("byte 4: MD2 version 7, expected 8"), std::string::npos);
}

TEST(Md2Errors, CountsTooLargeOrEmpty) {
  const std::string bytes = file_bytes(kFaerie);
  std::string frames = bytes;
  set_field(frames, 40, std::numeric_limits<std::int32_t>::max());
  EXPECT_NE(md2_error(frames).find("byte 40: 2147483647 frames"), std::string::npos);
  std::string triangles = bytes;
  set_field(triangles, 32, 1 << 30);
  EXPECT_NE(md2_error(triangles).find("byte 32: 1073741824 triangles"), std::string::npos);
  std::string vertices = bytes;
  set_field(vertices, 24, 1 << 20);  // more vertices than a frame holds
  EXPECT_NE(md2_error(vertices).find("byte 16: frame size 1504 is too small"), std::string::npos);
  std::string none = bytes;
  set_field(none, 40, 0);
  EXPECT_NE(md2_error(none).find("byte 40: 0 frames"), std::string::npos);
  set_field(none, 32, -1);
  EXPECT_NE(md2_error(none).find("byte 32: -1 triangles"), std::string::npos);
  // Within the file but over the memory limit: 198 x 366 x 24 bytes > 1 MB.
  EXPECT_NE(md2_error(bytes, 1 << 20).find("more than the limit of 1048576"), std::string::npos);
}

TEST(Md2Errors, IndexOutOfRangeAndNonFiniteScale) {
  const std::string bytes = file_bytes(kFaerie);
  const Md2Header h = header_of(bytes);
  std::string index = bytes;
  const std::uint16_t out_of_range = std::uint16_t(h.vertices);
  std::memcpy(index.data() + h.triangle_offset + 12 * 5 + 2, &out_of_range, 2);
  EXPECT_NE(md2_error(index).find("byte " + std::to_string(h.triangle_offset + 62) +
                                  ": triangle 5: vertex index 366 out of range (366 vertices)"),
            std::string::npos);
  std::string scale = bytes;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(scale.data() + h.frame_offset + h.frame_size * 3 + 4, &nan, 4);
  EXPECT_NE(md2_error(scale).find("frame 3: scale or translation not finite"), std::string::npos);
}

// A tetrahedron of 4 vertices (bytes (0,0,0), (200,0,0), (0,200,0), (60,60,200)) over frames
// given as {scale, translate}, the layout of the fuzzers' MD2 seed.
std::string tetrahedron_md2(const std::vector<std::array<float, 6>>& frames) {
  std::string bytes = "IDP2";
  const auto frame_count = std::int32_t(frames.size());
  const std::int32_t end = 116 + 56 * frame_count;
  const std::int32_t header[16] = {8, 8,           8,  56, 0,  4,   0,   4,
                                   0, frame_count, 68, 68, 68, 116, end, end};
  bytes.append(reinterpret_cast<const char*>(header), sizeof header);
  const std::int16_t triangles[4][6] = {
      {0, 1, 2, 0, 0, 0}, {0, 3, 1, 0, 0, 0}, {1, 3, 2, 0, 0, 0}, {2, 3, 0, 0, 0, 0}};
  bytes.append(reinterpret_cast<const char*>(triangles), sizeof triangles);
  const std::uint8_t vertices[16] = {0, 0, 0, 0, 200, 0, 0, 0, 0, 200, 0, 0, 60, 60, 200, 0};
  for (const auto& frame : frames) {
    bytes.append(reinterpret_cast<const char*>(frame.data()), 24);
    bytes.append(16, '\0');
    bytes.append(reinterpret_cast<const char*>(vertices), sizeof vertices);
  }
  return bytes;
}

// md2_fuzzer: a frame whose scale (2.9e-38) made the mesh about 1e-37 across, thinner than
// the BIH grid's cells per unit can count in a float (src/bih/global_grid.cpp). Two vertices
// have subnormal x in frame 2, read as zeros.
TEST(Md2, TinyFramesTraceAsBruteForceDoes) {
  const std::string bytes = tetrahedron_md2({{0.1f, 0.1f, 0.1f, -1, -1, 0},
                                             {2.865e-38f, 2.865e-38f, 2.865e-38f, 0, 0, 0},
                                             {1e-41f, 0.1f, 0.1f, 0, 0, 0}});
  auto loaded = parse_md2(bytes, "tiny.md2");
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->keyframe(1)[1], Vec3(200 * 2.865e-38f, 0, 0));
  EXPECT_EQ(loaded->keyframe(2)[1], Vec3(0, 0, 0));  // x = 200e-41 is subnormal
  EXPECT_EQ(loaded->keyframe(2)[3], Vec3(0, 20, -6));
  const std::vector<Ray> rays = test::make_z_grid_rays(*loaded, 20);
  // Frames 1 and 2 are too small for any grid ray to hit; what matters is that every tree
  // builds over them and agrees.
  for (float time : {0.0f, 0.5f, 1.0f, 1.5f, 2.0f}) {
    const std::size_t hits =
        test::expect_tree_strategies_answer_as_brute_force(*loaded, time, rays);
    if (time <= 0.5f) {
      EXPECT_GT(hits, 0u) << time;
    }
  }
}

// md2_fuzzer: a frame translated to -2.5e38, whose doubled coordinates in the BIH grid are
// infinite (inf - inf made a centre's cell NaN). Every tree strategy builds and traces it; so
// far out the hits are not held to brute force's (README, fuzzing), but each is a triangle.
TEST(Md2, HugeFramesBuildEveryTree) {
  const std::string bytes = tetrahedron_md2({{0.1f, 0.1f, 0.1f, -1, -1, 0},
                                             {0.1f, 0.1f, 0.1f, -2.5e38f, 1e17f, -5e17f},
                                             {0.1f, 0.2f, 0.1f, -1, -1, 0}});
  auto loaded = parse_md2(bytes, "huge.md2");
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->keyframe(1)[0], Vec3(-2.5e38f, -5e17f, -1e17f));
  const std::vector<Ray> rays = test::make_z_grid_rays(*loaded, 8);
  for (std::string_view name : test::kTreeStrategies) {
    auto made = make_strategy(name, *loaded);
    ASSERT_TRUE(made) << name;
    for (float time : {0.0f, 0.5f, 1.0f, 2.0f}) {
      (*made)->prepare(time);
      for (const Ray& ray : rays) {
        const Hit hit = (*made)->intersect(ray);
        EXPECT_TRUE(!hit.found() || hit.prim < 4) << name;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// MD3: no MD3 ships with Debian's test models, so the test writes one of two surfaces.

void put32(std::string& out, std::int32_t v) {
  out.append(reinterpret_cast<const char*>(&v), 4);
}
void put16(std::string& out, std::int16_t v) {
  out.append(reinterpret_cast<const char*>(&v), 2);
}

// Surface of `triangles` and per-frame vertices (x, y, z in 1/64 units).
std::string md3_surface(std::int32_t frames,
                        const std::vector<std::array<std::int32_t, 3>>& triangles,
                        const std::vector<std::vector<std::array<std::int16_t, 3>>>& vertices) {
  std::string s = "IDP3";
  s.append(64, '\0');  // name
  put32(s, 0);         // flags
  put32(s, frames);
  put32(s, 0);  // shaders
  const auto count = std::int32_t(vertices.front().size());
  put32(s, count);
  put32(s, std::int32_t(triangles.size()));
  const std::int32_t triangle_offset = 108,
                     vertex_offset = 108 + 12 * std::int32_t(triangles.size());
  put32(s, triangle_offset);
  put32(s, vertex_offset);  // shaders (none)
  put32(s, vertex_offset);  // st (unused by bihrt)
  put32(s, vertex_offset);
  put32(s, vertex_offset + 8 * count * frames);
  for (const auto& t : triangles)
    for (std::int32_t i : t) put32(s, i);
  for (const auto& frame : vertices)
    for (const auto& v : frame) {
      for (std::int16_t c : v) put16(s, c);
      put16(s, 0);
    }
  return s;
}

std::string md3_file() {
  const std::string a =
      md3_surface(2, {{0, 1, 2}},
                  {{{0, 0, 0}, {64, 0, 0}, {0, 64, 0}}, {{0, 0, 64}, {64, 0, 64}, {0, 64, 64}}});
  const std::string b = md3_surface(2, {{0, 2, 1}, {1, 2, 3}},
                                    {{{0, 0, 0}, {32, 0, 0}, {0, 32, 0}, {32, 32, 0}},
                                     {{0, 0, 0}, {32, 0, 0}, {0, 32, 0}, {32, 32, -128}}});
  std::string h = "IDP3";
  put32(h, 15);
  h.append(64, '\0');
  put32(h, 0);    // flags
  put32(h, 2);    // frames
  put32(h, 0);    // tags
  put32(h, 2);    // surfaces
  put32(h, 0);    // skins
  put32(h, 108);  // frames (their bounds are not read)
  put32(h, 108);  // tags
  put32(h, 108);  // surfaces
  put32(h, std::int32_t(108 + a.size() + b.size()));
  return h + a + b;
}

TEST(Md3, SurfacesMergeIntoOneMesh) {
  auto loaded = parse_md3(md3_file(), "test.md3");
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Animation& a = *loaded;
  ASSERT_EQ(a.triangle_count(), 3u);
  ASSERT_EQ(a.vertex_count(), 7u);
  ASSERT_EQ(a.keyframe_count(), 2u);
  EXPECT_EQ(a.faces()[1], (Face{3, 5, 4}));  // second surface's indices after the first's 3
  EXPECT_EQ(a.faces()[2], (Face{4, 5, 6}));
  // 1/64 units, z up turned to y up: (x, y, z) -> (x, z, -y).
  EXPECT_EQ(a.keyframe(0)[1], Vec3(1, 0, 0));
  EXPECT_EQ(a.keyframe(0)[2], Vec3(0, 0, -1));
  EXPECT_EQ(a.keyframe(1)[2], Vec3(0, 1, -1));
  EXPECT_EQ(a.keyframe(1)[6], Vec3(0.5f, -2, -0.5f));
}

TEST(Md3, BrokenSurfacesAreErrors) {
  const std::string good = md3_file();
  std::string frames = good;
  set_field(frames, 108 + 72, 3);  // first surface: 3 frames, the model 2
  EXPECT_NE(parse_md3(frames, "t.md3")
                .error()
                .message.find("t.md3: byte 180: surface 0 has 3 frames, the model 2"),
            std::string::npos);
  std::string end = good;
  set_field(end, 108 + 104, 0);
  EXPECT_NE(parse_md3(end, "t.md3").error().message.find("end offset 0 is inside its header"),
            std::string::npos);
  std::string index = good;
  set_field(index, 108 + 108, 3);  // first surface, first triangle: vertex 3 of 3
  EXPECT_NE(parse_md3(index, "t.md3")
                .error()
                .message.find("byte 216: surface 0 triangle 0: vertex index 3 out of range"),
            std::string::npos);
  EXPECT_NE(
      parse_md3(good.substr(0, good.size() - 4), "t.md3").error().message.find("run past the end"),
      std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The command line: a model loads by its extension, a broken one is one line and exit code 2.

TEST(Md2Cli, InfoAndErrors) {
  TempDir dir;
  const test::CliRun info = test::run_cli(dir, {"info", kSydney});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("triangles  679"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("keyframes  198"), std::string::npos) << info.out;

  const std::string cut = dir.write("cut.md2", file_bytes(kSydney).substr(0, 1000)).string();
  test::expect_user_error(test::run_cli(dir, {"info", cut}), cut + ": byte 32: 679 triangles");
  const std::string md3 = dir.write("two.md3", md3_file()).string();
  const test::CliRun merged = test::run_cli(dir, {"info", md3});
  EXPECT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_NE(merged.out.find("triangles  3"), std::string::npos) << merged.out;
  test::expect_user_error(test::run_cli(dir, {"info", kSydney, "--max-load-mb", "1"}),
                          "more than the limit of 1048576");
}

}  // namespace
}  // namespace bihrt
