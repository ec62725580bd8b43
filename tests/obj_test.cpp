#include "bihrt/io/obj.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <limits>
#include <random>

#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/io/animation_source.hpp"
#include "temp_dir.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

ObjMesh parse_ok(std::string_view text) {
  auto mesh = parse_obj(text, "test.obj");
  EXPECT_TRUE(mesh) << mesh.error().message;
  return mesh ? std::move(mesh).value() : ObjMesh{};
}

std::string parse_error(std::string_view text) {
  auto mesh = parse_obj(text, "test.obj");
  EXPECT_FALSE(mesh) << "parsed although it should not: " << text;
  return mesh ? std::string() : mesh.error().message;
}

std::string load_error(const std::string& spec) {
  auto loaded = load_animation(spec);
  EXPECT_FALSE(loaded) << "loaded although it should not: " << spec;
  return loaded ? std::string() : loaded.error().message;
}

// The same bits, so that -0 differs from 0 and the comparison is of the exact float.
bool bitwise_equal(std::span<const Vec3> a, std::span<const Vec3> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int axis = 0; axis < 3; ++axis)
      if (std::bit_cast<std::uint32_t>(a[i][axis]) != std::bit_cast<std::uint32_t>(b[i][axis]))
        return false;
  return true;
}

bool same_faces(std::span<const Face> a, std::span<const Face> b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end());
}

// A square of four vertices whose x is shifted by `dx`, as two triangles.
std::string square_obj(float dx) {
  std::string text;
  for (const Vec3& p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}})
    text += "v " + std::to_string(p.x + dx) + " " + std::to_string(p.y) + " 0\n";
  return text + "f 1 2 3\nf 1 3 4\n";
}

constexpr const char* kFourVertices = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

TEST(ObjParse, ReadsPositionsAndFaces) {
  const ObjMesh mesh = parse_ok("v 1 2 3\nv -4.5 5e-1 .25\nv +6 0 -0\nf 1 2 3\n");
  ASSERT_EQ(mesh.positions.size(), 3u);
  EXPECT_EQ(mesh.positions[0], Vec3(1, 2, 3));
  EXPECT_EQ(mesh.positions[1], Vec3(-4.5f, 0.5f, 0.25f));
  EXPECT_EQ(mesh.positions[2], Vec3(6, 0, 0));
  EXPECT_TRUE(std::signbit(mesh.positions[2].z));
  ASSERT_EQ(mesh.faces.size(), 1u);
  EXPECT_EQ(mesh.faces[0], (Face{0, 1, 2}));
  EXPECT_EQ(mesh.face_lines[0], 4u);
}

TEST(ObjParse, AcceptsEveryIndexForm) {
  const std::string text = std::string(kFourVertices) +
                           "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 0 -1\n"
                           "f 1 2 3\n"
                           "f 1/1 2/2 3/3\n"
                           "f 1//1 2//2 3//1\n"
                           "f 1/1/1 2/2/2 3/3/1\n"
                           "f -4 -3 -2\n"
                           "f -4/-3 -3/-2 -1/-1\n"
                           "f -4//-2 -2//-1 -1//-2\n"
                           "f -4/-3/-2 -2/-2/-1 -1/-1/-1\n";
  const ObjMesh mesh = parse_ok(text);
  ASSERT_EQ(mesh.faces.size(), 8u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(mesh.faces[i], (Face{0, 1, 2})) << i;
  // Relative indices count back from the last vertex read: -1 is vertex 4, -4 is vertex 1.
  EXPECT_EQ(mesh.faces[4], (Face{0, 1, 2}));
  EXPECT_EQ(mesh.faces[5], (Face{0, 1, 3}));
  EXPECT_EQ(mesh.faces[6], (Face{0, 2, 3}));
  EXPECT_EQ(mesh.faces[7], (Face{0, 2, 3}));
}

TEST(ObjParse, NegativeIndicesAreRelativeToTheVerticesReadSoFar) {
  const ObjMesh mesh = parse_ok(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
      "v 5 0 0\nv 6 0 0\nv 5 1 0\nf -3 -2 -1\n");
  ASSERT_EQ(mesh.faces.size(), 2u);
  EXPECT_EQ(mesh.faces[0], (Face{0, 1, 2}));
  EXPECT_EQ(mesh.faces[1], (Face{3, 4, 5}));
}

TEST(ObjParse, FansPolygonsAroundTheirFirstCorner) {
  const ObjMesh mesh = parse_ok("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n");
  ASSERT_EQ(mesh.faces.size(), 3u);
  EXPECT_EQ(mesh.faces[0], (Face{0, 1, 2}));
  EXPECT_EQ(mesh.faces[1], (Face{0, 2, 3}));
  EXPECT_EQ(mesh.faces[2], (Face{0, 3, 4}));
  for (std::uint32_t line : mesh.face_lines) EXPECT_EQ(line, 6u);
}

TEST(ObjParse, FacesMayReferToVerticesDefinedLater) {
  const ObjMesh mesh = parse_ok("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ASSERT_EQ(mesh.faces.size(), 1u);
  EXPECT_EQ(mesh.faces[0], (Face{0, 1, 2}));
}

TEST(ObjParse, IgnoresOtherStatementsCommentsAndLayout) {
  const std::string plain = std::string(kFourVertices) + "f 1 2 3 4\n";
  const std::string decorated =
      "# exported keyframe\r\n"
      "mtllib hand.mtl\r\n"
      "o hand\r\n"
      "\r\n"
      "v 0 0 0   \r\n"
      "v\t1 0 0\t\r\n"
      "g palm\r\n"
      "usemtl skin\r\n"
      "s 1\r\n"
      "v 1 1 0 1.0\r\n"  // a w coordinate
      "v 0 1 \\\r\n"     // a continuation line
      "  0\r\n"
      "vn 0 0 1\r\n"
      "vp 0.5\r\n"
      "l 1 2\r\n"
      "p 3\r\n"
      "curv2 1 2\r\n"  // a keyword this reader does not know
      "   \t\r\n"
      "f 1//1 2//1 \\\n3//1 4//1   \r\n"
      "# the end, without a newline";
  const ObjMesh a = parse_ok(plain);
  const ObjMesh b = parse_ok(decorated);
  EXPECT_TRUE(bitwise_equal(a.positions, b.positions));
  EXPECT_TRUE(same_faces(a.faces, b.faces));
  ASSERT_EQ(b.face_lines.size(), 2u);
  EXPECT_EQ(b.face_lines[0], 19u);
}

TEST(ObjParse, LineNumbersCountContinuedLines) {
  const std::string message = parse_error("v 0 0 \\\n0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
  EXPECT_EQ(message.rfind("test.obj:5: ", 0), 0u) << message;
}

TEST(ObjParse, ReportsBadNumbersWithFileAndLine) {
  EXPECT_EQ(parse_error("v 0 0 0\nv 1 x 0\n"), "test.obj:2: bad number 'x'");
  EXPECT_EQ(parse_error("v 0 0 0\n\nv 1 0 2.5abc\n"), "test.obj:3: bad number '2.5abc'");
  EXPECT_NE(parse_error("v 1e999 0 0\n").find("test.obj:1: "), std::string::npos);
  EXPECT_NE(parse_error("v nan 0 0\n").find("not finite"), std::string::npos);
  EXPECT_NE(parse_error("v 1 2\n").find("test.obj:1: vertex with 2 coordinates"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(kFourVertices) + "f 1 2 three\n")
                .find("test.obj:5: bad face vertex 'three'"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(kFourVertices) + "f 1 2 3x\n").find("test.obj:5: "),
            std::string::npos);
}

TEST(ObjParse, TinyNumbersReadAsZeroOrSubnormal) {
  const ObjMesh mesh = parse_ok("v 1e-50 -1e-50 1e-40\n");
  EXPECT_EQ(mesh.positions[0].x, 0.0f);
  EXPECT_EQ(mesh.positions[0].y, 0.0f);
  EXPECT_GT(mesh.positions[0].z, 0.0f);
  EXPECT_LT(mesh.positions[0].z, std::numeric_limits<float>::min());
}

TEST(ObjParse, ReportsIndicesOutOfRange) {
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "f 1 2 3\nf 1 2 9\n"),
            "test.obj:6: vertex index 9 out of range (4 vertices)");
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "f -1 -2 -5\n"),
            "test.obj:5: vertex index -5 out of range (4 vertices so far)");
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "vn 0 0 1\nf 1//1 2//2 3//1\n"),
            "test.obj:6: normal index 2 out of range (1 normals)");
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "f 1/1 2/1 3/1\n"),
            "test.obj:5: texture coordinate index 1 out of range (0 texture coordinates)");
}

TEST(ObjParse, ReportsZeroIndices) {
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "f 0 1 2\n"),
            "test.obj:5: index 0 (OBJ indices start at 1)");
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "vn 0 0 1\nf 1//0 2//1 3//1\n"),
            "test.obj:6: index 0 (OBJ indices start at 1)");
}

TEST(ObjParse, ReportsFacesWithFewerThanThreeVertices) {
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "f 1 2\n"),
            "test.obj:5: face with 2 vertices (at least 3 needed)");
  EXPECT_EQ(parse_error(std::string(kFourVertices) + "f\n"),
            "test.obj:5: face with 0 vertices (at least 3 needed)");
}

TEST(ObjRead, ReportsAMissingFile) {
  const TempDir dir;
  const fs::path missing = dir.path() / "missing.obj";
  auto mesh = read_obj(missing);
  ASSERT_FALSE(mesh);
  EXPECT_EQ(mesh.error().message.rfind(missing.string() + ": cannot open file: ", 0), 0u)
      << mesh.error().message;
  EXPECT_NE(load_error(missing.string()).find(missing.string() + ": cannot open file"),
            std::string::npos);
}

TEST(ObjRead, ErrorsNameThePathOfTheFile) {
  const TempDir dir;
  const fs::path file = dir.write("bad.obj", "v 0 0 0\nv 0 0 zero\n");
  EXPECT_EQ(load_error(file.string()), file.string() + ":2: bad number 'zero'");
}

TEST(ObjRead, ReadsASingleFileAsAStillAnimation) {
  const TempDir dir;
  const fs::path file = dir.write("square.obj", square_obj(0.0f));
  auto loaded = load_animation(file.string());
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->label, "square");
  EXPECT_EQ(loaded->animation.keyframe_count(), 1u);
  EXPECT_EQ(loaded->animation.triangle_count(), 2u);
  EXPECT_EQ(loaded->animation.vertex_count(), 4u);
  // An existing file is read as such even if its name looks like a pattern.
  const fs::path percent = dir.write("grown_100%d.obj", square_obj(2.0f));
  auto literal = load_animation(percent.string());
  ASSERT_TRUE(literal) << literal.error().message;
  EXPECT_EQ(literal->animation.keyframe(0)[0].x, 2.0f);
}

TEST(ObjSequence, OrdersADirectoryByTheNumberInTheNames) {
  const TempDir dir;
  for (int n : {10, 2, 1, 33, 3})
    dir.write("frame_" + std::to_string(n) + ".obj", square_obj(float(n)));
  dir.write("notes.txt", "not a keyframe");
  auto loaded = load_animation(dir.path().string());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ASSERT_EQ(loaded->animation.keyframe_count(), 5u);
  const float expected[] = {1, 2, 3, 10, 33};
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(loaded->animation.keyframe(k)[0].x, expected[k]);
  EXPECT_EQ(loaded->label, dir.path().filename().string());
}

TEST(ObjSequence, ReadsPrintfPatternsFromZeroOrOne) {
  const TempDir dir;
  for (int n = 0; n < 4; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "hand_%02d.obj", n);
    dir.write(name, square_obj(float(n)));
  }
  dir.write("hand_05.obj", square_obj(5.0f));  // after a gap: not part of the sequence
  auto from_zero = load_animation((dir.path() / "hand_%02d.obj").string());
  ASSERT_TRUE(from_zero) << from_zero.error().message;
  EXPECT_EQ(from_zero->animation.keyframe_count(), 4u);
  EXPECT_EQ(from_zero->animation.keyframe(3)[0].x, 3.0f);
  EXPECT_EQ(from_zero->label, "hand_%02d");

  for (int n = 1; n <= 12; ++n) dir.write("ben" + std::to_string(n) + ".obj", square_obj(float(n)));
  auto from_one = load_animation((dir.path() / "ben%d.obj").string());
  ASSERT_TRUE(from_one) << from_one.error().message;
  EXPECT_EQ(from_one->animation.keyframe_count(), 12u);
  EXPECT_EQ(from_one->animation.keyframe(0)[0].x, 1.0f);
  EXPECT_EQ(from_one->animation.keyframe(11)[0].x, 12.0f);

  EXPECT_NE(load_error((dir.path() / "none_%04d.obj").string()).find("no keyframe files"),
            std::string::npos);
  EXPECT_NE(load_error((dir.path() / "a_%d_%d.obj").string()).find("exactly one integer"),
            std::string::npos);
  EXPECT_NE(load_error((dir.path() / "a_%s.obj").string()).find("exactly one integer"),
            std::string::npos);
}

TEST(ObjSequence, ReportsAnEmptyDirectory) {
  const TempDir dir;
  dir.write("readme.txt", "no keyframes here");
  EXPECT_EQ(load_error(dir.path().string()), dir.path().string() + ": no .obj files");
}

TEST(ObjSequence, ReportsAKeyframeWithAnotherVertexCount) {
  const TempDir dir;
  dir.write("hand_00.obj", square_obj(0.0f));
  dir.write("hand_01.obj", square_obj(1.0f));
  dir.write("hand_02.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string first = (dir.path() / "hand_00.obj").string();
  EXPECT_EQ(load_error((dir.path() / "hand_%02d.obj").string()),
            (dir.path() / "hand_02.obj").string() + ": 3 vertices, " + first + " has 4");
}

TEST(ObjSequence, ReportsTheLineOfAFaceThatDiffers) {
  const TempDir dir;
  dir.write("hand_00.obj", square_obj(0.0f));
  dir.write("hand_01.obj", std::string(kFourVertices) + "f 1 2 3\nf 1 4 3\n");
  EXPECT_EQ(load_error(dir.path().string()), (dir.path() / "hand_01.obj").string() +
                                                 ":6: face differs from " +
                                                 (dir.path() / "hand_00.obj").string() + ":6");
  dir.write("hand_01.obj", std::string(kFourVertices) + "f 1 2 3\n");
  EXPECT_NE(load_error(dir.path().string()).find("hand_01.obj: 1 triangles, "), std::string::npos);
  dir.write("hand_01.obj", square_obj(1.0f) + "f 2 3 4\n");
  EXPECT_NE(load_error(dir.path().string()).find("hand_01.obj:7: face beyond the 2 triangles"),
            std::string::npos);
}

TEST(ObjSequence, ReportsTheFirstFailingFileInOrder) {
  const TempDir dir;
  for (int n = 0; n < 40; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "f%03d.obj", n);
    dir.write(name, n == 17 || n == 29 ? "v 0 0 bad\n" : square_obj(float(n)));
  }
  for (int run = 0; run < 5; ++run)
    EXPECT_EQ(load_error(dir.path().string()),
              (dir.path() / "f017.obj").string() + ":1: bad number 'bad'");
}

TEST(ObjSequence, RejectsMissingModelsAndUnknownSpecs) {
  // Model files go to their readers by extension, in any case, which name a missing file.
  EXPECT_EQ(load_error("walk.gltf"), "walk.gltf: cannot open file: No such file or directory");
  EXPECT_EQ(load_error("walk.GLB"), "walk.GLB: cannot open file: No such file or directory");
  EXPECT_EQ(load_error("walk.Md2"), "walk.Md2: cannot open file: No such file or directory");
  const std::string unknown = load_error("/no/such/thing.ply");
  EXPECT_EQ(unknown.rfind("/no/such/thing.ply: ", 0), 0u) << unknown;
  for (const char* form : {"builtin:NAME", "directory", "pattern", ".obj"})
    EXPECT_NE(unknown.find(form), std::string::npos) << unknown;
  EXPECT_NE(load_error("builtin:teapot").find("teapot"), std::string::npos);
}

TEST(ObjSequence, LoadsBuiltinsWithTheirViewDistance) {
  for (const BuiltinAnimationInfo& info : builtin_animations()) {
    auto loaded = load_animation("builtin:" + std::string(info.name));
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_EQ(loaded->label, info.name);
    EXPECT_EQ(loaded->view_distance, info.view_distance);
    EXPECT_EQ(loaded->animation.keyframe_count(), info.keyframes);
  }
}

TEST(ObjWrite, RoundTripsAwkwardFloatsBitwise) {
  const float tiny = std::numeric_limits<float>::denorm_min();
  const float big = std::numeric_limits<float>::max();
  std::vector<Vec3> positions = {{0.1f, -0.0f, 1e-30f},
                                 {tiny, -big, 3.4028233e38f},
                                 {1.0f / 3.0f, 123456.789f, -7e-8f},
                                 {std::nextafter(1.0f, 2.0f), 16777217.0f, -1.17549435e-38f}};
  std::mt19937 random(12345);
  std::uniform_real_distribution<float> coordinate(-1000.0f, 1000.0f);
  for (int i = 0; i < 200; ++i)
    positions.push_back({coordinate(random), coordinate(random) * 1e-6f, coordinate(random)});
  std::vector<Face> faces;
  for (std::uint32_t i = 0; i + 2 < positions.size(); ++i) faces.push_back({i, i + 1, i + 2});
  auto animation = Animation::create(faces, {positions});
  ASSERT_TRUE(animation) << animation.error().message;
  const ObjMesh mesh = parse_ok(format_obj(*animation, 0));
  EXPECT_TRUE(bitwise_equal(mesh.positions, positions));
  EXPECT_TRUE(same_faces(mesh.faces, faces));
}

TEST(ObjWrite, ExportedBuiltinsLoadBackExactly) {
  const TempDir dir;
  for (const BuiltinAnimationInfo& info : builtin_animations()) {
    const auto start = std::chrono::steady_clock::now();
    auto original = make_builtin_animation(info.name);
    ASSERT_TRUE(original) << original.error().message;
    const fs::path out = dir.path() / std::string(info.name);
    auto written = write_obj_sequence(*original, out);
    ASSERT_TRUE(written) << written.error().message;
    EXPECT_TRUE(fs::exists(out / "frame_0000.obj"));
    auto loaded = load_animation(out.string());
    ASSERT_TRUE(loaded) << loaded.error().message;
    const Animation& copy = loaded->animation;
    EXPECT_TRUE(same_faces(copy.faces(), original->faces())) << info.name;
    ASSERT_EQ(copy.keyframe_count(), original->keyframe_count()) << info.name;
    for (std::size_t k = 0; k < copy.keyframe_count(); ++k)
      EXPECT_TRUE(bitwise_equal(copy.keyframe(k), original->keyframe(k))) << info.name << " " << k;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("round trip of builtin:%s (%zu triangles, %zu keyframes): %.2f s\n",
                std::string(info.name).c_str(), copy.triangle_count(), copy.keyframe_count(),
                seconds);
    fs::remove_all(out);
  }
}

TEST(ObjWrite, ReplacesAnOlderLongerSequence) {
  const TempDir dir;
  const Animation long_cube = test::make_cube(6, {0.25f, 0, 0});
  const Animation short_cube = test::make_cube(2, {0, 1, 0});
  ASSERT_TRUE(write_obj_sequence(long_cube, dir.path()));
  dir.write("keep.txt", "not ours");
  ASSERT_TRUE(write_obj_sequence(short_cube, dir.path()));
  auto loaded = load_animation(dir.path().string());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ASSERT_EQ(loaded->animation.keyframe_count(), 2u);
  EXPECT_TRUE(bitwise_equal(loaded->animation.keyframe(1), short_cube.keyframe(1)));
  EXPECT_TRUE(fs::exists(dir.path() / "keep.txt"));
}

TEST(ObjWrite, AFailedExportLeavesNoFileBehind) {
  const TempDir dir;
  const Animation cube = test::make_cube(4, {0.25f, 0, 0});
  // A directory where keyframe 2 should go: renaming onto it fails, even for root.
  const fs::path out = dir.path() / "out";
  fs::create_directories(out / obj_sequence_file_name(2));
  auto written = write_obj_sequence(cube, out);
  ASSERT_FALSE(written);
  EXPECT_NE(written.error().message.find(obj_sequence_file_name(2)), std::string::npos)
      << written.error().message;
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(out)) left.push_back(entry.path().filename());
  EXPECT_EQ(left, std::vector<std::string>{obj_sequence_file_name(2)});

  // A directory below a regular file cannot be created at all.
  const fs::path file = dir.write("plain.txt", "x");
  auto below_file = write_obj_sequence(cube, file / "out");
  ASSERT_FALSE(below_file);
  EXPECT_NE(below_file.error().message.find("cannot create directory"), std::string::npos);
}

}  // namespace
}  // namespace bihrt
