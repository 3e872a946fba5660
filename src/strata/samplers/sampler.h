// The sampler seam. A sampler yields the random numbers of one pixel sample (one camera path):
// after startPixelSample(pixel, index), dimension d is a pure function of (seed, pixel, index, d),
// so an image is bit-identical for any thread count and any single sample can be replayed.
//
// Dimensions are addressed explicitly, never consumed in call order: every quantity of a path has
// a fixed dimension (the table below), whichever branch the path takes. Stratified and
// quasi-Monte Carlo samplers need this: dimension d must mean the same thing on every path, or
// their strata would be spread over unrelated quantities.
//
// | dimensions        | quantity                                   | used by              |
// |-------------------|--------------------------------------------|----------------------|
// | 0, 1              | position on the film within the pixel (2-D)| camera               |
// | 2, 3              | position on the lens (2-D)                 | camera (thin lens)   |
// | 4                 | time within the shutter interval           | camera (motion blur) |
// | 5 + 7b + 0        | light pick (1-D, used as 64 bits)          | NEE at vertex b      |
// | 5 + 7b + 1, 2     | point on the light (2-D)                   | NEE at vertex b      |
// | 5 + 7b + 3        | BSDF lobe (1-D)                            | continuation at b    |
// | 5 + 7b + 4, 5     | BSDF direction (2-D)                       | continuation at b    |
// | 5 + 7b + 6        | Russian roulette (1-D)                     | continuation at b    |
//
// Vertex b = 0 is the first hit after the camera. Each vertex owns its 7 dimensions whether or not
// it uses them (NEE's are reserved at a specular vertex too), so the budget per bounce is fixed.
//
// A sampler type S satisfies `PixelSampler`; samplers/registry.h lists every type and chooses
// one by name at run time. The integrator is instantiated for each type and dispatched once per
// pixel, so the hot path makes no virtual call per random number.
#pragma once

#include <concepts>
#include <cstdint>
#include <optional>
#include <string>

#include "strata/core/vec.h"

namespace strata {

namespace dims {
inline constexpr uint32_t kFilm = 0;    // 2-D
inline constexpr uint32_t kLens = 2;    // 2-D
inline constexpr uint32_t kTime = 4;    // 1-D
inline constexpr uint32_t kCamera = 5;  // dimensions the camera owns

// The dimensions of path vertex b (b = 0: the first hit).
struct Bounce {
  uint32_t lightPick, lightPoint, bsdfLobe, bsdfDirection, roulette;
};
inline constexpr uint32_t kPerBounce = 7;
constexpr Bounce bounce(int vertex) {
  const uint32_t base = kCamera + kPerBounce * uint32_t(vertex);
  return {base + 0, base + 1, base + 3, base + 4, base + 6};
}
}  // namespace dims

// What a render asks of a sampler type when it makes one: samplers with strata need the spp, and
// zsobol the resolution. A sampler whose numbers depend on the spp says so (kFixedSpp): a
// checkpoint then records the spp and refuses a resume with another one (driver/checkpoint.h),
// since its samples would differ. A sampler that is biased on purpose (a teaching example of what
// goes wrong) says so (kBiased): the unbiasedness tests expect it to fail, not to pass.
struct SamplerConfig {
  uint64_t seed = 0;
  int spp = 1;
  Point2i resolution{1, 1};  // the image's pixels (zsobol orders them along a Morton curve)
};

template <class S>
concept PixelSampler = std::copyable<S> &&
    requires(S s, const S c, Point2i p, uint64_t i, uint32_t d, const SamplerConfig& config) {
  S(config);
  { S::kFixedSpp } -> std::convertible_to<bool>;
  { S::kBiased } -> std::convertible_to<bool>;
  // Why the sampler cannot render with this configuration (spp, resolution), if it cannot.
  { S::configProblem(config) } -> std::same_as<std::optional<std::string>>;
  s.startPixelSample(p, i);
  { c.get1D(d) } -> std::same_as<float>;       // in [0, 1)
  { c.get2D(d) } -> std::same_as<Point2>;      // dimensions d and d + 1, as one 2-D point
  { c.getBits(d) } -> std::same_as<uint64_t>;  // dimension d as a 64-bit fixed-point number
};

// The camera's share of a sample: film position within the pixel, lens position, time.
struct CameraSample {
  Point2 film, lens;
  float time;
};

template <PixelSampler S>
CameraSample cameraSample(const S& sampler) {
  return {sampler.get2D(dims::kFilm), sampler.get2D(dims::kLens), sampler.get1D(dims::kTime)};
}

}  // namespace strata
