#include "strata/image/tone_map.h"

#include <algorithm>
#include <cmath>

namespace strata {

float toDisplay(float linear, const DisplayTransform& display) {
  const double x = double(linear) * std::exp2(display.exposure);
  double y = x;
  if (display.curve == ToneCurve::Aces) y = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
  return float(std::clamp(y, 0.0, 1.0));
}

}  // namespace strata
