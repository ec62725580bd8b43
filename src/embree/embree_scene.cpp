#include "bihrt/embree/embree_scene.hpp"

#include <cstring>

namespace bihrt {

namespace {

static_assert(sizeof(Face) == 3 * sizeof(unsigned), "Face must be Embree's RTC_FORMAT_UINT3");
static_assert(sizeof(Vec3) == 3 * sizeof(float), "Vec3 must be Embree's RTC_FORMAT_FLOAT3");

Result<EmbreeBufferHandle> copy_to_new_buffer(const EmbreeDevice& device, const void* data,
                                              std::size_t bytes, std::size_t padding,
                                              const char* what) {
  EmbreeBufferHandle buffer(rtcNewBuffer(device.handle(), bytes + padding));
  if (auto ok = device.check(what); !ok) return ok.error();
  auto* target = static_cast<unsigned char*>(rtcGetBufferData(buffer.get()));
  std::memcpy(target, data, bytes);
  std::memset(target + bytes, 0, padding);
  return buffer;
}

}  // namespace

Result<EmbreeBufferHandle> make_index_buffer(const EmbreeDevice& device,
                                             std::span<const Face> faces) {
  return copy_to_new_buffer(device, faces.data(), faces.size_bytes(), 0, "index buffer");
}

Result<EmbreeBufferHandle> make_vertex_buffer(const EmbreeDevice& device,
                                              std::span<const Vec3> positions) {
  // The 16-byte load of the last vertex reads 4 bytes past it.
  return copy_to_new_buffer(device, positions.data(), positions.size_bytes(), sizeof(float),
                            "vertex buffer");
}

Result<EmbreeBufferHandle> make_shared_vertex_buffer(const EmbreeDevice& device,
                                                     std::span<Vec3> storage) {
  EmbreeBufferHandle buffer(
      rtcNewSharedBuffer(device.handle(), storage.data(), storage.size_bytes()));
  if (auto ok = device.check("shared vertex buffer"); !ok) return ok.error();
  return buffer;
}

Result<EmbreeScene> EmbreeScene::create(const EmbreeDevice& device, const EmbreeBuildConfig& config,
                                        RTCBuffer indices, std::size_t triangle_count,
                                        std::span<const RTCBuffer> time_steps,
                                        std::size_t vertex_count) {
  EmbreeGeometryHandle geometry(rtcNewGeometry(device.handle(), RTC_GEOMETRY_TYPE_TRIANGLE));
  rtcSetGeometryBuildQuality(geometry.get(), config.geometry_quality);
  rtcSetGeometryTimeStepCount(geometry.get(), static_cast<unsigned>(time_steps.size()));
  rtcSetGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0,
                       sizeof(Face), triangle_count);
  for (std::size_t step = 0; step < time_steps.size(); ++step)
    rtcSetGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, static_cast<unsigned>(step),
                         RTC_FORMAT_FLOAT3, time_steps[step], 0, sizeof(Vec3), vertex_count);
  rtcCommitGeometry(geometry.get());
  if (auto ok = device.check("triangle geometry"); !ok) return ok.error();

  EmbreeSceneHandle scene(rtcNewScene(device.handle()));
  rtcSetSceneFlags(scene.get(), config.scene_flags);
  rtcSetSceneBuildQuality(scene.get(), config.scene_quality);
  // A single geometry with a fixed ID: a hit reports geomID 0, a miss RTC_INVALID_GEOMETRY_ID.
  rtcAttachGeometryByID(scene.get(), geometry.get(), 0);
  rtcCommitScene(scene.get());
  if (auto ok = device.check("scene build"); !ok) return ok.error();
  return EmbreeScene(std::move(scene), std::move(geometry));
}

Result<void> EmbreeScene::commit_moved_vertices(const EmbreeDevice& device) {
  rtcUpdateGeometryBuffer(geometry_.get(), RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(geometry_.get());
  rtcCommitScene(scene_.get());
  return device.check("scene update");
}

}  // namespace bihrt
