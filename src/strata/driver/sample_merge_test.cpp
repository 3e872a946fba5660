// Partial renders merged (driver/sample_merge.h) are the whole render, to float rounding, for every
// sampler of the registry — zsobol and stratified included, whose points depend on the whole
// render's spp — and merges of parts that are not one render's disjoint, covering ranges are
// refused naming the file (through the command line, the last test).
#include "strata/driver/sample_merge.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>

#include "strata/driver/checkpoint.h"
#include "strata/samplers/registry.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"

namespace strata {
namespace {

constexpr int kSpp = 16;  // a square (stratified) and a power of two (zsobol's blocks filled)
// Out of order, and one range of a single sample (its variance is 0 and its M2 too).
constexpr SampleRange kRanges[] = {{6, 16}, {0, 5}, {5, 6}};

// `forgetOffset`: the twin that must fail — each part rendered from sample 0 (samples
// [0, B − A) labelled A:B), the trap of splitting a render into independent short ones.
PartialRender renderPart(const RenderScene& scene, SampleRange range, bool forgetOffset = false) {
  Film film(scene.settings().width, scene.settings().height);
  renderSampleRange(scene, film, forgetOffset ? SampleRange{0, range.end - range.begin} : range,
                    RenderControl{});
  Image image = imageFromFilm(film);
  image.metadata["interrupted"] = std::string("false");
  for (const SettingValue& s : describeSettings(scene.settings()))
    image.metadata[std::string(s.name)] = std::visit(
        [](const auto& v) -> MetadataValue {
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>)
            return v;
          else
            return int(v);
        },
        s.value);
  markPartialRender(image, film, range, scene.settings().spp,
                    renderFingerprint(scene.scene(), scene.settings()));
  return {fmt::format("part-{}-{}.exr", range.begin, range.end), image};
}

// The merged mean and variance of the mean against the whole render's, per pixel and channel, each
// within the error float storage can make (u = FLT_EPSILON / 2, the unit roundoff):
//  * mean: each part's stored mean m̃ᵢ is off by ≤ u|mᵢ|, so their weighted mean by
//    ≤ u Σ wᵢ|m̃ᵢ|; the merged and the whole means are each rounded once more (u|·| each).
//  * M2 = Σ M2ᵢ + Σ nᵢ (mᵢ − m)² (the multi-way form of Chan's update): the stored M2ᵢ are off by
//    ≤ u M2ᵢ, and a shift eᵢ = u|m̃ᵢ| + u Σ wⱼ|m̃ⱼ| of mᵢ − m moves nᵢ(mᵢ − m)² by
//    ≤ nᵢ (2|m̃ᵢ − m̃| eᵢ + eᵢ²); the variance of the mean is M2 / (n (n − 1)), rounded once on
//    each side (u|·| each).
// The double arithmetic of Welford's and Chan's updates adds errors of order n · DBL_EPSILON
// relative, 10⁻¹⁴ here: bounded by the same terms with DBL_EPSILON · n in place of u.
// Returns the number of values outside their bound.
int valuesOutsideBound(const Image& merged, const Film& whole,
                       const std::vector<PartialRender>& parts) {
  const double u = FLT_EPSILON / 2, roundoff = u + DBL_EPSILON * kSpp;
  int outside = 0;
  for (size_t p = 0; p < whole.pixels().size(); ++p)
    for (int c = 0; c < 3; ++c) {
      const PixelStats& w = whole.pixels()[p];
      EXPECT_EQ(w.count + w.dropped, uint64_t(kSpp));
      double n = 0, weightedAbsMean = 0, m2Parts = 0, mean = 0;
      for (const PartialRender& part : parts) n += part.image.count[p];
      for (const PartialRender& part : parts) {
        const double ni = part.image.count[p], mi = part.image.rgb[3 * p + c];
        weightedAbsMean += ni / n * std::abs(mi);
        mean += ni / n * mi;
        m2Parts += ni > 1 ? double(part.image.variance[3 * p + c]) * ni * (ni - 1) : 0.0;
      }
      const double mergedMean = merged.rgb[3 * p + c], wholeMean = float(w.mean[c]);
      outside += std::abs(mergedMean - wholeMean) >
                 roundoff * (weightedAbsMean + std::abs(mergedMean) + std::abs(wholeMean));
      double m2Error = roundoff * m2Parts;
      for (const PartialRender& part : parts) {
        const double ni = part.image.count[p], mi = part.image.rgb[3 * p + c];
        const double e = roundoff * (std::abs(mi) + weightedAbsMean);
        m2Error += ni * (2 * std::abs(mi - mean) * e + e * e);
      }
      const double mergedVariance = merged.variance[3 * p + c];
      const double wholeVariance = float(w.varianceOfMean(c));
      outside +=
          std::abs(mergedVariance - wholeVariance) >
          m2Error / (n * (n - 1)) + roundoff * (std::abs(mergedVariance) + std::abs(wholeVariance));
    }
  return outside;
}

TEST(SampleMerge, MergedPartsAreTheWholeRenderForEverySampler) {
  for (const SamplerInfo& info : samplerInfos()) {
    SCOPED_TRACE(std::string(info.name));
    Scene scene = loadSceneByPathOrName("cornell-box");
    Settings s = test::presetSettings(scene, "mis");
    s.sampler = std::string(info.name);
    s.width = s.height = 12;
    s.spp = kSpp;
    const RenderScene rs(std::move(scene), s);
    Film whole(s.width, s.height);
    render(rs, whole, RenderControl{});
    std::vector<PartialRender> parts;
    for (const SampleRange& r : kRanges) parts.push_back(renderPart(rs, r));
    const Image merged = mergePartialRenders(parts);
    EXPECT_EQ(valuesOutsideBound(merged, whole, parts), 0);
    EXPECT_EQ(std::get<int>(merged.metadata.at("spp")), kSpp);
    EXPECT_EQ(merged.metadata.count("sample_range"), 0u);
    std::vector<PartialRender> unshifted;
    for (const SampleRange& r : kRanges) unshifted.push_back(renderPart(rs, r, true));
    EXPECT_GT(valuesOutsideBound(mergePartialRenders(unshifted), whole, unshifted), 0);
  }
}

// Through the command line and EXR files (the count layer and the metadata round-trip): a good
// merge, then every kind of bad one exits 2 with one line naming the file that does not fit.
TEST(SampleMerge, CommandLineMergesOneRendersRangesAndRefusesOthers) {
  const std::string dir = test::makeTempDir();
  auto part = [&](const std::string& name, const std::string& range,
                  std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"render", "cornell-box", "--size",        "8",
                                     "--spp",  "8",           "--sampler",     "zsobol",
                                     "-q",     "-o",          dir + "/" + name};
    if (!range.empty()) args.insert(args.end(), {"--sample-range", range});
    args.insert(args.end(), extra.begin(), extra.end());
    ASSERT_EQ(test::runStrata(args).code, 0) << name;
  };
  part("a.exr", "0:3");
  part("b.exr", "3:8");
  part("c.exr", "2:8");
  part("d.exr", "4:8");
  part("whole.exr", "");
  {
    const test::CliResult r =
        test::runStrata({"render", "cornell-spheres", "--size", "8", "--spp", "8", "--sampler",
                         "zsobol", "-q", "-o", dir + "/spheres.exr", "--sample-range", "3:8"});
    ASSERT_EQ(r.code, 0);
  }
  part("nee.exr", "3:8", {"--integrator", "nee"});
  part("seed.exr", "3:8", {"--seed", "5"});

  const test::CliResult good =
      test::runStrata({"merge", dir + "/b.exr", dir + "/a.exr", "-o", dir + "/merged.exr", "-q"});
  ASSERT_EQ(good.code, 0) << good.err;
  const Image merged = readExr(dir + "/merged.exr");
  EXPECT_EQ(std::get<int>(merged.metadata.at("spp")), 8);
  EXPECT_TRUE(merged.count.empty());

  struct Bad {
    std::vector<std::string> parts;
    std::string named, message;
  };
  const std::vector<Bad> cases = {
      {{"a.exr", "c.exr"}, "c.exr", "overlap " + dir + "/a.exr's 0:3"},
      {{"a.exr", "d.exr"}, "d.exr", "samples 3:4 are in no file"},
      {{"a.exr"}, "a.exr", "samples 3:8 of the render's 8 are in no file"},
      {{"b.exr"}, "b.exr", "samples 0:3 are in no file"},
      {{"a.exr", "spheres.exr"}, "spheres.exr", "belongs to another render: its scene is"},
      {{"a.exr", "nee.exr"}, "nee.exr", "its integrator is nee"},
      {{"a.exr", "seed.exr"}, "seed.exr", "its seed is 5"},
      {{"a.exr", "whole.exr"}, "whole.exr", "not a partial render"},
  };
  for (const Bad& bad : cases) {
    std::vector<std::string> args = {"merge"};
    for (const std::string& p : bad.parts) args.push_back(dir + "/" + p);
    args.insert(args.end(), {"-o", dir + "/bad.exr"});
    const test::CliResult r = test::runStrata(args);
    SCOPED_TRACE(bad.message);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.err.rfind("strata: error: " + dir + "/" + bad.named + ": ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(bad.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad.exr"));
  }
}

}  // namespace
}  // namespace strata
