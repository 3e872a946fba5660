// Checkpoints: the film's whole accumulation state (per-pixel counts, means and squared-deviation
// sums in double), saved atomically, so `strata render --resume FILE` continues exactly where a
// render stopped. Because every pixel resumes from its own next sample index and Welford's state
// is restored to the bit, the resumed image is bit-identical to an uninterrupted render.
//
// A fingerprint of everything that shapes the image is stored alongside: the bytes of every file
// the scene was loaded from, and every setting as describeSettings() writes it out — except the
// target spp, which may grow (unless the sampler needs its spp fixed in advance). Resuming with
// anything else is refused; a setting added later is covered without touching this file.
#pragma once

#include <cstdint>
#include <string>

#include "strata/image/film.h"
#include "strata/settings/settings.h"
#include "strata/scene/scene.h"

namespace strata {

uint64_t renderFingerprint(const Scene& scene, const Settings& settings);

void saveCheckpoint(const std::string& path, const Film& film, uint64_t fingerprint);

// Restores `film` (which must have the checkpoint's size); throws InputError naming the file
// when it is not a strata checkpoint, is damaged, or belongs to a different render.
void loadCheckpoint(const std::string& path, Film& film, uint64_t fingerprint);

}  // namespace strata
