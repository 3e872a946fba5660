// pbrt-v4's spectra as strata's linear sRGB (strata renders RGB; each conversion is an
// approximation and the importer warns once where one is made):
// - a sampled spectrum (λ, value pairs, piecewise linear) is integrated against the CIE 1931
//   colour matching functions in the analytic fit of Wyman, Sloan & Shirley 2013 ("Simple
//   Analytic Approximations to the CIE XYZ Color Matching Functions", the multi-lobe fit) and
//   taken to linear sRGB (IEC 61966-2-1's matrix). A reflectance is divided channel by channel by
//   the RGB of the constant spectrum 1, so a flat spectrum stays grey; an emission spectrum is
//   normalised to luminance Y = 1, as pbrt-v4 normalises every light's spectrum photometrically
//   (its `scale` then sets the luminance).
// - `blackbody` T: Planck's law at T kelvin, an emission spectrum as above.
// - named spectra: the metals' η and k (metal-Ag, -Al, -Au, -Cu, -CuZn) as RGB triples (the
//   values at about 650, 550 and 450 nm of the tabulated data pbrt-v4 ships), the glasses' η at
//   the d line (glass-BK7 …: Schott's n_d), stdillum-D65 as white (sRGB's white point),
//   stdillum-A as the 2856 K blackbody.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "strata/core/vec.h"

namespace strata {

// `pairs`: λ₀ v₀ λ₁ v₁ … in nm, λ increasing (the caller checks the shape).
Color reflectanceSpectrumToRgb(const std::vector<double>& pairs);
Color emissionSpectrumToRgb(const std::vector<double>& pairs);
Color blackbodyToRgb(double kelvin);  // luminance 1
// The value of the piecewise linear spectrum at λ (held constant beyond its ends).
double spectrumAt(const std::vector<double>& pairs, double lambda);

struct NamedSpectrum {
  enum class Kind { ConductorEta, ConductorK, DielectricEta, Illuminant };
  Kind kind;
  Color rgb;  // η or k per channel; a dielectric's η in every channel; an illuminant's colour
};
std::optional<NamedSpectrum> namedSpectrum(std::string_view name);

}  // namespace strata
