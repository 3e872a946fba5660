#include "strata/image/compare.h"

#include <algorithm>
#include <cmath>

#include "strata/core/error.h"

namespace strata {

namespace {
void checkSameSize(const Image& test, const Image& reference, const std::string& testName) {
  if (test.width != reference.width || test.height != reference.height)
    throw InputError(testName, "",
                     "image is " + std::to_string(test.width) + "x" + std::to_string(test.height) +
                         ", the reference " + std::to_string(reference.width) + "x" +
                         std::to_string(reference.height));
}

double pixelRelMse(const Image& t, const Image& r, size_t pixel) {
  double sum = 0;
  for (int c = 0; c < 3; ++c) {
    const double d = double(t.rgb[3 * pixel + c]) - r.rgb[3 * pixel + c];
    sum += d * d / (double(r.rgb[3 * pixel + c]) * r.rgb[3 * pixel + c] + kRelMseEpsilon);
  }
  return sum / 3;
}
}  // namespace

DebiasedError debiasedError(const Image& test, const Image& reference,
                            const std::vector<uint8_t>* mask) {
  checkSameSize(test, reference, "test");
  DebiasedError out;
  size_t count = 0;
  for (size_t p = 0; p < size_t(test.width) * test.height; ++p) {
    if (mask && !(*mask)[p]) continue;
    ++count;
    for (size_t i = 3 * p; i < 3 * p + 3; ++i) {
      const double r = reference.rgb[i], d = double(test.rgb[i]) - r;
      const double e = d * d - (reference.variance.empty() ? 0.0 : double(reference.variance[i]));
      out.mse += e;
      out.relMse += e / (r * r + kRelMseEpsilon);
    }
  }
  if (count > 0) {
    out.mse /= 3.0 * double(count);
    out.relMse /= 3.0 * double(count);
  }
  return out;
}

ImageComparison compareImages(const Image& test, const Image& reference,
                              const std::string& testName) {
  checkSameSize(test, reference, testName);
  ImageComparison out;
  const size_t pixels = size_t(test.width) * test.height;
  // The reference's variance is added when it has a variance layer; a reference without one
  // (another renderer's image) is taken as exact, which makes |z| larger: the conservative
  // direction.
  out.hasZ = !test.variance.empty();
  const bool referenceVariance = !reference.variance.empty();
  std::array<double, 3> varianceOfBias{};
  for (size_t p = 0; p < pixels; ++p) {
    out.relMse += pixelRelMse(test, reference, p);
    for (int c = 0; c < 3; ++c) {
      const double d = double(test.rgb[3 * p + c]) - reference.rgb[3 * p + c];
      out.mse += d * d;
      out.bias[c] += d;
      if (out.hasZ)
        varianceOfBias[c] += double(test.variance[3 * p + c]) +
                             (referenceVariance ? reference.variance[3 * p + c] : 0.0);
    }
  }
  out.mse /= 3.0 * pixels;
  out.relMse /= pixels;
  for (int c = 0; c < 3; ++c) {
    out.bias[c] /= pixels;
    // Var(mean of differences) = Σ (Var t + Var r) / N²: pixels and images are independent.
    const double sigma = std::sqrt(varianceOfBias[c]) / pixels;
    out.z[c] = out.hasZ && sigma > 0 ? out.bias[c] / sigma : 0.0;
  }
  return out;
}

bool varianceIsErrorBar(const Image& image) {
  const auto sampler = image.metadata.find("sampler");
  const auto replicates = image.metadata.find("replicates");
  const bool independent = sampler != image.metadata.end() &&
                           std::holds_alternative<std::string>(sampler->second) &&
                           std::get<std::string>(sampler->second) == "independent";
  const bool replicated = replicates != image.metadata.end() &&
                          std::holds_alternative<int>(replicates->second) &&
                          std::get<int>(replicates->second) > 1;
  return independent || replicated;
}

bool varianceMisleads(const Image& image) {
  return !image.variance.empty() && !varianceIsErrorBar(image);
}

ImageComparison compareWithHonestZ(Image test, Image reference, const std::string& testName) {
  if (varianceMisleads(test) || varianceMisleads(reference)) {
    test.variance.clear();
    reference.variance.clear();
  }
  return compareImages(test, reference, testName);
}

std::array<float, 3> relMseColour(double relMse) {
  constexpr std::array<std::array<float, 3>, 6> kStops = {{{0, 0, 0},
                                                           {0.1f, 0.1f, 0.6f},
                                                           {0.7f, 0.1f, 0.6f},
                                                           {1.0f, 0.5f, 0.1f},
                                                           {1.0f, 0.9f, 0.2f},
                                                           {1, 1, 1}}};
  // log10 from −4 to 1 onto the colour stops.
  const double s =
      std::clamp((std::log10(std::max(relMse, 1e-12)) + 4.0) / 5.0, 0.0, 1.0) * (kStops.size() - 1);
  const size_t i = std::min<size_t>(size_t(s), kStops.size() - 2);
  const float f = float(s - i);
  std::array<float, 3> out;
  for (int c = 0; c < 3; ++c) {
    // The PNG writer applies the sRGB curve; undo it roughly so the stops look as designed.
    const float v = kStops[i][c] * (1 - f) + kStops[i + 1][c] * f;
    out[c] = std::pow(v, 2.2f);
  }
  return out;
}

Image relMseHeatmap(const Image& test, const Image& reference) {
  checkSameSize(test, reference, "test");
  Image out;
  out.width = test.width;
  out.height = test.height;
  out.rgb.resize(test.rgb.size());
  for (size_t p = 0; p < size_t(test.width) * test.height; ++p) {
    const std::array<float, 3> colour = relMseColour(pixelRelMse(test, reference, p));
    for (int c = 0; c < 3; ++c) out.rgb[3 * p + c] = colour[c];
  }
  return out;
}

}  // namespace strata
