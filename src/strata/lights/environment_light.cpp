#include "strata/lights/environment_light.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include "strata/core/error.h"
#include "strata/sampling/warps.h"

namespace strata {

namespace {

constexpr double kTwoPiSquared = 2 * M_PI * M_PI;

// cos θ at the top edge of row y of h rows (v = y / h).
double cosThetaAtRow(int y, int h) { return std::cos(M_PI * y / h); }

// Importance weights: luminance · sin θ at each row's centre.
std::vector<float> importanceWeights(const Texture& map) {
  const int w = map.width(), h = map.height();
  std::vector<float> weights(size_t(w) * h);
  for (int y = 0; y < h; ++y) {
    const float sinTheta = float(std::sin(M_PI * (y + 0.5) / h));
    for (int x = 0; x < w; ++x)
      weights[size_t(y) * w + x] = luminance(map.texel(x, y).rgb) * sinTheta;
  }
  return weights;
}

// The map's radiance averaged over the sphere: texel (x, y) subtends (2π / w) · (cos θ_top −
// cos θ_bottom), exactly.
Color meanOverSphere(const Texture& map) {
  const int w = map.width(), h = map.height();
  double sum[3] = {0, 0, 0};
  for (int y = 0; y < h; ++y) {
    const double solidAngle = 2 * M_PI / w * (cosThetaAtRow(y, h) - cosThetaAtRow(y + 1, h));
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) sum[c] += map.texel(x, y).rgb[c] * solidAngle;
  }
  return {float(sum[0] / (4 * M_PI)), float(sum[1] / (4 * M_PI)), float(sum[2] / (4 * M_PI))};
}

bool anyLight(const Texture& map) {
  for (int y = 0; y < map.height(); ++y)
    for (int x = 0; x < map.width(); ++x)
      if (!isBlack(map.texel(x, y).rgb)) return true;
  return false;
}

}  // namespace

// Either a constant sky {"radiance"} or a map {"file", "scale"?, "rotation_degrees"?}.
EnvironmentDesc EnvironmentDesc::read(const ParameterReader& r) {
  EnvironmentDesc environment;
  if (r.has("radiance") && r.has("file"))
    r.fail("", "give either \"radiance\" (a constant sky) or \"file\" (a map), not both");
  if (r.has("radiance")) {
    for (const char* mapField : {"scale", "rotation_degrees"})
      if (r.has(mapField)) r.fail(mapField, "applies to a map (\"file\"), not a constant sky");
    environment.radiance = r.color("radiance", 0, float(kMaxSceneValue));
    return environment;
  }
  if (!r.has("file"))
    r.fail("",
           "needs \"radiance\" [r, g, b] (a constant sky) or \"file\" (an equirectangular map)");
  TextureImage image;
  {
    const NamedFile file = r.file("file", "the map");
    try {
      image = decodeTexture(
          {reinterpret_cast<const unsigned char*>(file.bytes.data()), file.bytes.size()}, file.path,
          /*srgb=*/true);
    } catch (const InputError& e) {
      r.fail("file", std::string("cannot read the map: ") + e.what());
    }
    float brightest = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        const Color& c = image.texels[size_t(y) * image.width + x].rgb;
        if (!(isFinite(c) && minComponent(c) >= 0 && maxComponent(c) <= kMaxSceneValue))
          r.fail("file", file.path + ": texel (" + std::to_string(x) + ", " + std::to_string(y) +
                             ") is (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ", " +
                             std::to_string(c.z) +
                             "): a radiance must be finite, >= 0 and at most 1e30");
        brightest = std::max(brightest, maxComponent(c));
      }
    if (r.has("scale")) {
      environment.scale = r.number("scale", 0, kMaxSceneValue);
      if (double(brightest) * environment.scale > kMaxSceneValue)
        r.fail("scale", "times the map's brightest texel exceeds the radiance limit 1e30");
    }
  }
  // u repeats around the sphere; v stops at the poles.
  environment.map = std::make_shared<const Texture>(std::move(image), TextureWrap::Repeat,
                                                    TextureWrap::ClampToEdge);
  // Any angle a float holds; kept as its remainder of a full turn.
  if (r.has("rotation_degrees"))
    environment.rotationDegrees =
        float(std::fmod(double(r.number("rotation_degrees", -FLT_MAX, FLT_MAX)), 360.0));
  return environment;
}

std::unique_ptr<Light> EnvironmentDesc::make(const LightContext& context) const {
  if (!emitsLight(*this)) return nullptr;
  return std::make_unique<EnvironmentLight>(*this, context.sceneRadius,
                                            context.settings.envSampling, context.index);
}

bool emitsLight(const EnvironmentDesc& sky) {
  if (!sky.map) return !isBlack(sky.radiance);
  return sky.scale > 0 && anyLight(*sky.map);
}

EnvironmentLight::EnvironmentLight(const EnvironmentDesc& sky, float sceneRadius,
                                   EnvironmentSampling sampling, uint32_t index)
    : Light(Type::Infinite, index),
      constant_(sky.radiance),
      map_(sky.map),
      scale_(sky.scale),
      cosRotation_(float(std::cos(sky.rotationDegrees * M_PI / 180))),
      sinRotation_(float(std::sin(sky.rotationDegrees * M_PI / 180))),
      sampling_(sampling),
      meanRadiance_(map_ ? meanOverSphere(*map_) * scale_ : constant_),
      sceneRadius_(sceneRadius) {
  if (map_ && sampling_ == EnvironmentSampling::Importance)
    distribution_.emplace(importanceWeights(*map_), map_->width(), map_->height());
}

Point2 EnvironmentLight::mapCoordinates(const Vec3& w) const {
  // Undo the rotation: the map's own direction is R_y(−α) w.
  const double x = double(w.x) * cosRotation_ - double(w.z) * sinRotation_;
  const double z = double(w.x) * sinRotation_ + double(w.z) * cosRotation_;
  const double phi = std::atan2(z, x), theta = std::atan2(std::hypot(x, z), double(w.y));
  return {float(0.5 + phi / (2 * M_PI)), float(theta / M_PI)};
}

Vec3 EnvironmentLight::direction(Point2 uv) const {
  const double phi = 2 * M_PI * (double(uv.x) - 0.5), theta = M_PI * double(uv.y);
  const double x = std::sin(theta) * std::cos(phi), z = std::sin(theta) * std::sin(phi);
  return {float(x * cosRotation_ + z * sinRotation_), float(std::cos(theta)),
          float(z * cosRotation_ - x * sinRotation_)};
}

Color EnvironmentLight::radiance(const Vec3& w) const {
  if (!map_) return constant_;
  const Point2 uv = mapCoordinates(w);
  return map_->texel(cellIndex(uv.x, map_->width()), cellIndex(uv.y, map_->height())).rgb * scale_;
}

std::optional<LightLiSample> EnvironmentLight::sampleLi(const LightSampleContext& ctx,
                                                        Point2 u) const {
  Vec3 wi;
  if (sampling_ == EnvironmentSampling::Uniform)
    wi = sampleUniformSphere(u);
  else if (distribution_)
    wi = direction(distribution_->sample(u).uv);
  else
    wi = Frame(ctx.n).toWorld(sampleCosineHemisphere(u));
  // The density from pdfLi itself, so that the two agree to the bit (also at the horizon, the
  // poles and a texel's edge).
  const float pdf = pdfLi(ctx, wi, {});
  if (!(pdf > 0 && std::isfinite(pdf))) return std::nullopt;
  return LightLiSample{radiance(wi), wi, pdf, {}, true};
}

float EnvironmentLight::pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3&) const {
  if (sampling_ == EnvironmentSampling::Uniform) return pdfUniformSphere(wi);
  if (!distribution_) {
    const float cosTheta = dot(ctx.n, wi);
    return cosTheta > 0 ? cosTheta * kInvPi : 0.0f;
  }
  const double sinTheta = std::hypot(double(wi.x), double(wi.z)) / length(wi);
  if (!(sinTheta > 0)) return 0;
  return float(distribution_->pdf(mapCoordinates(wi)) / (kTwoPiSquared * sinTheta));
}

Color EnvironmentLight::power() const {
  // In double, capped at the largest float: R may be up to kMaxCoordinate, and an infinite power
  // would count as no importance at all in the light array.
  const double area = 4 * M_PI * M_PI * double(sceneRadius_) * double(sceneRadius_);
  auto channel = [&](float le) { return float(std::min<double>(FLT_MAX, le * area)); };
  return {channel(meanRadiance_.x), channel(meanRadiance_.y), channel(meanRadiance_.z)};
}

}  // namespace strata
