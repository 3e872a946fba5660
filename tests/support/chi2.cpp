#include "tests/support/chi2.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "tests/support/stats.h"

namespace strata::test {

std::string Chi2Result::describe() const {
  return fmt::format("chi2 = {:.2f}, dof = {}, p = {:.4g}, integral of pdf = {:.6f}{}", statistic,
                     degreesOfFreedom, pValue, pdfIntegral, failure.empty() ? "" : ", " + failure);
}

Chi2Result chi2TestDirections(const std::function<std::optional<Vec3>(Point2)>& sample,
                              const std::function<double(const Vec3&)>& pdf, const Chi2Options& o) {
  const int bins = o.cosThetaBins * o.phiBins;
  auto binOf = [&](const Vec3& w) {
    const double z = std::clamp<double>(w.z, -1.0, 1.0);
    int i = std::min(o.cosThetaBins - 1, int((z + 1.0) * 0.5 * o.cosThetaBins));
    double phi = std::atan2(double(w.y), double(w.x));
    if (phi < 0) phi += 2 * M_PI;
    int j = std::min(o.phiBins - 1, int(phi / (2 * M_PI) * o.phiBins));
    return i * o.phiBins + j;
  };

  Chi2Result result;
  // Observed counts; the last slot counts failed samples.
  std::vector<double> observed(bins + 1, 0.0);
  for (int k = 0; k < o.sampleCount; ++k) {
    RandomStream sampler(o.seed, 0, uint64_t(k));
    const std::optional<Vec3> w = sample(sampler.get2D());
    if (!w) {
      observed[bins] += 1;
      continue;
    }
    if (!(std::fabs(length(*w) - 1.0f) < 1e-3f)) {
      result.failure = fmt::format("sample {} is not a unit vector", k);
      return result;
    }
    observed[binOf(*w)] += 1;
  }

  // Expected counts: the pdf integrated over each bin (dω = d(cos θ) dφ), midpoint rule.
  std::vector<double> expected(bins + 1, 0.0);
  const double dz = 2.0 / (o.cosThetaBins * o.integrationResolution);
  const double dphi = 2 * M_PI / (o.phiBins * o.integrationResolution);
  for (int i = 0; i < o.cosThetaBins * o.integrationResolution; ++i) {
    const double z = -1.0 + (i + 0.5) * dz;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    for (int j = 0; j < o.phiBins * o.integrationResolution; ++j) {
      const double phi = (j + 0.5) * dphi;
      const Vec3 w(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
      expected[(i / o.integrationResolution) * o.phiBins + j / o.integrationResolution] +=
          pdf(w) * dz * dphi;
    }
  }
  result.pdfIntegral = std::accumulate(expected.begin(), expected.end() - 1, 0.0);
  expected[bins] = std::max(0.0, 1.0 - result.pdfIntegral);
  for (double& e : expected) e *= o.sampleCount;

  for (int b = 0; b < bins; ++b)
    if (expected[b] == 0 && observed[b] > 0) {
      result.failure = fmt::format("{} samples in bin {} where the pdf is zero", observed[b], b);
      return result;
    }

  // Pool the bins with the smallest expectations until every cell expects at least 5.
  std::vector<int> order(bins + 1);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return expected[a] < expected[b]; });
  double pooledExpected = 0, pooledObserved = 0;
  int cells = 0;
  auto addCell = [&] {
    const double d = pooledObserved - pooledExpected;
    result.statistic += d * d / pooledExpected;
    ++cells;
    pooledExpected = pooledObserved = 0;
  };
  for (int b : order) {
    if (expected[b] == 0) continue;
    pooledExpected += expected[b];
    pooledObserved += observed[b];
    if (pooledExpected >= 5) addCell();
  }
  if (pooledExpected > 0) addCell();
  result.degreesOfFreedom = std::max(1, cells - 1);
  result.pValue = gammaQ(0.5 * result.degreesOfFreedom, 0.5 * result.statistic);
  return result;
}

}  // namespace strata::test
