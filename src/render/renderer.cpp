#include "bihrt/render/renderer.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>

#include "pixel_batches.hpp"

namespace bihrt {

namespace {

using Clock = std::chrono::steady_clock;

double milliseconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

Result<void> validate(const RenderOptions& options) {
  if (options.tile_width <= 0 || options.tile_height <= 0)
    return Error{"tile size " + std::to_string(options.tile_width) + "x" +
                 std::to_string(options.tile_height) + " is not positive"};
  if (options.ao_samples < 0)
    return Error{"ambient occlusion samples " + std::to_string(options.ao_samples) +
                 " is negative"};
  if (options.ao_samples > 0 && !(options.ao_distance > 0.0f))
    return Error{"ambient occlusion distance must be positive"};
  if (!(options.shutter >= 0.0f && options.shutter < kInfinity))
    return Error{"shutter " + std::to_string(options.shutter) +
                 " must be a finite time of 0 or more keyframes"};
  if (options.samples < 1 || options.samples > kMaxSamplesPerPixel)
    return Error{"samples per pixel " + std::to_string(options.samples) + " must be from 1 to " +
                 std::to_string(kMaxSamplesPerPixel)};
  return {};
}

}  // namespace

// Above and behind the eye, so that the lit side faces the camera.
Vec3 key_light_of(const PinholeCamera& camera) {
  const float view_distance = length(camera.spec().look_at - camera.spec().eye);
  return camera.spec().eye +
         (camera.up() * 0.6f - camera.forward() * 0.3f + camera.right() * 0.3f) * view_distance;
}

std::uint64_t prim_checksum(std::span<const std::uint32_t> prim_ids) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < prim_ids.size(); ++i)
    sum += pixel_checksum(static_cast<std::uint32_t>(i), prim_ids[i]);
  return sum;
}

Result<Renderer> Renderer::create(const Animation& animation, const CameraSpec& camera,
                                  const RenderOptions& options) {
  if (auto valid = validate(options); !valid) return valid.error();
  auto pinhole = PinholeCamera::create(camera, options.width, options.height);
  if (!pinhole) return pinhole.error();
  return Renderer(animation, *pinhole, options);
}

Result<void> Renderer::set_camera(const CameraSpec& camera) {
  auto pinhole = PinholeCamera::create(camera, options_.width, options_.height);
  if (!pinhole) return pinhole.error();
  camera_ = *pinhole;
  key_light_ = key_light_of(camera_);
  return {};
}

Renderer::Renderer(const Animation& animation, const PinholeCamera& camera,
                   const RenderOptions& options)
    : animation_(&animation),
      camera_(camera),
      options_(options),
      scheduler_(make_tile_scheduler(options.scheduler, options.threads)) {
  const float diagonal = std::max(animation.union_bounds().diagonal(), 1e-6f);
  // Far above the rounding error of a hit point (~1e-7 of its coordinates), far below any
  // feature a renderer at these resolutions can show.
  surface_offset_ = 1e-4f * diagonal;
  occlusion_distance_ = options.ao_distance * diagonal;
  key_light_ = key_light_of(camera);

  const int width = options.width;
  const int height = options.height;
  std::size_t first = 0;
  for (int y0 = 0; y0 < height; y0 += options.tile_height)
    for (int x0 = 0; x0 < width; x0 += options.tile_width) {
      const Tile tile{x0, y0, std::min(options.tile_width, width - x0),
                      std::min(options.tile_height, height - y0), first};
      first += std::size_t(tile.width) * std::size_t(tile.height);
      tiles_.push_back(tile);
    }
  const std::size_t tile_pixels =
      std::size_t(options.tile_width) * std::size_t(options.tile_height);
  slots_.resize(scheduler_->slot_count());
  for (Slot& slot : slots_) {
    slot.rays.resize(tile_pixels * std::size_t(kOcclusionBatchSamples));
    slot.occluded.resize(tile_pixels * std::size_t(kOcclusionBatchSamples));
    slot.owner.resize(tile_pixels);
    slot.hit_pixels.resize(tile_pixels);
    slot.surfaces.resize(tile_pixels);
  }
  share_tiles_.reserve(tiles_.size());
  tallies_.resize(tiles_.size());
  hits_.resize(first);
  prim_ids_.resize(first, kNoPrim);
  normals_.resize(animation.vertex_count());
  image_ = Image(width, height);
  if (options.shutter > 0.0f) colour_sums_.resize(first);
  background_.resize(std::size_t(height));
  for (int y = 0; y < height; ++y) background_[std::size_t(y)] = background_colour(y, height);
  if (options.shutter > 0.0f)
    for (const Rgb8 colour : background_) background_linear_.push_back(to_linear(colour));
}

FrameStats Renderer::render(const Strategy& strategy, float time) {
  return render(strategy, time, TileShare{});
}

FrameStats Renderer::render(const Strategy& strategy, float time, TileShare share) {
  select_tiles(share);
  time_ = time;
  keyframe_time_ = animation_->locate(time);
  sample_ = 0;
  if (!motion_blurred()) return render_pass(strategy);

  assert(strategy.traces_own_time() && "a strategy that sees each ray at its own time");
  std::fill(colour_sums_.begin(), colour_sums_.end(), Vec3{0.0f});
  FrameStats stats;
  for (sample_ = 0; sample_ < options_.samples; ++sample_) {
    const FrameStats pass = render_pass(strategy);
    stats.trace_ms += pass.trace_ms;
    stats.shade_ms += pass.shade_ms;
    stats.rays += pass.rays;
    stats.primary_hits += pass.primary_hits;
    stats.checksum += pass.checksum;
  }
  const float scale = 1.0f / static_cast<float>(options_.samples);
  const int width = image_.width();
  for (const std::size_t index : share_tiles_) {
    const Tile& tile = tiles_[index];
    for (int y = tile.y0; y < tile.y0 + tile.height; ++y)
      for (int x = tile.x0; x < tile.x0 + tile.width; ++x)
        image_.at(x, y) =
            to_rgb8(colour_sums_[std::size_t(y) * std::size_t(width) + std::size_t(x)] * scale);
  }
  return stats;
}

void Renderer::select_tiles(TileShare share) {
  assert(share.count >= 1 && share.index >= 0 && share.index < share.count);
  // The whole frame overwrites every pixel; a part leaves the others' pixels as zero bytes.
  if (share.count > 1) {
    std::fill(image_.pixels().begin(), image_.pixels().end(), Rgb8{});
    std::fill(prim_ids_.begin(), prim_ids_.end(), kNoPrim);
  }
  share_tiles_.clear();
  share_pixels_ = 0;
  for (auto index = std::size_t(share.index); index < tiles_.size();
       index += std::size_t(share.count)) {
    share_tiles_.push_back(index);
    share_pixels_ += std::size_t(tiles_[index].width) * std::size_t(tiles_[index].height);
  }
}

float Renderer::sample_time(int x, int y) const {
  if (!motion_blurred()) return time_;
  // Stratified: sample s of N falls in the s-th N-th of the shutter, at a point that depends
  // only on the pixel's block and the sample (the same on every run and any number of
  // threads). One time per kBlock x kBlock block keeps a block's rays one packet: a
  // keyframe-pair tree traces rays of one time together, and rays of as many times as pixels
  // one by one, several times slower. Each pixel still sees N stratified times.
  const int blocks_per_row = (image_.width() + kBlock - 1) / kBlock;
  const auto block = static_cast<std::uint32_t>((y / kBlock) * blocks_per_row + x / kBlock);
  const float jitter = hash_to_unit(block, static_cast<std::uint32_t>(sample_), 2);
  const float open =
      (static_cast<float>(sample_) + jitter) / static_cast<float>(options_.samples) - 0.5f;
  return std::clamp(time_ + options_.shutter * open, 0.0f, animation_->duration());
}

FrameStats Renderer::render_pass(const Strategy& strategy) {
  FrameStats stats;
  const auto start = Clock::now();
  auto trace = [&](std::size_t tile, std::size_t slot) {
    assert(slot < slots_.size());
    trace_tile(strategy, share_tiles_[tile], slots_[slot]);
  };
  scheduler_->for_each_tile(share_tiles_.size(), trace);
  const auto traced = Clock::now();

  // Each hit blends its corners' normals itself under motion blur (the hits' own times), and
  // where there are far fewer hits than vertices (a mesh a few pixels wide: Ben from afar hits
  // 1,000 pixels of 40,000 at 200x200, and blending its 40,000 normals cost 12% of such a
  // frame); otherwise every vertex's normal is blended once. The same floats either way.
  normals_per_hit_ =
      motion_blurred() || (hits_last_pass_ && 3 * *hits_last_pass_ < animation_->vertex_count());
  if (!normals_per_hit_) animation_->blend_normals(time_, normals_);
  auto shade = [&](std::size_t tile, std::size_t slot) {
    assert(slot < slots_.size());
    shade_tile(strategy, share_tiles_[tile], slots_[slot]);
  };
  scheduler_->for_each_tile(share_tiles_.size(), shade);
  const auto shaded = Clock::now();

  stats.trace_ms = milliseconds(start, traced);
  stats.shade_ms = milliseconds(traced, shaded);
  stats.rays = share_pixels_;
  for (const std::size_t index : share_tiles_) {
    const TileTally& tally = tallies_[index];
    stats.rays += tally.secondary_rays;
    stats.primary_hits += tally.hits;
    stats.checksum += tally.checksum;
  }
  hits_last_pass_ = stats.primary_hits;
  return stats;
}

void Renderer::trace_tile(const Strategy& strategy, std::size_t index, Slot& slot) {
  const Tile& tile = tiles_[index];
  Ray* rays = slot.rays.data();
  // sample_time() is one time per block of the image; a tile's blocks are the image's, and
  // whole, unless the tile's size is not a multiple of kBlock.
  static_assert(kBlock == 4, "whole blocks take primary_rays_4x4()");
  const auto in_one_block = [](int first) { return first % kBlock == 0; };
  for_each_block(tile, [&](int x0, int y0, int width, int height) {
    if (width == kBlock && height == kBlock &&
        (!motion_blurred() || (in_one_block(x0) && in_one_block(y0)))) {
      camera_.primary_rays_4x4(x0, y0, sample_time(x0, y0), rays);
      rays += kBlock * kBlock;
      return;
    }
    for (int y = y0; y < y0 + height; ++y)
      for (int x = x0; x < x0 + width; ++x) *rays++ = camera_.primary_ray(x, y, sample_time(x, y));
  });
  const auto count = static_cast<std::size_t>(rays - slot.rays.data());
  strategy.intersect_batch(std::span<const Ray>(slot.rays.data(), count),
                           std::span<Hit>(hits_.data() + tile.first, count));
}

std::uint64_t Renderer::tile_checksum(const Tile& tile) const {
  // Over the ids just stored, row by row, as wide as the CPU allows: mixed pixel by pixel
  // along with the shading, the sum cost as much as the rest of a missed pixel.
  const auto width = std::size_t(image_.width());
  std::uint64_t sum = 0;
  for (int y = tile.y0; y < tile.y0 + tile.height; ++y) {
    const std::size_t first = std::size_t(y) * width + std::size_t(tile.x0);
    sum += detail::checksum_row(prim_ids_.data() + first, std::uint32_t(first),
                                std::size_t(tile.width));
  }
  return sum;
}

inline void Renderer::put_background(int x, int y) {
  if (!motion_blurred()) {
    image_.at(x, y) = background_[std::size_t(y)];
    return;
  }
  colour_sums_[std::size_t(y) * std::size_t(image_.width()) + std::size_t(x)] +=
      background_linear_[std::size_t(y)];
}

void Renderer::shade_tile(const Strategy& strategy, std::size_t index, Slot& slot) {
  const Tile& tile = tiles_[index];
  TileTally& tally = tallies_[index];
  tally = {};
  const int width = image_.width();
  const Hit* hit = hits_.data() + tile.first;
  std::size_t surfaces = 0;
  for_each_pixel(tile, [&](int x, int y) {
    prim_ids_[std::size_t(y) * std::size_t(width) + std::size_t(x)] = hit->prim;
    if (hit->found())
      slot.hit_pixels[surfaces++] = {x, y, *hit};
    else
      put_background(x, y);
    ++hit;
  });
  surface_points(std::span(slot.hit_pixels.data(), surfaces), slot.surfaces.data());
  tally.checksum = tile_checksum(tile);
  tally.hits = surfaces;
  if (options_.shadows) trace_shadow_rays(strategy, slot, surfaces, tally);
  if (options_.ao_samples > 0) trace_occlusion_rays(strategy, slot, surfaces, tally);
  put_colours(std::span(slot.surfaces.data(), surfaces));
}

void Renderer::put_colours(std::span<const SurfacePoint> surfaces) {
  // A batch at a time: the terms gathered, shade() and to_rgb8() as wide as the CPU allows
  // (detail::colour_arithmetic), then the pixels.
  using detail::kPixelBatch;
  detail::ColourBatch batch;
  for (std::size_t first = 0; first < surfaces.size(); first += kPixelBatch) {
    const std::size_t count = std::min(kPixelBatch, surfaces.size() - first);
    const SurfacePoint* points = surfaces.data() + first;
    for (std::size_t i = 0; i < count; ++i) {
      const ShadingTerms& terms = points[i].terms;
      batch.headlight[i] = terms.headlight, batch.key[i] = terms.key;
      batch.visibility[i] = terms.visibility, batch.ambient_occlusion[i] = terms.ambient_occlusion;
    }
    detail::colour_arithmetic(batch, count, motion_blurred());
    for (std::size_t i = 0; i < count; ++i) {
      if (motion_blurred())
        put_colour(points[i].x, points[i].y,
                   {batch.linear[0][i], batch.linear[1][i], batch.linear[2][i]});
      else
        image_.at(points[i].x, points[i].y) = {batch.channel[0][i], batch.channel[1][i],
                                               batch.channel[2][i]};
    }
  }
}

void Renderer::put_colour(int x, int y, const Vec3& linear) {
  if (!motion_blurred()) {
    image_.at(x, y) = to_rgb8(linear);
    return;
  }
  colour_sums_[std::size_t(y) * std::size_t(image_.width()) + std::size_t(x)] += linear;
}

void Renderer::surface_points(std::span<const HitPixel> pixels, SurfacePoint* out) const {
  // A batch at a time: each hit's corners and normals gathered one by one; then the arithmetic
  // (detail::surface_arithmetic, as wide as the CPU allows: one hit at a time, its four square
  // roots and divisions were a fifth of the shading at 800x800); then the points written out.
  using detail::kPixelBatch;
  detail::SurfaceBatch batch;
  float times[kPixelBatch];
  using detail::lane, detail::set_lane;
  const detail::SurfaceFrame frame{&camera_, key_light_, surface_offset_};
  for (std::size_t first = 0; first < pixels.size(); first += kPixelBatch) {
    const std::size_t count = std::min(kPixelBatch, pixels.size() - first);
    for (std::size_t i = 0; i < count; ++i) {
      const HitPixel& pixel = pixels[first + i];
      batch.px[i] = pixel.x, batch.py[i] = pixel.y;
      times[i] = sample_time(pixel.x, pixel.y);
      batch.u[i] = pixel.hit.u, batch.v[i] = pixel.hit.v, batch.t[i] = pixel.hit.t;
      // Only the three corners are blended: the whole mesh at the ray's time is the
      // strategy's business.
      const KeyframeTime at = motion_blurred() ? animation_->locate(times[i]) : keyframe_time_;
      const auto start = animation_->pair_start(at.pair);
      const auto end = animation_->pair_end(at.pair);
      const Face& face = animation_->faces()[pixel.hit.prim];
      const auto corner_at = [&](int k) { return lerp(start[face[k]], end[face[k]], at.t); };
      const Vec3 c0 = corner_at(0);
      set_lane(batch.corner[0], i, c0);
      set_lane(batch.corner[1], i, corner_at(1) - c0);
      set_lane(batch.corner[2], i, corner_at(2) - c0);
      for (int k = 0; k < 3; ++k)
        set_lane(batch.normal[k], i,
                 normals_per_hit_ ? animation_->blended_normal(face[k], at) : normals_[face[k]]);
    }
    detail::surface_arithmetic(frame, batch, count);
    for (std::size_t i = 0; i < count; ++i) {
      SurfacePoint& surface = out[first + i];
      surface = SurfacePoint{};
      surface.x = batch.px[i];
      surface.y = batch.py[i];
      surface.time = times[i];
      surface.origin = lane(batch.origin, i);
      surface.normal = lane(batch.smooth, i);
      surface.geometric = lane(batch.geometric, i);
      surface.to_light = lane(batch.to_light, i);
      surface.terms.headlight = batch.headlight[i];
      surface.terms.key = batch.key[i];
    }
  }
}

void Renderer::trace_shadow_rays(const Strategy& strategy, Slot& slot, std::size_t count,
                                 TileTally& tally) const {
  // A point whose normal faces away from the light is unlit whatever lies between, and one
  // whose triangle does is shadowed by that triangle: no ray needed for either.
  std::size_t rays = 0;
  for (std::size_t s = 0; s < count; ++s) {
    SurfacePoint& surface = slot.surfaces[s];
    if (surface.terms.key <= 0.0f) continue;
    if (dot(surface.to_light, surface.geometric) <= 0.0f) {
      surface.terms.visibility = 0.0f;
      continue;
    }
    Ray& ray = slot.rays[rays];
    ray = Ray{surface.origin, surface.to_light, 0.0f, 1.0f, surface.time};
    slot.owner[rays++] = static_cast<std::uint32_t>(s);
  }
  strategy.occluded_batch(std::span<const Ray>(slot.rays.data(), rays),
                          std::span<std::uint8_t>(slot.occluded.data(), rays));
  for (std::size_t r = 0; r < rays; ++r)
    if (slot.occluded[r]) slot.surfaces[slot.owner[r]].terms.visibility = 0.0f;
  tally.secondary_rays += rays;
}

void Renderer::trace_occlusion_rays(const Strategy& strategy, Slot& slot, std::size_t count,
                                    TileTally& tally) const {
  std::vector<SurfacePoint>& surfaces = slot.surfaces;
  for (std::size_t s = 0; s < count; ++s) surfaces[s].terms.ambient_occlusion = 0.0f;
  // Up to kOcclusionBatchSamples samples per batch, a pixel's samples side by side: sorted by
  // octant, a packet's rays then start from a few neighbouring pixels rather than from all
  // over the tile. The scratch stays at that many rays per pixel whatever the sample count.
  const int samples = options_.ao_samples;
  for (int first = 0; first < samples; first += kOcclusionBatchSamples) {
    const int batch = std::min(kOcclusionBatchSamples, samples - first);
    const std::size_t rays = count * std::size_t(batch);
    put_occlusion_rays(std::span(surfaces.data(), count), first, batch, slot.rays.data());
    strategy.occluded_batch(std::span<const Ray>(slot.rays.data(), rays),
                            std::span<std::uint8_t>(slot.occluded.data(), rays));
    for (std::size_t r = 0; r < rays; ++r)
      if (!slot.occluded[r]) surfaces[r / std::size_t(batch)].terms.ambient_occlusion += 1.0f;
  }
  const float scale = 1.0f / static_cast<float>(samples);
  for (std::size_t s = 0; s < count; ++s) surfaces[s].terms.ambient_occlusion *= scale;
  tally.secondary_rays += count * std::size_t(samples);
}

void Renderer::put_occlusion_rays(std::span<const SurfacePoint> surfaces, int first, int batch,
                                  Ray* rays) const {
  // A batch of rays at a time: each one's surface gathered, the directions computed as wide as
  // the CPU allows (detail::occlusion_directions: one at a time, the hash, the sine and cosine
  // and the basis were a sixth of a frame with 4 samples), then the rays written.
  using detail::kPixelBatch, detail::lane, detail::set_lane;
  detail::OcclusionBatch lanes;
  const SurfacePoint* owners[kPixelBatch];
  const int width = image_.width();
  std::size_t surface = 0;
  int sample = first;  // of `surface`: the rays go surface by surface, `batch` samples each
  const std::size_t total = surfaces.size() * std::size_t(batch);
  for (std::size_t begin = 0; begin < total; begin += kPixelBatch) {
    const std::size_t count = std::min(kPixelBatch, total - begin);
    for (std::size_t i = 0; i < count; ++i) {
      const SurfacePoint& point = surfaces[surface];
      owners[i] = &point;
      set_lane(lanes.smooth, i, point.normal);
      set_lane(lanes.geometric, i, point.geometric);
      lanes.pixel[i] = static_cast<std::uint32_t>(point.y * width + point.x);
      // Each motion-blur sample draws directions of its own.
      lanes.sample[i] = static_cast<std::uint32_t>(sample_ * options_.ao_samples + sample);
      if (++sample == first + batch) sample = first, ++surface;
    }
    detail::occlusion_directions(lanes, count);
    for (std::size_t i = 0; i < count; ++i)
      rays[begin + i] = Ray{owners[i]->origin, lane(lanes.direction, i), 0.0f, occlusion_distance_,
                            owners[i]->time};
  }
}

}  // namespace bihrt
