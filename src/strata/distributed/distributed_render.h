// A render spread over the processes of an `mpirun -n K` job. Rank 0 owns the film and runs the
// same progressive passes as render() (driver/renderer.h); within a pass it hands out batches of
// 16×16 tiles on request — each batch carries its tiles' accumulation state, and comes back with
// every tile brought up to the pass's target — so a slow rank simply asks less often (dynamic load
// balancing), and rank 0 renders small batches itself between requests. A pixel's samples are
// thus still added in index order to one running Welford state, wherever they were taken: the
// image is bit-identical to a one-process render for any K. Rank 0 alone writes checkpoints
// (afterPass), sizes passes to a time budget and sends each batch the seconds left (a rank cuts
// its batch between tiles), and gathers only whole tiles: a stop (SIGINT/SIGTERM on any rank)
// ends every rank's batch at a tile boundary and the tiles finished by then are in the image.
#pragma once

#include "strata/driver/renderer.h"

namespace strata {

// On rank 0: like renderSampleRange, with every rank's help (mpi::size() > 1).
RenderStats renderAcrossRanks(const RenderScene& scene, Film& film, SampleRange range,
                              const RenderControl& control, RenderProgress* progress = nullptr);

// On every other rank: renders the batches rank 0 sends until it says the render is done. Returns
// whether this rank was stopped (a signal) meanwhile.
bool serveRenderAcrossRanks(const RenderScene& scene, SampleRange range,
                            const RenderControl& control);

}  // namespace strata
