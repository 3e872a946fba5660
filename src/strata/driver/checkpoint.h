// Checkpoints: the film's whole accumulation state (per-pixel counts, means and squared-deviation
// sums in double), saved atomically, so `strata render --resume FILE` continues exactly where a
// render stopped. Because every pixel resumes from its own next sample index and Welford's state
// is restored to the bit, the resumed image is bit-identical to an uninterrupted render.
//
// What shapes the image is stored alongside (RenderIdentity): a hash of the bytes of every file
// the scene was loaded from, and every setting as describeSettings() writes it out — except the
// target spp, which may grow (unless the sampler needs its spp fixed in advance). Resuming with
// anything else is refused, naming the first setting that differs with both values; a setting
// added later is covered without touching this file.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "strata/image/film.h"
#include "strata/scene/scene.h"
#include "strata/settings/settings.h"

namespace strata {

struct RenderIdentity {
  uint64_t sceneHash = 0;
  std::vector<std::pair<std::string, std::string>> settings;  // name, value as text, in order
  bool operator==(const RenderIdentity&) const = default;
};

RenderIdentity renderIdentity(const Scene& scene, const Settings& settings);
// A hash of the identity, for naming a file by the render it holds (study's cached references).
uint64_t renderFingerprint(const Scene& scene, const Settings& settings);

void saveCheckpoint(const std::string& path, const Film& film, const RenderIdentity& identity);

// Restores `film` (which must have the checkpoint's size); throws InputError naming the file
// when it is not a strata checkpoint, is damaged, is of an older format, or belongs to a
// different render (then naming what differs).
void loadCheckpoint(const std::string& path, Film& film, const RenderIdentity& identity);

}  // namespace strata
