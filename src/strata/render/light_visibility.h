// `light_visibility` — how much of each emissive triangle's light gets away from it, measured by
// rays when the render scene is made, so that the light samplers weigh a light by the power it
// sends into the scene rather than by the power it emits (Light::visibility(), lights/light.h).
//
// A light whose face is covered — another emitter 1 mm in front of it, a lamp inside its shade —
// emits its power into the thing right on top of it; no shading point sees it, and every shadow
// ray sent to it is wasted. In the many-lights rooms half of the 16k room's power is hidden so
// (4,102 of its 32,768 triangles entirely), and neither the light array nor the BVH can know: both
// weigh by Φ. The measure: kRays rays from the triangle, at stratified uniform points with
// stratified cosine-weighted directions (the emitted flux's own distribution), and the share of
// them that travel farther than the triangle's longest edge before they hit anything. Emission
// blocked within the light's own size lights only its occluder; emission that gets farther out
// is what a shading point may receive.
//
// Unbiased whatever the estimate: the visibility is (escaped + 1) / (kRays + 1), never 0, so a
// light the rays found covered keeps a positive probability (about 1/17 of its power's) and NEE
// still reaches the parts of it nobody measured. The integrator's weights use the selectors' pmf,
// which the visibility is part of, so MIS stays exact. Two-sided emitters send half the rays to
// each side. Moving triangles (the shutter's motion) and lights other than triangles keep 1.
//
// Deterministic: the rays of triangle i are a pure function of i, whatever the threads. Cost:
// kRays occlusion rays per emissive triangle, one Embree packet (Accel::occludedMask; 28 ms for
// the 32,768 of many-lights:16384 on two threads, 46 ms one ray at a time), counted in every
// render's seconds (RenderScene::lightVisibilitySeconds); measured in README "Many lights" (issue
// 24, seventh and eighth rounds).
#pragma once

#include <vector>

#include "strata/geometry/accel.h"
#include "strata/scene/scene.h"

namespace strata {

struct LightVisibility {
  static constexpr int kRays = 16;  // per emissive triangle: a 4 × 4 grid of strata
  std::vector<float> ofTriangle;    // per Scene::mesh triangle; 1 for those that do not emit
  double seconds = 0;               // how long the measure took
};

LightVisibility measureLightVisibility(const Scene& scene, const Accel& accel);

}  // namespace strata
