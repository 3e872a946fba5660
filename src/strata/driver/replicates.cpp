#include "strata/driver/replicates.h"

#include <algorithm>
#include <optional>

namespace strata {

ReplicatedRender renderReplicates(const RenderScene& scene, int replicates,
                                  const RenderControl& control, RenderProgress* progress) {
  const Settings& s = scene.settings();
  ReplicatedRender out{Film(s.width, s.height), 0, {}};
  std::optional<Film> first;  // replicate 0's own film: the answer while it is the only one
  out.stats.spp = s.spp;
  for (int k = 0; k < replicates; ++k) {
    Film film(s.width, s.height);
    const RenderStats stats = render(scene, film, control, progress, uint32_t(k));
    if (stats.droppedSamples > 0 && out.stats.droppedSamples == 0) {
      out.stats.firstDroppedPixel = stats.firstDroppedPixel;
      out.stats.firstDroppedSample = stats.firstDroppedSample;
    }
    out.stats.samples += stats.samples;
    out.stats.rays += stats.rays;
    out.stats.shadowRays += stats.shadowRays;
    out.stats.seconds += stats.seconds;
    out.stats.threads = stats.threads;
    out.stats.droppedSamples += stats.droppedSamples;
    out.stats.lastPassStartSeconds = stats.lastPassStartSeconds;
    if (stats.interrupted || stats.budgetExhausted) {
      out.stats.interrupted = stats.interrupted;
      out.stats.budgetExhausted = stats.budgetExhausted;
      if (out.replicates == 0) {
        first = std::move(film);
        out.stats.spp = stats.spp;
        out.stats.sppMax = stats.sppMax;
      }
      break;
    }
    for (size_t i = 0; i < film.pixels().size(); ++i) {
      const PixelStats& p = film.pixels()[i];
      out.film.pixels()[i].add(std::array<double, 3>{p.mean[0], p.mean[1], p.mean[2]});
    }
    if (k == 0) first = std::move(film);
    ++out.replicates;
    out.stats.spp = std::min(out.stats.spp, stats.spp);
    out.stats.sppMax = std::max(out.stats.sppMax, stats.sppMax);
  }
  if (out.replicates <= 1) {
    out.film = std::move(*first);
    out.replicates = 1;
  }
  return out;
}

}  // namespace strata
