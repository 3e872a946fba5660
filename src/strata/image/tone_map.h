// What a PNG shows of a linear image (the EXR and PFM stay linear, untouched): an exposure of EV
// stops scales the radiance by 2^EV, then a tone curve maps it into the display's [0, 1] before
// the sRGB encoding. `clamp` (the default) cuts at 1, as strata always did — right for scenes lit
// to about 1, white for the furnace, black for many-lights:64 without an exposure. `aces` rolls
// highlights off smoothly: Narkowicz's fit of the ACES filmic reference rendering transform,
//   f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)
// (K. Narkowicz, "ACES Filmic Tone Mapping Curve", 2015), clamped to [0, 1].
#pragma once

#include <string_view>
#include <utility>

namespace strata {

enum class ToneCurve { Clamp, Aces };
inline constexpr std::pair<std::string_view, ToneCurve> kToneCurveNames[] = {
    {"clamp", ToneCurve::Clamp}, {"aces", ToneCurve::Aces}};

struct DisplayTransform {
  double exposure = 0;  // stops: radiance × 2^exposure
  ToneCurve curve = ToneCurve::Clamp;
};

// The display value in [0, 1] (linear, before the sRGB encoding) of a linear radiance value.
float toDisplay(float linear, const DisplayTransform& display);

}  // namespace strata
