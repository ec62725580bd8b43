// Renderer: one primary ray per pixel through any Strategy, shaded with smooth normals, a
// headlight, optional shadows and optional ambient occlusion.
//
// A frame has two timed phases, each over all tiles in parallel: trace (generate the primary
// rays of a tile and hand them to Strategy::intersect as one batch, so that packet strategies
// can trace packets) and shade (blend the normals to the frame's time, shade the hits, trace
// the shadow and occlusion rays through Strategy::occluded in batches). The renderer owns every
// buffer it needs and reuses it frame after frame: nothing is allocated per frame.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/render/camera.hpp"
#include "bihrt/render/image.hpp"
#include "bihrt/render/shading.hpp"
#include "bihrt/render/tile_scheduler.hpp"
#include "bihrt/result.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

struct RenderOptions {
  int width = 800;
  int height = 800;
  bool shadows = false;  ///< one shadow ray per lit hit pixel towards the key light
  int ao_samples = 0;    ///< ambient occlusion rays per hit pixel; 0: no ambient occlusion
  /// Length of the occlusion rays as a fraction of the diagonal of the animation's union bounds:
  /// long enough to darken creases, short enough that a closed room is not black.
  float ao_distance = 0.1f;
  /// A tile is one intersect() batch: 256 rays amortise the virtual call and give packet
  /// strategies square blocks of coherent rays.
  int tile_width = 16;
  int tile_height = 16;
  unsigned threads = 0;  ///< 0: one per hardware thread
  SchedulerKind scheduler = SchedulerKind::tbb;
  /// Motion blur: how long the shutter stays open, in keyframes, centred on the frame's time
  /// T. Each primary ray then sees the mesh at a time of its own in [T - shutter/2,
  /// T + shutter/2] (clamped to the animation), and so do the shadow and occlusion rays from
  /// its hit; the strategy must trace rays at their own time (Strategy::traces_own_time).
  /// 0: every ray at T, and the image is exactly the unblurred one.
  float shutter = 0.0f;
  /// Primary rays per pixel under an open shutter, their times stratified over it (one per
  /// equal part, jittered within the part) and their colours averaged in linear light.
  /// Without a shutter every sample would be the same ray, so one is traced.
  int samples = 1;
};

/// Most samples per pixel a render takes.
inline constexpr int kMaxSamplesPerPixel = 1024;

/// What one render() call did, for `bihrt bench`.
struct FrameStats {
  double trace_ms = 0.0;           ///< primary rays of the whole frame
  double shade_ms = 0.0;           ///< normal blending, shading, shadow and occlusion rays
  std::uint64_t rays = 0;          ///< primary + shadow + occlusion rays traced
  std::uint64_t primary_hits = 0;  ///< pixels whose primary ray hit a triangle
  /// Order-independent hash of every pixel's primary hit triangle (prim_checksum of
  /// prim_ids()): strategies that hit the same triangle in every pixel give the same value.
  std::uint64_t checksum = 0;
};

/// Part `index` of `count` of a frame's tiles, for sharing one frame among processes (`bihrt
/// render` under mpirun): the tiles whose row-major index is `index` modulo `count`. Dealt out
/// like cards rather than cut into bands, so that every part gets its share of the tiles in the
/// middle of the image, where the mesh usually is and the rays cost most.
struct TileShare {
  int index = 0;
  int count = 1;
};

/// The key light of a render through `camera`: above and behind the eye, the point shadow rays
/// aim at.
Vec3 key_light_of(const PinholeCamera& camera);

/// One pixel's share of the checksum: a 64-bit mix of its index and its triangle (kNoPrim for
/// a miss, so that a hit turning into a miss changes the sum too).
inline std::uint64_t pixel_checksum(std::uint32_t pixel, std::uint32_t prim) {
  // Steele et al.'s SplitMix64 finaliser: every input bit affects every output bit, so sums of
  // mixed values do not cancel the way sums of raw (pixel, prim) pairs would.
  std::uint64_t x = ((std::uint64_t{pixel} << 32) | prim) + 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The sum of pixel_checksum over row-major per-pixel triangle ids.
std::uint64_t prim_checksum(std::span<const std::uint32_t> prim_ids);

class Renderer {
 public:
  /// A renderer of `animation` (which must outlive it) seen through `camera`. Errors: a bad
  /// camera or image size, tile sizes or AO settings that are not positive.
  static Result<Renderer> create(const Animation& animation, const CameraSpec& camera,
                                 const RenderOptions& options);

  /// Renders global time T through `strategy`, which the caller has already prepared for T
  /// (so that building is timed apart from tracing). Every ray carries its time: T, or under
  /// an open shutter its sample's time, and then `strategy` must traces_own_time().
  FrameStats render(const Strategy& strategy, float time);
  /// render() of the tiles of `share` alone. The pixels of the other tiles are zero bytes and
  /// their prim_ids() kNoPrim, so that the images of parts 0 .. count-1, OR'ed byte by byte,
  /// are render()'s image exactly; the stats count the part's pixels alone, and the parts'
  /// rays, primary_hits and checksums add up to the whole frame's.
  FrameStats render(const Strategy& strategy, float time, TileShare share);

  /// Whether the shutter is open (RenderOptions::shutter > 0).
  bool motion_blurred() const { return options_.shutter > 0.0f; }
  /// Whether the last pass blended each hit's corner normals for it (under motion blur, or
  /// where the pass before hit fewer than a third as many pixels as the mesh has vertices)
  /// rather than every vertex's normal once: the image is the same either way.
  bool normals_per_hit() const { return normals_per_hit_; }

  /// The last frame.
  const Image& image() const { return image_; }
  /// The last frame's primary hit triangle per pixel, row-major, kNoPrim for a miss.
  std::span<const std::uint32_t> prim_ids() const { return prim_ids_; }

  const PinholeCamera& camera() const { return camera_; }
  /// Moves the camera (a fly-through), keeping the image size; the key light moves with it.
  /// Errors: those of PinholeCamera::create.
  Result<void> set_camera(const CameraSpec& camera);
  const RenderOptions& options() const { return options_; }
  /// The key light: above and behind the eye, the point shadow rays aim at.
  Vec3 key_light() const { return key_light_; }

 private:
  // A rectangle of pixels; its hits are stored contiguously from `first`, in for_each_pixel's
  // order.
  struct Tile {
    int x0 = 0, y0 = 0, width = 0, height = 0;
    std::size_t first = 0;
  };
  // The pixels of a tile in blocks of kBlock x kBlock, blocks and the pixels inside each in
  // row-major order: the 16 consecutive rays of a block are one 16-lane packet (two 8-lane
  // ones) over a square of the image, more coherent than a row of 16, so fewer of its lanes
  // part ways in the tree.
  static constexpr int kBlock = 4;
  /// block(x0, y0, width, height) for each block, in that order.
  template <class BlockFn>
  static void for_each_block(const Tile& tile, BlockFn&& block) {
    const int x_end = tile.x0 + tile.width, y_end = tile.y0 + tile.height;
    for (int by = tile.y0; by < y_end; by += kBlock)
      for (int bx = tile.x0; bx < x_end; bx += kBlock)
        block(bx, by, std::min(kBlock, x_end - bx), std::min(kBlock, y_end - by));
  }
  template <class PixelFn>
  static void for_each_pixel(const Tile& tile, PixelFn&& pixel) {
    for_each_block(tile, [&](int x0, int y0, int width, int height) {
      for (int y = y0; y < y0 + height; ++y)
        for (int x = x0; x < x0 + width; ++x) pixel(x, y);
    });
  }
  // A hit pixel being shaded.
  struct SurfacePoint {
    int x = 0, y = 0;
    float time = 0.0f;  // of the primary ray, which the secondary rays keep
    Vec3 origin;        // the hit point, offset so that secondary rays miss their own triangle
    Vec3 normal;        // smooth (interpolated vertex normals), unit, facing the eye
    Vec3 geometric;     // of the hit triangle at the frame's time, unit, facing the eye
    Vec3 to_light;
    ShadingTerms terms;
  };
  // A hit pixel waiting for its surface point.
  struct HitPixel {
    int x = 0, y = 0;
    Hit hit;
  };
  // Scratch of one worker slot, sized for one tile.
  // Ambient occlusion samples of a pixel traced in one batch (trace_occlusion_rays()).
  static constexpr int kOcclusionBatchSamples = 4;
  struct Slot {
    std::vector<Ray> rays;
    std::vector<std::uint8_t> occluded;
    std::vector<std::uint32_t> owner;  // surface index of each secondary ray
    std::vector<HitPixel> hit_pixels;
    std::vector<SurfacePoint> surfaces;
  };
  // Per-tile counters, padded so that neighbouring tiles' threads do not share a cache line.
  struct alignas(64) TileTally {
    std::uint64_t secondary_rays = 0;
    std::uint64_t hits = 0;
    std::uint64_t checksum = 0;
  };

  Renderer(const Animation& animation, const PinholeCamera& camera, const RenderOptions& options);

  // The time pixel (x, y)'s primary ray of sample `sample_` sees the mesh at: the frame's time
  // without motion blur.
  float sample_time(int x, int y) const;
  // Makes share_tiles_ the tiles of `share`, and blanks the pixels of the others.
  void select_tiles(TileShare share);
  // One pass over the tiles of share_tiles_: the primary rays of sample `sample_` and their
  // shading.
  FrameStats render_pass(const Strategy& strategy);
  void trace_tile(const Strategy& strategy, std::size_t tile, Slot& slot);
  void shade_tile(const Strategy& strategy, std::size_t tile, Slot& slot);
  // A pixel's colour: into the image, or under motion blur added to its sum.
  void put_colour(int x, int y, const Vec3& linear);
  // put_colour() of each surface's shade().
  void put_colours(std::span<const SurfacePoint> surfaces);
  void put_background(int x, int y);
  /// The sum of pixel_checksum over the tile's pixels, once their ids are stored.
  std::uint64_t tile_checksum(const Tile& tile) const;
  // The surface points of `pixels`, into out[0, pixels.size()).
  void surface_points(std::span<const HitPixel> pixels, SurfacePoint* out) const;
  void trace_shadow_rays(const Strategy& strategy, Slot& slot, std::size_t count,
                         TileTally& tally) const;
  void trace_occlusion_rays(const Strategy& strategy, Slot& slot, std::size_t count,
                            TileTally& tally) const;
  // The occlusion rays of samples [first, first + batch) of each of `surfaces`, surface by
  // surface, into `rays`.
  void put_occlusion_rays(std::span<const SurfacePoint> surfaces, int first, int batch,
                          Ray* rays) const;

  const Animation* animation_;
  PinholeCamera camera_;
  RenderOptions options_;
  std::unique_ptr<TileScheduler> scheduler_;
  float time_ = 0.0f;
  KeyframeTime keyframe_time_;
  int sample_ = 0;                   // the sample being traced, under motion blur
  float surface_offset_ = 0.0f;      // along the normal, relative to the scene size
  float occlusion_distance_ = 0.0f;  // in scene units
  Vec3 key_light_;

  std::vector<Tile> tiles_;
  std::vector<std::size_t> share_tiles_;  // indices into tiles_ of the tiles being rendered
  std::size_t share_pixels_ = 0;          // in share_tiles_
  std::vector<Slot> slots_;
  std::vector<TileTally> tallies_;
  std::vector<Hit> hits_;  // tile by tile, see Tile::first
  std::vector<std::uint32_t> prim_ids_;
  std::vector<Vec3> normals_;  // vertex normals blended to the frame's time
  // Whether this pass's hits blend their corners' normals themselves instead of reading
  // normals_ (normals_per_hit()), and the hits of the pass before, which decide it.
  bool normals_per_hit_ = false;
  std::optional<std::size_t> hits_last_pass_;
  std::vector<Rgb8> background_;         // per row: the gradient costs three divisions per pixel
  std::vector<Vec3> colour_sums_;        // per pixel, row-major, in linear light (motion blur only)
  std::vector<Vec3> background_linear_;  // background_ in linear light (motion blur only)
  Image image_;
};

}  // namespace bihrt
