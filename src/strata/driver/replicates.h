// Independent replicates: the honest error bar for correlated samplers. A stratified or QMC
// pixel's samples are not independent, so the film's s²/n (image/film.h) misstates the error of
// its mean — for these samplers it overstates it, which makes a z-test weak enough to pass a
// biased technique. Randomised QMC gives the cure (Owen 1997; Mitsuba's and pbrt's tests do the
// same): K renders with independent randomisations (replicates 0 … K−1, renderer.h) are K
// independent estimates, so their mean has the unbiased variance estimate s²_K / K, whatever the
// sampler does inside one render.
//
// The result is a Film whose every pixel holds K "samples", the replicates' pixel means: its mean
// is their mean and its varianceOfMean() is s²_K / K, so the EXR variance layer and every test
// read it unchanged. Replicate 0 is the plain render, so K = 1 is exactly `render`.
#pragma once

#include "strata/image/film.h"
#include "strata/driver/renderer.h"

namespace strata {

struct ReplicatedRender {
  Film film;          // per pixel: the replicates' means, accumulated (count = replicates)
  int replicates;     // finished replicates in `film`
  RenderStats stats;  // summed over every replicate run (spp: the fewest any finished one has)
};

// Renders `replicates` ≥ 1 replicates, one after another (each one parallel). If a render is
// interrupted, the replicates finished before it are kept and the partial one is discarded —
// unless none finished, in which case `film` is that partial render itself (replicates = 1,
// its variance s²/n).
ReplicatedRender renderReplicates(const RenderScene& scene, int replicates,
                                  const RenderControl& control, RenderProgress* progress = nullptr);

}  // namespace strata
