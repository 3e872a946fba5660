// The samplers: what stratification and (0, 2)-sequences promise, checked exactly; the lecture's
// convergence experiment (RMS error against N over independent seeds, log-log slope) on a disk
// indicator, a Gaussian and a bilinear ramp; and determinism in (seed, pixel, index, dimension).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "strata/samplers/permutation.h"
#include "strata/samplers/registry.h"

namespace strata {
namespace {

// Dimensions of the table (samplers/sampler.h) that hold 2-D pairs and 1-D quantities, over the
// camera and the first two bounces.
std::vector<uint32_t> pairDimensions() {
  std::vector<uint32_t> d = {dims::kFilm, dims::kLens};
  for (int b = 0; b < 2; ++b)
    d.insert(d.end(), {dims::bounce(b).lightPoint, dims::bounce(b).bsdfDirection});
  return d;
}
std::vector<uint32_t> singleDimensions() {
  std::vector<uint32_t> d = {dims::kTime};
  for (int b = 0; b < 2; ++b)
    d.insert(d.end(),
             {dims::bounce(b).lightPick, dims::bounce(b).bsdfLobe, dims::bounce(b).roulette});
  return d;
}

template <class S>
std::vector<S> samplesOfPixel(const SamplerConfig& config, Point2i pixel, int count) {
  std::vector<S> out;
  S s(config);
  for (int i = 0; i < count; ++i) {
    s.startPixelSample(pixel, uint64_t(i));
    out.push_back(s);
  }
  return out;
}

TEST(Permutation, ReverseBits) {
  static_assert(reverseBits(1) == 0x80000000u && reverseBits(0x80000000u) == 1);
  static_assert(reverseBits(0x12345678u) == 0x1e6a2c48u);
  for (uint32_t x : {0u, 1u, 0xdeadbeefu, 0xffffffffu, 0x00f0f00fu}) {
    uint32_t byBit = 0;
    for (int k = 0; k < 32; ++k) byBit |= (x >> k & 1u) << (31 - k);
    EXPECT_EQ(reverseBits(x), byBit) << x;
  }
}

TEST(Permutation, IsABijectionForEverySizeAndSeed) {
  for (uint32_t n : {1u, 2u, 3u, 16u, 17u, 1000u, 4096u})
    for (uint32_t seed : {0u, 1u, 0xdeadbeefu}) {
      std::set<uint32_t> seen;
      for (uint32_t i = 0; i < n; ++i) seen.insert(permutationElement(i, n, seed));
      EXPECT_EQ(seen.size(), n) << n << " " << seed;
      EXPECT_LT(*seen.rbegin(), n);
    }
}

// Exactly one sample per stratum, in every 2-D pair (n × n cells) and every 1-D quantity (n²
// intervals), for each of the pixel's spp = n² samples.
TEST(Stratified, OneSamplePerStratumInEveryDimension) {
  for (int n : {4, 8}) {
    const int spp = n * n;
    const auto samples = samplesOfPixel<StratifiedSampler>({7, spp}, {3, 5}, spp);
    for (uint32_t d : pairDimensions()) {
      std::vector<int> cells(spp, 0);
      for (const auto& s : samples) {
        const Point2 p = s.get2D(d);
        ++cells[int(p.y * n) * n + int(p.x * n)];
      }
      for (int c = 0; c < spp; ++c)
        EXPECT_EQ(cells[c], 1) << "n " << n << " dim " << d << " cell " << c;
    }
    for (uint32_t d : singleDimensions()) {
      std::vector<int> strata(spp, 0), strataOfBits(spp, 0);
      for (const auto& s : samples) {
        ++strata[int(s.get1D(d) * spp)];
        ++strataOfBits[int((static_cast<unsigned __int128>(s.getBits(d)) * spp) >> 64)];
      }
      for (int c = 0; c < spp; ++c) {
        EXPECT_EQ(strata[c], 1) << "dim " << d;
        EXPECT_EQ(strataOfBits[c], 1) << "dim " << d;
      }
    }
  }
}

// Padded pairs visit their strata in unrelated orders; unpadded ones in the same order (the
// lecture's warning), identical up to the permutation.
TEST(Stratified, UnpaddedPairsShareTheirStratumOrder) {
  constexpr int n = 8, spp = n * n;
  auto cell = [](Point2 p) { return int(p.y * n) * n + int(p.x * n); };
  const auto padded = samplesOfPixel<StratifiedSampler>({3, spp}, {1, 2}, spp);
  const auto unpadded = samplesOfPixel<UnpaddedStratifiedSampler>({3, spp}, {1, 2}, spp);
  int paddedSame = 0;
  for (int i = 0; i < spp; ++i) {
    for (uint32_t d : pairDimensions())
      EXPECT_EQ(cell(unpadded[i].get2D(d)), cell(unpadded[i].get2D(dims::kFilm))) << i << " " << d;
    paddedSame += cell(padded[i].get2D(dims::kLens)) == cell(padded[i].get2D(dims::kFilm));
  }
  EXPECT_LT(paddedSame, spp / 4) << "padded pairs must not move together";
  EXPECT_EQ(StratifiedSampler::configProblem({0, 16}), std::nullopt);
  EXPECT_EQ(*StratifiedSampler::configProblem({0, 20}),
            "needs a square number of samples per pixel (n x n strata); nearest: 16 or 25");
}

// Every elementary interval of area 2^-m (2^a columns × 2^(m−a) rows, every a) holds exactly one
// of the first 2^m points.
void expectElementaryIntervals(const std::function<Point2(uint32_t)>& point, int m,
                               const std::string& what) {
  const uint32_t count = 1u << m;
  for (int a = 0; a <= m; ++a) {
    std::vector<int> cells(count, 0);
    for (uint32_t i = 0; i < count; ++i) {
      const Point2 p = point(i);
      ++cells[(uint32_t(p.y * float(1u << (m - a))) << a) + uint32_t(p.x * float(1u << a))];
    }
    int wrong = 0;
    for (int c : cells) wrong += c != 1;
    EXPECT_EQ(wrong, 0) << what << ": 2^" << m << " points, intervals 2^" << a << " x 2^" << m - a;
  }
}

TEST(Sobol, ElementaryIntervalsBeforeAndAfterScrambling) {
  SobolSampler sampler({11, 1});
  for (int m = 2; m <= 12; ++m) {
    expectElementaryIntervals(
        [](uint32_t i) {
          return Point2{sobolDimension0(i) * 0x1p-32f, sobolDimension1(i) * 0x1p-32f};
        },
        m, "unscrambled");
    for (uint32_t d : pairDimensions())
      expectElementaryIntervals(
          [&](uint32_t i) {
            sampler.startPixelSample({5, 9}, i);
            return sampler.get2D(d);
          },
          m, "scrambled and shuffled, dimension " + std::to_string(d));
  }
  // 1-D quantities: one point in each 1/2^m interval.
  for (uint32_t d : singleDimensions()) {
    std::vector<int> strata(256, 0);
    for (uint32_t i = 0; i < 256; ++i) {
      sampler.startPixelSample({5, 9}, i);
      ++strata[int(sampler.get1D(d) * 256)];
    }
    for (int c : strata) EXPECT_EQ(c, 1) << "dim " << d;
  }
}

// Owen scrambling randomises: different pixels and seeds give different points, and the scramble
// is a bijection on 32-bit values (a permutation of the binary intervals).
TEST(Sobol, ScramblesDifferPerPixelAndSeed) {
  SobolSampler a({1, 1}), b({2, 1});
  a.startPixelSample({0, 0}, 3);
  b.startPixelSample({0, 0}, 3);
  SobolSampler c = a;
  c.startPixelSample({1, 0}, 3);
  EXPECT_NE(a.get2D(dims::kFilm).x, b.get2D(dims::kFilm).x);
  EXPECT_NE(a.get2D(dims::kFilm).x, c.get2D(dims::kFilm).x);
  std::set<uint32_t> seen;
  for (uint32_t x = 0; x < 4096; ++x) seen.insert(owenScramble(x << 20, 0x1234) >> 20);
  EXPECT_EQ(seen.size(), 4096u);
}

TEST(ZSobol, MortonCodeInterleavesBits) {
  EXPECT_EQ(mortonCode(0, 0), 0u);
  EXPECT_EQ(mortonCode(1, 0), 1u);
  EXPECT_EQ(mortonCode(0, 1), 2u);
  EXPECT_EQ(mortonCode(3, 5), 0b100111u);  // y = 101, x = 011 → y2 x2 y1 x1 y0 x0
  EXPECT_EQ(mortonCode(0xffff, 0xffff), 0xffffffffu);
}

// Ahmed & Wonka's ordering, checked on the shuffled indices: in every dimension, the samples of a
// pixel are one aligned block of 2^k consecutive indices of the shared sequence (so they are a net,
// below), distinct pixels get distinct blocks, and each 2 × 2 quad of pixels gets one aligned block
// of 4 · 2^k — the hierarchy that makes neighbours' errors cancel. Odd k (32 spp) and even k (16).
TEST(ZSobol, PixelsOwnMortonPermutedBlocks) {
  for (int sampleBits : {4, 5}) {
    const int spp = 1 << sampleBits, side = 8;
    const int digits = (2 * 3 + sampleBits + 1) / 2;
    for (uint32_t d : {dims::kFilm, dims::kLens, dims::bounce(1).bsdfDirection}) {
      std::set<uint64_t> blocks, quads;
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
          std::set<uint64_t> block, offsets;
          for (int i = 0; i < spp; ++i) {
            const uint64_t index = zsobolIndex((mortonCode(x, y) << sampleBits) | uint64_t(i), d,
                                               77, digits, sampleBits);
            block.insert(index >> sampleBits);
            offsets.insert(index & uint64_t(spp - 1));
          }
          ASSERT_EQ(block.size(), 1u) << x << " " << y << " dimension " << d;
          EXPECT_EQ(offsets.size(), size_t(spp));
          blocks.insert(*block.begin());
          if (x % 2 == 0 && y % 2 == 0) {
            std::set<uint64_t> quad;
            for (int q = 0; q < 4; ++q)
              for (int i = 0; i < spp; ++i)
                quad.insert(zsobolIndex((mortonCode(x + q % 2, y + q / 2) << sampleBits) | i, d, 77,
                                        digits, sampleBits) >>
                            (sampleBits + 2));
            EXPECT_EQ(quad.size(), 1u) << x << " " << y;
            quads.insert(*quad.begin());
          }
        }
      EXPECT_EQ(blocks.size(), size_t(side * side));
      EXPECT_EQ(quads.size(), size_t(side * side / 4));
    }
    // Dimensions see the pixels in different orders (they would be correlated otherwise).
    EXPECT_NE(zsobolIndex(5 << sampleBits, dims::kFilm, 77, digits, sampleBits) >> sampleBits,
              zsobolIndex(5 << sampleBits, dims::kLens, 77, digits, sampleBits) >> sampleBits);
  }
}

// 32 index bits: a 512 × 512 image (18 Morton bits) leaves 14 for samples, and a 500 × 300 one is
// padded to the same square.
TEST(ZSobol, RefusesImagesWhoseIndicesExceed32Bits) {
  EXPECT_EQ(ZSobolSampler::configProblem({0, 16384, {512, 512}}), std::nullopt);
  EXPECT_EQ(ZSobolSampler::configProblem({0, 10000, {500, 300}}), std::nullopt);
  EXPECT_EQ(*ZSobolSampler::configProblem({0, 16385, {512, 512}}),
            "needs spp x pixels <= 2^32 (the image padded to a 512x512 square, spp to a power of "
            "two): at most 16384 spp at this resolution");
}

// What the blocks buy, on the scrambled points themselves: a pixel's 2^m samples are a
// (0, m, 2)-net in every pair, and so are the 4 · 2^m samples of a 2 × 2 quad of pixels.
TEST(ZSobol, PixelsAndQuadsAreNets) {
  for (int m = 2; m <= 8; m += 3) {
    ZSobolSampler sampler({5, 1 << m, {16, 12}});
    for (uint32_t d : pairDimensions()) {
      expectElementaryIntervals(
          [&](uint32_t i) {
            sampler.startPixelSample({5, 9}, i);
            return sampler.get2D(d);
          },
          m, "pixel, dimension " + std::to_string(d));
      expectElementaryIntervals(
          [&](uint32_t i) {
            sampler.startPixelSample({6 + int(i >> m) % 2, 2 + int(i >> m) / 2},
                                     i & ((1u << m) - 1));
            return sampler.get2D(d);
          },
          m + 2, "quad, dimension " + std::to_string(d));
    }
  }
}

// The lecture's experiment: integrate over [0,1)² with N = 16 … 4096 samples, RMS error over 64
// seeds, least-squares slope of log RMS against log N. Independent sampling converges as N^-1/2;
// jittered strata as N^-3/4 on a discontinuity and N^-1 on smooth integrands, scrambled Sobol as
// N^-3/4 and N^-3/2. The bounds leave room for the fit's noise but not for a sampler that only
// shuffles independent points.
struct Integrand {
  const char* name;
  std::function<double(Point2)> f;
  double integral;
  bool smooth;
};

std::vector<Integrand> integrands() {
  constexpr double r = 0.4, sigma = 0.2;
  const double g1 = sigma * std::sqrt(2 * M_PI) * std::erf(0.5 / (sigma * std::sqrt(2.0)));
  return {
      {"disk", [=](Point2 p) { return (p.x - .5) * (p.x - .5) + (p.y - .5) * (p.y - .5) < r * r; },
       M_PI * r * r, false},
      {"gaussian",
       [=](Point2 p) {
         return std::exp(-((p.x - .5) * (p.x - .5) + (p.y - .5) * (p.y - .5)) /
                         (2 * sigma * sigma));
       },
       g1 * g1, true},
      {"bilinear", [](Point2 p) { return double(p.x) * p.y; }, 0.25, true},
  };
}

template <class S>
double convergenceSlope(const Integrand& integrand) {
  std::vector<double> logN, logRms;
  for (int n : {16, 64, 256, 1024, 4096}) {
    double sumSq = 0;
    constexpr int kSeeds = 64;
    for (int seed = 0; seed < kSeeds; ++seed) {
      S s({uint64_t(seed), n, {4, 4}});
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        s.startPixelSample({2, 3}, uint64_t(i));
        sum += integrand.f(s.get2D(dims::bounce(0).bsdfDirection));
      }
      const double e = sum / n - integrand.integral;
      sumSq += e * e;
    }
    logN.push_back(std::log(double(n)));
    logRms.push_back(0.5 * std::log(sumSq / kSeeds));
  }
  const double k = double(logN.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < logN.size(); ++i) {
    sx += logN[i];
    sy += logRms[i];
    sxx += logN[i] * logN[i];
    sxy += logN[i] * logRms[i];
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

TEST(Convergence, LogLogSlopesOfTheLecturesExperiment) {
  for (const Integrand& f : integrands()) {
    const double independent = convergenceSlope<IndependentSampler>(f);
    const double stratified = convergenceSlope<StratifiedSampler>(f);
    const double sobol = convergenceSlope<SobolSampler>(f);
    const double zsobol = convergenceSlope<ZSobolSampler>(f);
    RecordProperty(std::string(f.name) + "_slopes",
                   fmt::format("{} {} {} {}", independent, stratified, sobol, zsobol));
    EXPECT_GE(independent, -0.6) << f.name;
    EXPECT_LE(independent, -0.4) << f.name;
    const double bound = f.smooth ? -0.9 : -0.7;
    EXPECT_LE(stratified, bound) << f.name;
    EXPECT_LE(sobol, bound) << f.name;
    EXPECT_LE(zsobol, bound) << f.name;
    // The bound tells the samplers apart: independent sampling cannot meet it.
    EXPECT_GT(independent, bound) << f.name;
  }
}

// Every sampler is a pure function of (seed, pixel, index, dimension): the same numbers whatever
// was drawn before, and a copy replays them.
TEST(Samplers, DeterministicInSeedPixelIndexDimension) {
  for (const SamplerInfo& info : samplerInfos()) {
    const SamplerConfig config{9, 16};
    std::visit(
        [&](auto prototype) {
          auto a = prototype, b = prototype;
          a.startPixelSample({4, 7}, 5);
          b.startPixelSample({1, 1}, 2);
          (void)b.get2D(0);
          b.startPixelSample({4, 7}, 5);
          for (uint32_t d = 0; d < 40; ++d) {
            EXPECT_EQ(a.getBits(d), b.getBits(d)) << info.name << " " << d;
            EXPECT_EQ(a.get1D(d), b.get1D(d)) << info.name;
            EXPECT_GE(a.get1D(d), 0.0f);
            EXPECT_LT(a.get1D(d), 1.0f);
          }
        },
        makeSampler(info.name, config));
  }
}

}  // namespace
}  // namespace strata
