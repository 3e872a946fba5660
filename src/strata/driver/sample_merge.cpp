#include "strata/driver/sample_merge.h"

#include <fmt/core.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "strata/core/error.h"
#include "strata/settings/settings.h"

namespace strata {

namespace {

constexpr const char* kRangeKey = "sample_range";
constexpr const char* kTotalKey = "spp_total";
constexpr const char* kFingerprintKey = "fingerprint";

std::string text(const MetadataValue& v) {
  if (const int* i = std::get_if<int>(&v)) return std::to_string(*i);
  if (const float* f = std::get_if<float>(&v)) return fmt::format("{:g}", *f);
  return std::get<std::string>(v);
}

std::string textOf(const Image& image, const std::string& key) {
  const auto it = image.metadata.find(key);
  return it == image.metadata.end() ? "(none)" : text(it->second);
}

// What must agree between the parts: every setting but spp (the parts' spp is what each reached;
// spp_total is the whole render's), the scene's name, the whole render's spp and the fingerprint.
std::vector<std::string> identityKeys() {
  std::vector<std::string> keys;
  for (const SettingValue& s : describeSettings(Settings{}))
    if (s.name != "spp") keys.emplace_back(s.name);
  keys.insert(keys.end(), {"scene", kTotalKey, kFingerprintKey});
  return keys;
}

SampleRange rangeOf(const PartialRender& part) {
  const auto it = part.image.metadata.find(kRangeKey);
  const auto total = part.image.metadata.find(kTotalKey);
  if (it == part.image.metadata.end() || total == part.image.metadata.end() ||
      !std::holds_alternative<int>(total->second) || part.image.count.empty())
    throw InputError(part.path, "",
                     "not a partial render (no strata:sample_range, strata:spp_total or count "
                     "layer): render the parts with --sample-range A:B");
  return parseSampleRange(text(it->second), std::get<int>(total->second),
                          part.path + ": strata:sample_range");
}

// Running (n, mean, M2) of one channel.
struct Moments {
  double n = 0, mean = 0, m2 = 0;
  void add(const Moments& b) {  // Chan et al.'s pairwise combination
    const double n1 = n + b.n;
    if (n1 == 0) return;
    const double delta = b.mean - mean;
    mean += delta * (b.n / n1);
    m2 += b.m2 + delta * delta * (n * b.n / n1);
    n = n1;
  }
};

}  // namespace

SampleRange parseSampleRange(const std::string& value, int sppTotal, const std::string& flag) {
  const size_t colon = value.find(':');
  uint64_t a = 0, b = 0;
  auto number = [](std::string_view s, uint64_t& out) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && end == s.data() + s.size() && !s.empty();
  };
  if (colon == std::string::npos || !number(std::string_view(value).substr(0, colon), a) ||
      !number(std::string_view(value).substr(colon + 1), b))
    throw InputError(flag, "", "must be A:B (sample indices, A < B), got " + value);
  if (a >= b || b > uint64_t(sppTotal))
    throw InputError(
        flag, "",
        fmt::format("{}: needs 0 <= A < B <= {} (the whole render's spp)", value, sppTotal));
  return {a, b};
}

void markPartialRender(Image& image, const Film& film, SampleRange range, int sppTotal,
                       uint64_t fingerprint) {
  image.metadata[kRangeKey] = fmt::format("{}:{}", range.begin, range.end);
  image.metadata[kTotalKey] = sppTotal;
  image.metadata[kFingerprintKey] = fmt::format("{:016x}", fingerprint);
  image.count.clear();
  for (const PixelStats& p : film.pixels()) image.count.push_back(uint32_t(p.count));
}

Image mergePartialRenders(const std::vector<PartialRender>& parts) {
  if (parts.empty()) throw InputError("strata merge", "", "no partial renders given");
  const PartialRender& first = parts.front();
  std::vector<std::pair<SampleRange, const PartialRender*>> ranges;
  for (const PartialRender& part : parts) {
    ranges.emplace_back(rangeOf(part), &part);
    if (textOf(part.image, "interrupted") == "true")
      throw InputError(part.path, "",
                       "was interrupted: its pixels do not all hold its sample range");
    for (const std::string& key : identityKeys())
      if (textOf(part.image, key) != textOf(first.image, key))
        throw InputError(
            part.path, "",
            fmt::format("belongs to another render: its {} is {}, {}'s is {}", key,
                        textOf(part.image, key), first.path, textOf(first.image, key)));
    if (part.image.width != first.image.width || part.image.height != first.image.height ||
        part.image.variance.empty())
      throw InputError(part.path, "",
                       fmt::format("is {}x{}{}, {} is {}x{}", part.image.width, part.image.height,
                                   part.image.variance.empty() ? " without a variance layer" : "",
                                   first.path, first.image.width, first.image.height));
  }
  // Disjoint and covering [0, S): sorted by start, each begins where the last ended.
  std::sort(ranges.begin(), ranges.end(),
            [](const auto& a, const auto& b) { return a.first.begin < b.first.begin; });
  const uint64_t total = uint64_t(std::get<int>(first.image.metadata.at(kTotalKey)));
  uint64_t covered = 0;
  const PartialRender* previous = nullptr;
  for (const auto& [range, part] : ranges) {
    if (range.begin < covered)
      throw InputError(part->path, "",
                       fmt::format("its samples {}:{} overlap {}'s {}", range.begin, range.end,
                                   previous->path, textOf(previous->image, kRangeKey)));
    if (range.begin > covered)
      throw InputError(part->path, "",
                       fmt::format("samples {}:{} are in no file (a gap before this file's {}:{})",
                                   covered, range.begin, range.begin, range.end));
    covered = range.end;
    previous = part;
  }
  if (covered < total)
    throw InputError(previous->path, "",
                     fmt::format("samples {}:{} of the render's {} are in no file (a gap after "
                                 "this file's {})",
                                 covered, total, total, textOf(previous->image, kRangeKey)));

  // In the ranges' order, so the result does not depend on the order of the arguments.
  Image merged;
  merged.width = first.image.width;
  merged.height = first.image.height;
  const size_t pixels = size_t(merged.width) * merged.height;
  merged.rgb.assign(pixels * 3, 0.0f);
  merged.variance.assign(pixels * 3, 0.0f);
  float seconds = 0;
  for (size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < 3; ++c) {
      Moments m;
      for (const auto& [range, part] : ranges) {
        const double n = part->image.count[p];
        // The stored variance of the mean is M2 / (n (n − 1)).
        m.add({n, double(part->image.rgb[3 * p + c]),
               n > 1 ? double(part->image.variance[3 * p + c]) * n * (n - 1) : 0.0});
      }
      merged.rgb[3 * p + c] = float(m.mean);
      merged.variance[3 * p + c] = m.n > 1 ? float(m.m2 / (m.n * (m.n - 1))) : 0.0f;
    }
  }
  for (const auto& [range, part] : ranges)
    if (const auto it = part->image.metadata.find("seconds"); it != part->image.metadata.end())
      if (const float* s = std::get_if<float>(&it->second)) seconds += *s;
  // The whole render's metadata: the parts' settings, its spp (no part was interrupted, so every
  // pixel took all of its range's samples), the seconds of all the parts.
  merged.metadata = first.image.metadata;
  merged.metadata.erase(kRangeKey);
  merged.metadata.erase(kTotalKey);
  merged.metadata["spp"] = int(total);
  merged.metadata["spp_max"] = int(total);
  merged.metadata["seconds"] = seconds;
  merged.metadata["merged_from"] = int(parts.size());
  return merged;
}

}  // namespace strata
