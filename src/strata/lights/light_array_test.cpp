// Light selection without a shading point (lights/light_array.h, lights/uniform_light_sampler.h)
// and the registry of light samplers (lights/light_samplers.h): the power array's slots are exact
// (pmf = slots / M to the bit, every 64-bit boundary draws its slot), picks follow pmf (χ², over a
// few lights and over 10⁵ spread over six decades), and the frequency test rejects a pmf 3 % off.
#include "strata/lights/light_array.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "strata/core/random.h"
#include "strata/lights/light_samplers.h"
#include "strata/lights/uniform_light_sampler.h"
#include "strata/settings/settings.h"
#include "tests/support/analytic_lights.h"

namespace strata {
namespace {

using test::Chi2Budget;
using test::frequencyChi2PValue;

constexpr double kAlpha = 0.01;
// Every χ² case of this file that must pass, one false alarm in 100 runs over all of them.
const Chi2Budget kChi2(kAlpha, {"light array power picks", "light array uniform picks",
                                "1e5 lights, uniform picks", "1e5 lights, power picks"});

// A light as a light sampler sees it: only its power and its index matter.
class PowerOnlyLight : public Light {
 public:
  PowerOnlyLight(const Color& power, uint32_t index) : Light(Type::Area, index), power_(power) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext&, Point2) const override {
    return std::nullopt;
  }
  float pdfLi(const LightSampleContext&, const Vec3&, const Vec3&) const override { return 0; }
  Color power() const override { return power_; }

 private:
  Color power_;
};

// Grey lights of the given powers (luminance = power), indexed 0, 1, … as a render scene's.
class LightSet {
 public:
  explicit LightSet(const std::vector<float>& powers) {
    lights_.reserve(powers.size());
    for (size_t i = 0; i < powers.size(); ++i) lights_.emplace_back(Color(powers[i]), uint32_t(i));
    for (const PowerOnlyLight& l : lights_) list_.push_back(&l);
  }
  LightSet(const LightSet&) = delete;
  LightSet& operator=(const LightSet&) = delete;

  LightList list() const { return list_; }
  uint32_t size() const { return uint32_t(lights_.size()); }
  const Light& operator[](uint32_t i) const { return lights_[i]; }

 private:
  std::vector<PowerOnlyLight> lights_;
  std::vector<const Light*> list_;
};

// Neither `uniform` nor `power` looks at the shading point.
const LightSampleContext kAnywhere{Vec3(0.0f), Vec3(0, 0, 1)};

// The light sample() draws from the 64-bit u, or UINT32_MAX if it draws none.
uint32_t pick(const LightSampler& ls, uint64_t u) {
  const std::optional<SampledLight> s = ls.sample(kAnywhere, u);
  return s ? s->light->index() : UINT32_MAX;
}

// The smallest u that sampleUniformIndex(u, m) maps to slot k: ⌈k · 2⁶⁴ / m⌉.
uint64_t firstBitsOfSlot(uint64_t k, uint64_t m) {
  return uint64_t(((static_cast<unsigned __int128>(k) << 64) + (m - 1)) / m);
}

// The slot table as sample() exposes it: the light drawn at each slot's first u. The u just
// below it must still draw the previous slot's light: the pick is exact at every boundary.
std::vector<uint32_t> slotTable(const LightSampler& ls, uint32_t slots) {
  std::vector<uint32_t> t(slots);
  for (uint32_t k = 0; k < slots; ++k) {
    const uint64_t first = firstBitsOfSlot(k, slots);
    t[k] = pick(ls, first);
    if (k > 0 && pick(ls, first - 1) != t[k - 1]) {
      ADD_FAILURE() << "slot " << k - 1 << " does not end at u = " << first - 1;
      break;
    }
  }
  return t;
}

// How many slots of the table each of the n lights owns; each must own one contiguous run.
std::vector<uint32_t> slotsPerLight(const std::vector<uint32_t>& table, uint32_t n) {
  std::vector<uint32_t> slots(n, 0);
  for (size_t k = 0; k < table.size(); ++k) {
    EXPECT_LT(table[k], n);
    if (table[k] >= n) break;
    if (k > 0) {
      EXPECT_GE(table[k], table[k - 1]) << "each light owns one contiguous run";
    }
    ++slots[table[k]];
  }
  return slots;
}

std::vector<double> pmfsOf(const LightSampler& ls, const LightSet& lights) {
  std::vector<double> pmf(lights.size());
  for (uint32_t i = 0; i < lights.size(); ++i) pmf[i] = ls.pmf(kAnywhere, lights[i]);
  return pmf;
}

// How often each of n lights is drawn by `draws` picks from full 64-bit u (RandomStream(seed,
// stream, k), as the renderer's light-pick dimension), checking that every pick reports pmf()'s
// probability.
std::vector<double> countPicks(const LightSampler& ls, uint32_t n, int draws, uint64_t seed,
                               uint64_t stream) {
  std::vector<double> count(n, 0);
  for (int k = 0; k < draws; ++k) {
    RandomStream rs(seed, stream, k);
    const std::optional<SampledLight> s = ls.sample(kAnywhere, rs.getBits());
    if (!s || s->light->index() >= n) {
      ADD_FAILURE() << "no pick, or one out of range";
      return count;
    }
    if (s->pmf != ls.pmf(kAnywhere, *s->light)) {
      ADD_FAILURE() << "sample() reports pmf " << s->pmf << " for light " << s->light->index()
                    << ", pmf() " << ls.pmf(kAnywhere, *s->light);
      return count;
    }
    count[s->light->index()] += 1;
  }
  return count;
}

// χ² of 1e6 picks against pmf().
double pickChi2PValue(const LightSampler& ls, const LightSet& lights, const char* name) {
  return frequencyChi2PValue(countPicks(ls, lights.size(), 1'000'000, 41, 0), pmfsOf(ls, lights),
                             name);
}

TEST(LightSampler, PowerArrayHasExactSlotsAndMatchingFrequencies) {
  // Importances: one light of 10, 99 of 1, one of 1e-9 and one black light (both get 1 slot).
  std::vector<float> powers = {10.0f};
  powers.insert(powers.end(), 99, 1.0f);
  powers.push_back(1e-9f);
  powers.push_back(0.0f);
  const LightSet lights(powers);
  const uint32_t n = lights.size();
  const uint32_t m = LightArray::kSlotsPerLight * n;
  const LightArray ls(lights.list());
  ASSERT_TRUE(ls.sample(kAnywhere, 0).has_value());

  const std::vector<uint32_t> table = slotTable(ls, m);
  const std::vector<uint32_t> slots = slotsPerLight(table, n);
  double pmfSum = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const float pmf = ls.pmf(kAnywhere, lights[i]);
    EXPECT_GE(slots[i], 1u);
    EXPECT_EQ(ls.slotCount(i), slots[i]) << i;
    EXPECT_EQ(pmf, float(slots[i]) / float(m)) << i;
    EXPECT_GE(pmf, 1.0f / float(m)) << i;
    pmfSum += pmf;
  }
  EXPECT_NEAR(pmfSum, 1.0, 1e-6);
  EXPECT_EQ(std::accumulate(slots.begin(), slots.end(), 0u), m);
  EXPECT_EQ(slots[n - 2], 1u);
  EXPECT_EQ(slots[n - 1], 1u);

  // Largest remainder: the lights with importance share the M − 2 slots left by the two 1-slot
  // lights, each within one slot of its quota; the bright one gets ~10× a dim one's.
  const double quotaBig = (m - 2) * 10.0 / 109.0, quotaDim = (m - 2) * 1.0 / 109.0;
  EXPECT_LT(std::fabs(slots[0] - quotaBig), 1.0);
  for (uint32_t i = 1; i < 100; ++i) EXPECT_LT(std::fabs(slots[i] - quotaDim), 1.0) << i;
  const double ratio = double(slots[0]) / slots[1];
  EXPECT_GE(ratio, (quotaBig - 1) / (quotaDim + 1));
  EXPECT_LE(ratio, (quotaBig + 1) / (quotaDim - 1));
  std::printf("[light array] M = %u, bright light %u slots, dim lights %u/%u slots\n", m, slots[0],
              slots[1], slots[99]);

  const char* name = "light array power picks";
  EXPECT_GE(pickChi2PValue(ls, lights, name), kChi2.caseAlpha(name));
  EXPECT_EQ(ls.pmf(kAnywhere, PowerOnlyLight(Color(1.0f), n)), 0.0f) << "not one of its lights";
}

TEST(LightSampler, TenTimesTheImportanceGetsAboutTenTimesTheSlots) {
  const LightSet lights({10.0f, 1.0f});
  const LightArray ls(lights.list());
  const float m = float(2 * LightArray::kSlotsPerLight);
  // Quotas 29.09 and 2.91 of 32 slots: 29 and 3.
  EXPECT_EQ(ls.pmf(kAnywhere, lights[0]) * m, 29.0f);
  EXPECT_EQ(ls.pmf(kAnywhere, lights[1]) * m, 3.0f);
}

TEST(LightSampler, UniformIsOneOverN) {
  std::vector<float> powers;
  for (int i = 0; i < 7; ++i) powers.push_back(float((i + 1) * i));
  const LightSet lights(powers);
  const UniformLightSampler ls(lights.list());
  for (uint32_t i = 0; i < 7; ++i) EXPECT_EQ(ls.pmf(kAnywhere, lights[i]), 1.0f / 7.0f);
  const char* name = "light array uniform picks";
  EXPECT_GE(pickChi2PValue(ls, lights, name), kChi2.caseAlpha(name));
  EXPECT_EQ(pick(ls, 0), 0u);
  EXPECT_EQ(pick(ls, UINT64_MAX), 6u);
}

TEST(LightSampler, AllImportancesZeroFallsBackToUniform) {
  const LightSet lights(std::vector<float>(5, 0.0f));
  const LightArray ls(lights.list());
  for (uint32_t i = 0; i < 5; ++i) EXPECT_EQ(ls.pmf(kAnywhere, lights[i]), 1.0f / 5.0f);
  const std::vector<uint32_t> table = slotTable(ls, 80);
  for (uint32_t k = 0; k < 80; ++k) EXPECT_EQ(table[k], k / 16);
}

TEST(LightSampler, EmptyLightList) {
  for (const LightSamplerInfo& info : lightSamplerInfos()) {
    const std::unique_ptr<LightSampler> ls = info.make({});
    EXPECT_FALSE(ls->sample(kAnywhere, 0).has_value()) << info.name;
    EXPECT_FALSE(ls->sample(kAnywhere, UINT64_MAX).has_value()) << info.name;
    EXPECT_EQ(ls->pmf(kAnywhere, PowerOnlyLight(Color(1.0f), 0)), 0.0f) << info.name;
  }
}

TEST(LightSampler, RegistryMakesEachKindByName) {
  const LightSet lights({1.0f, 2.0f});
  ASSERT_NE(findLightSampler("power"), nullptr);
  ASSERT_NE(findLightSampler("uniform"), nullptr);
  EXPECT_EQ(findLightSampler("no-such-sampler"), nullptr);
  const std::unique_ptr<LightSampler> power = findLightSampler("power")->make(lights.list());
  const std::unique_ptr<LightSampler> uniform = findLightSampler("uniform")->make(lights.list());
  EXPECT_NE(dynamic_cast<const LightArray*>(power.get()), nullptr);
  EXPECT_NE(dynamic_cast<const UniformLightSampler*>(uniform.get()), nullptr);
  EXPECT_EQ(lightSamplerInfos().front().name, Settings{}.lightSelect) << "the default comes first";
}

// 10⁵ lights with powers spread evenly in log over six decades, 10^(6k/N). Σ Φ ≈ N · 10⁶ /
// (6 ln 10), so every light below ~4.7e3 (61 % of them) is worth less than one of the M = 16 N
// slots and gets the minimum, one; the brightest gets ≈ 214.
constexpr uint32_t kManyLights = 100'000;
// 4e6 picks: ≈ 2.5 per one-slot light (pooled in pairs), 40 per light under `uniform`.
constexpr int kManyDraws = 4'000'000;

const LightSet& manyLights() {
  static const LightSet lights([] {
    std::vector<float> powers(kManyLights);
    for (uint32_t k = 0; k < kManyLights; ++k)
      powers[k] = float(std::pow(10.0, 6.0 * k / kManyLights));
    return powers;
  }());
  return lights;
}

TEST(LightSampler, ManyLightsOverSixDecadesArePickedAsTheirPmf) {
  const LightSet& lights = manyLights();
  const uint32_t n = lights.size();
  // Each float pmf is within 2⁻²⁴ (relative) of its exact value, and those sum to 1; summing in
  // double adds at most (n − 1) · 2⁻⁵³.
  const double sumTolerance = 0x1p-24 + (n - 1) * 0x1p-53;
  const char* names[] = {"uniform", "power"};
  for (uint64_t stream = 0; stream < 2; ++stream) {
    const std::unique_ptr<LightSampler> ls = findLightSampler(names[stream])->make(lights.list());
    const std::vector<double> pmf = pmfsOf(*ls, lights);
    EXPECT_NEAR(std::accumulate(pmf.begin(), pmf.end(), 0.0), 1.0, sumTolerance) << names[stream];
    const std::string label = std::string("1e5 lights, ") + names[stream] + " picks";
    EXPECT_GE(frequencyChi2PValue(countPicks(*ls, n, kManyDraws, 42, stream), pmf, label.c_str()),
              kChi2.caseAlpha(label))
        << names[stream];
  }
}

TEST(LightSampler, ManyLightsPowerPmfIsSlotsOverM) {
  const LightSet& lights = manyLights();
  const uint32_t n = lights.size();
  const uint32_t m = LightArray::kSlotsPerLight * n;
  const LightArray ls(lights.list());
  uint64_t total = 0;
  uint32_t oneSlot = 0, mismatches = 0;
  for (uint32_t i = 0; i < n; ++i) {
    total += ls.slotCount(i);
    oneSlot += ls.slotCount(i) == 1;
    EXPECT_GE(ls.slotCount(i), 1u) << i;
    mismatches += ls.pmf(kAnywhere, lights[i]) != float(ls.slotCount(i)) / float(m);
  }
  EXPECT_EQ(total, m);
  EXPECT_EQ(mismatches, 0u) << "pmf ≠ slotCount / M";
  // The dimmest light, 10⁻⁶ of the brightest, owns exactly one slot: probability 1/M, exactly.
  ASSERT_EQ(ls.slotCount(0), 1u);
  EXPECT_EQ(ls.pmf(kAnywhere, lights[0]), 1.0f / float(m));
  std::printf("[light array] 1e5 lights: M = %u, %u with one slot, the brightest %u slots\n", m,
              oneSlot, ls.slotCount(n - 1));
}

// The pick is exact: with u at the exact slot boundaries, ⌈k · 2⁶⁴ / M⌉, every slot is drawn by
// its own first u (and its last, the next boundary − 1), so the slot table read off the
// boundaries holds each light exactly slotCount times; u = 2⁶⁴ − 1 draws the last slot.
TEST(LightSampler, BoundaryBitsDrawExactlyTheirSlots) {
  const LightSet& lights = manyLights();
  const uint32_t n = lights.size();
  const uint32_t m = LightArray::kSlotsPerLight * n;
  const LightArray ls(lights.list());
  const std::vector<uint32_t> table = slotTable(ls, m);
  const std::vector<uint32_t> slots = slotsPerLight(table, n);
  uint32_t mismatches = 0;
  for (uint32_t i = 0; i < n; ++i) mismatches += slots[i] != ls.slotCount(i);
  EXPECT_EQ(mismatches, 0u) << "slots drawn by boundary u ≠ slotCount";
  EXPECT_EQ(pick(ls, 0), 0u);
  EXPECT_EQ(pick(ls, UINT64_MAX), table[m - 1]);
  EXPECT_EQ(pick(ls, UINT64_MAX), n - 1);

  // Uniform selection is the same map with one slot per light.
  const UniformLightSampler uniform(lights.list());
  const std::vector<uint32_t> uniformTable = slotTable(uniform, n);
  mismatches = 0;
  for (uint32_t i = 0; i < n; ++i) mismatches += uniformTable[i] != i;
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(pick(uniform, UINT64_MAX), n - 1);
}

// The frequency test must be able to fail: the power picks of ManyLightsOverSixDecades… against
// their pmf off by ±3 % on alternate lights (renormalised). The wrong pmf raises the statistic by
// λ ≈ draws · δ² ≈ 3600 (a little less where pooling pairs a +δ with a −δ light) over ~6·10⁴
// degrees of freedom, σ ≈ 350: the critical value at the per-case α lies ≈ 3.3 σ ≈ 1150 above the
// mean, more than 6 σ short of where the wrong pmf puts it. An error on one light alone is far
// below the test's resolution — 1 % of the brightest light's ≈ 535 expected picks is 5, against
// a standard deviation of 23 — which is what the exact checks above are for.
TEST(LightSampler, FrequencyTestRejectsAPmfOffByThreePercent) {
  const LightSet& lights = manyLights();
  const LightArray ls(lights.list());
  std::vector<double> pmf = pmfsOf(ls, lights);
  constexpr double kDelta = 0.03;
  double sum = 0;
  for (uint32_t i = 0; i < pmf.size(); ++i) {
    pmf[i] *= i % 2 ? 1 + kDelta : 1 - kDelta;
    sum += pmf[i];
  }
  for (double& p : pmf) p /= sum;
  const double p = frequencyChi2PValue(countPicks(ls, lights.size(), kManyDraws, 42, 1), pmf,
                                       "wrong pmf (±3 %), must fail");
  EXPECT_LT(p, kChi2.perCase());
}

}  // namespace
}  // namespace strata
