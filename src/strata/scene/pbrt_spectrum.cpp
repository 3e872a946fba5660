#include "strata/scene/pbrt_spectrum.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "strata/core/vec3d.h"

namespace strata {

namespace {

// Wyman, Sloan & Shirley 2013, eq. (2): a piecewise Gaussian lobe.
double lobe(double lambda, double mu, double sigmaBelow, double sigmaAbove) {
  const double t = (lambda - mu) / (lambda < mu ? sigmaBelow : sigmaAbove);
  return std::exp(-0.5 * t * t);
}

Vec3d cieXyz(double l) {
  return {1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) -
              0.065 * lobe(l, 501.1, 20.4, 26.2),
          0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1),
          1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8)};
}

// ∫ s(λ) (x̄, ȳ, z̄) dλ over 360–830 nm in 1 nm steps.
Vec3d integrate(const std::function<double(double)>& s) {
  Vec3d xyz{0, 0, 0};
  for (double l = 360; l <= 830; l += 1) xyz = xyz + s(l) * cieXyz(l);
  return xyz;
}

Vec3d xyzToLinearSrgb(const Vec3d& c) {
  return {3.2406 * c.x - 1.5372 * c.y - 0.4986 * c.z, -0.9689 * c.x + 1.8758 * c.y + 0.0415 * c.z,
          0.0557 * c.x - 0.2040 * c.y + 1.0570 * c.z};
}

Color nonNegative(const Vec3d& c) {
  return {float(std::max(0.0, c.x)), float(std::max(0.0, c.y)), float(std::max(0.0, c.z))};
}

Color emission(const std::function<double(double)>& s) {
  const Vec3d xyz = integrate(s);
  if (!(xyz.y > 0)) return Color(0.0f);
  return nonNegative(xyzToLinearSrgb((1 / xyz.y) * xyz));
}

}  // namespace

double spectrumAt(const std::vector<double>& pairs, double lambda) {
  const size_t n = pairs.size() / 2;
  if (n == 0) return 0;
  if (lambda <= pairs[0]) return pairs[1];
  for (size_t i = 1; i < n; ++i)
    if (lambda <= pairs[2 * i]) {
      const double l0 = pairs[2 * i - 2], l1 = pairs[2 * i];
      const double t = l1 > l0 ? (lambda - l0) / (l1 - l0) : 1;
      return pairs[2 * i - 1] + t * (pairs[2 * i + 1] - pairs[2 * i - 1]);
    }
  return pairs[2 * n - 1];
}

Color reflectanceSpectrumToRgb(const std::vector<double>& pairs) {
  const Vec3d rgb = xyzToLinearSrgb(integrate([&](double l) { return spectrumAt(pairs, l); }));
  const Vec3d white = xyzToLinearSrgb(integrate([](double) { return 1.0; }));
  return nonNegative({rgb.x / white.x, rgb.y / white.y, rgb.z / white.z});
}

Color emissionSpectrumToRgb(const std::vector<double>& pairs) {
  return emission([&](double l) { return spectrumAt(pairs, l); });
}

Color blackbodyToRgb(double kelvin) {
  // Planck's law up to constant factors (the result is normalised): λ⁻⁵ / (e^(hc/λkT) − 1).
  const double c2 = 1.4387769e7;  // hc/k in nm·K
  return emission([&](double l) { return std::pow(l, -5.0) / std::expm1(c2 / (l * kelvin)); });
}

std::optional<NamedSpectrum> namedSpectrum(std::string_view name) {
  using K = NamedSpectrum::Kind;
  struct Entry {
    std::string_view name;
    K kind;
    Color rgb;
  };
  static const Entry kEntries[] = {
      {"metal-Ag-eta", K::ConductorEta, {0.155f, 0.117f, 0.138f}},
      {"metal-Ag-k", K::ConductorK, {4.828f, 3.122f, 2.147f}},
      {"metal-Al-eta", K::ConductorEta, {1.657f, 0.880f, 0.521f}},
      {"metal-Al-k", K::ConductorK, {9.224f, 6.270f, 4.837f}},
      {"metal-Au-eta", K::ConductorEta, {0.143f, 0.375f, 1.442f}},
      {"metal-Au-k", K::ConductorK, {3.983f, 2.386f, 1.603f}},
      {"metal-Cu-eta", K::ConductorEta, {0.200f, 0.924f, 1.102f}},
      {"metal-Cu-k", K::ConductorK, {3.913f, 2.453f, 2.142f}},
      {"metal-CuZn-eta", K::ConductorEta, {0.444f, 0.527f, 1.094f}},
      {"metal-CuZn-k", K::ConductorK, {3.695f, 2.765f, 1.829f}},
      {"glass-BK7", K::DielectricEta, Color(1.5168f)},
      {"glass-BAF10", K::DielectricEta, Color(1.6700f)},
      {"glass-FK51A", K::DielectricEta, Color(1.4866f)},
      {"glass-LASF9", K::DielectricEta, Color(1.8503f)},
      {"glass-F5", K::DielectricEta, Color(1.6034f)},
      {"glass-F10", K::DielectricEta, Color(1.6200f)},
      {"glass-F11", K::DielectricEta, Color(1.6210f)},
      {"stdillum-D65", K::Illuminant, Color(1.0f)},
  };
  for (const Entry& e : kEntries)
    if (e.name == name) return NamedSpectrum{e.kind, e.rgb};
  if (name == "stdillum-A") return NamedSpectrum{K::Illuminant, blackbodyToRgb(2856)};
  return std::nullopt;
}

}  // namespace strata
