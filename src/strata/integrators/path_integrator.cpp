#include "strata/integrators/path_integrator.h"

#include <algorithm>
#include <limits>
#include <optional>

#include "strata/guiding/guided_mixture.h"
#include "strata/integrators/ris.h"
#include "strata/materials/bsdf.h"
#include "strata/materials/textured.h"
#include "strata/sampling/mis.h"
#include "strata/sampling/warps.h"

namespace strata {

namespace {
// pbrt's shadow-ray convention: stop a relative 1e-4 short of the light so the light itself never
// occludes its own sample (relative, so it holds at every scene scale).
constexpr float kShadowEpsilon = 1e-4f;

// The light BVH weighs its nodes by the glossy lobe the material names, if any (scattering.h).
GlossyLobe glossyLobeOf(const Material& material, const Vec3& woWorld, const Vec3& n) {
  const std::optional<float> alpha = material.glossyLobeAlpha(dot(woWorld, n));
  return alpha ? GlossyLobe{reflect(woWorld, n), *alpha} : GlossyLobe{};
}
}  // namespace

// What the integrator remembers of a path vertex: where, which BSDF, and how the ray that leaves
// it was sampled (needed to weight the emission that ray finds). `hit` stays where radiance()
// intersected it; the light BVH's glossy lobe is only worked out where NEE will use it.
struct PathIntegrator::Vertex {
  Vertex(const SurfaceInteraction& hit, const Vec3& woWorld, TextureList textures, bool nee)
      : hit(hit),
        frame(hit.frontFace ? hit.ns : -hit.ns),
        bsdf(scatteringAt(*hit.material, textures, hit.uv, hit.vertexColor), hit.frontFace),
        wo(frame.toLocal(woWorld)),
        ctx{hit.p, frame.n, hit.time,
            nee ? glossyLobeOf(*hit.material, woWorld, frame.n) : GlossyLobe{},
            bsdf.reflectsOnly()} {}

  // The light-leak rule of geometry/interaction.h: local direction wi (world wiWorld) counts only
  // if the geometric surface agrees with the shading frame about the side it leaves on.
  bool leavesAsSampled(const Vec3& wi, const Vec3& wiWorld) const {
    const bool arrivingSide = (dot(wiWorld, hit.ng) > 0) == hit.frontFace;
    return (wi.z > 0) == arrivingSide;
  }

  // The absorbing medium a ray leaving along local wi travels in (materials/material.h): refracting
  // through a surface that bounds a medium enters it through the front and leaves it through the
  // back; anything else stays in the medium the path arrived in.
  Color absorptionTowards(const Vec3& wi) const {
    if (wi.z >= 0 || isBlack(hit.material->absorption)) return arrivalAbsorption;
    return hit.frontFace ? hit.material->absorption : Color(0.0f);
  }

  const SurfaceInteraction& hit;
  Frame frame;  // shading frame, its normal on the side the path arrived from
  Bsdf bsdf;
  Vec3 wo;  // local, towards the previous vertex
  LightSampleContext ctx;
  bool specularBounce = false;  // the continuation was a delta lobe: NEE could not compete
  float directionPdf = 0;       // solid-angle pdf of the continuation direction
  // σ_a of the medium the path arrived in (KHR_materials_volume).
  Color arrivalAbsorption{0.0f};
  GuideMixture guide;  // path guiding's share of the continuation (none: no guide)
  int guideClass = 0;  // its selection probability's vertex class (guiding/selection_probability.h)
  uint32_t guideLeaf = SdTree::kUnknownLeaf;  // the SD-tree leaf it looked up
  float guidePdf = -1;  // the guide's density at the continuation (negative: not evaluated)
};

namespace {
// What path guiding learns from a vertex (guiding/sd_tree.h): where, which way the path left,
// the density it was sampled with, the throughput after it, and the estimate before the rest of
// the path added to it — so that (final estimate − estimateBefore) / throughputAfter is the
// radiance the path found arriving along that direction.
struct GuideRecord {
  Vec3 p, n, wi;
  float pdf, pdfOwn, bsdfCosine;
  int vertexClass;
  uint32_t leaf;
  float pdfGuide;
  Color throughputAfter, estimateBefore;
};
// Vertices past this many are not recorded (they only shape the guide, never the image).
constexpr int kMaxGuideRecords = 32;
}  // namespace

float PathIntegrator::misWeight(float pdfThis, float pdfOther) const {
  return settings_.mis == MisMode::Power ? powerHeuristic(pdfThis, pdfOther)
                                         : balanceHeuristic(pdfThis, pdfOther);
}

// The density of the path's own strategy (uniform or BSDF) for local direction wi at v.
float PathIntegrator::ownDirectionPdf(const Vertex& v, const Vec3& wi) const {
  if (settings_.directions == DirectionSampling::Uniform)
    return wi.z > 0 ? pdfUniformHemisphere(wi) : 0.0f;
  return v.bsdf.pdf(v.wo, wi);
}

// The density with which the path itself would have chosen local direction wi at v: its own
// strategy's, mixed with the guide's where there is one (guiding/guided_mixture.h).
float PathIntegrator::continuationPdf(const Vertex& v, const Vec3& wi) const {
  return v.guide.pdf(v.frame.toWorld(wi), ownDirectionPdf(v, wi));
}

// THE NEE RULE (lecture slides 28–29), in one place: how much of the emission that a path finds
// by itself — on `light`, along direction wi from `previous`, at pLight — is counted. (The first
// vertex after the camera has no `previous`: NEE could not have sampled its light, so it counts
// in full; radiance() passes weight 1 there.)
float PathIntegrator::emissionWeight(const Vertex& previous, const Light& light, const Vec3& wi,
                                     const Vec3& pLight) const {
  // Without NEE the path is the only way to find light: count it all.
  if (!settings_.nee) return 1.0f;
  // After a specular bounce NEE could not have sampled this light, so the path's own hit is the
  // only estimate: count it.
  if (previous.specularBounce) return 1.0f;
  // Likewise where NEE's density for this direction is 0 (a light it cannot sample from there).
  const float pdfLight =
      scene_.lightSampler().pmf(previous.ctx, light) * light.pdfLi(previous.ctx, wi, pLight);
  if (!(pdfLight > 0)) return 1.0f;
  // Otherwise NEE at `previous` already counted this light…
  if (settings_.mis == MisMode::None) return 0.0f;
  // …unless MIS shares it between both strategies by their pdfs for this same direction.
  return misWeight(previous.directionPdf, pdfLight);
}

// NEE's light sample: a point on the light the light sampler picks, its density, and the factor
// its contribution is scaled by (1/density; RIS's contribution weight W, integrators/ris.h).
std::optional<PathIntegrator::LightSample> PathIntegrator::sampleLight(const Vertex& v,
                                                                       uint64_t uPick,
                                                                       Point2 uLight) const {
  if (settings_.lightSelect == kRisLightSelect) {
    auto target = [&](const Light&, const LightLiSample& s) {
      const Vec3 wi = v.frame.toLocal(s.wi);
      if (!v.leavesAsSampled(wi, s.wi)) return 0.0f;
      return luminance(v.bsdf.eval(v.wo, wi) * s.L) * std::fabs(wi.z);
    };
    const std::optional<RisChoice> c =
        resampleLight(scene_.lightSampler(), v.ctx, uPick, uLight, settings_.risCandidates,
                      settings_.risWeight, target);
    if (!c) return std::nullopt;
    return LightSample{c->sample, c->sourcePdf, c->contributionWeight};
  }
  const std::optional<SampledLight> picked = scene_.lightSampler().sample(v.ctx, uPick);
  if (!picked) return std::nullopt;
  const std::optional<LightLiSample> ls = picked->light->sampleLi(v.ctx, uLight);
  if (!ls) return std::nullopt;
  const float pdf = picked->pmf * ls->pdf;
  return LightSample{*ls, pdf, 1 / pdf};
}

// Next event estimation: one shadow ray to a point on one light.
Color PathIntegrator::sampleDirectLight(const Vertex& v, uint64_t uPick, Point2 uLight,
                                        PathCounters& counters) const {
  const std::optional<LightSample> sampled = sampleLight(v, uPick, uLight);
  if (!sampled || isBlack(sampled->li.L)) return Color(0.0f);
  const LightLiSample* ls = &sampled->li;

  const Vec3 wi = v.frame.toLocal(ls->wi);
  if (!v.leavesAsSampled(wi, ls->wi)) return Color(0.0f);
  const Color f = v.bsdf.eval(v.wo, wi);
  if (isBlack(f)) return Color(0.0f);
  const Vec3 origin = v.hit.spawnOrigin(ls->wi);
  Ray shadow{origin, ls->wi};
  if (!ls->infinite) shadow.tMax = length(ls->pLight - origin) * (1 - kShadowEpsilon);
  shadow.time = v.hit.time;
  ++counters.rays;
  ++counters.shadowRays;
  if (scene_.occluded(shadow)) return Color(0.0f);
  const Color absorption = v.absorptionTowards(wi);
  const Color transmittance =
      isBlack(absorption) ? Color(1.0f) : beerLambertTransmittance(absorption, shadow.tMax);

  // A delta light's direction has density 0 under the BSDF: NEE is its only strategy.
  const float weight = settings_.mis == MisMode::None || ls->delta
                           ? 1.0f
                           : misWeight(sampled->pdf, continuationPdf(v, wi));
  return f * ls->L * transmittance * (std::fabs(wi.z) * weight * sampled->scale);
}

// The lecture's iterative form: throughput T and estimate E, one vertex per iteration.
template <PixelSampler S>
Color PathIntegrator::radiance(const S& sampler, Point2i pixel, PathCounters& counters,
                               std::vector<TraceVertex>* trace) const {
  Ray ray = scene_.camera().generateRay(pixel, cameraSample(sampler));
  Color throughput(1.0f), estimate(0.0f);
  // Π η² over the refractions so far: throughput · etaScale is the throughput without the 1/η²
  // radiance compression, which Russian roulette must not mistake for lost energy (pbrt-v4).
  float etaScale = 1.0f;
  // Two hit and vertex slots used in turn (no copy per bounce); `previous` is null at the camera.
  SurfaceInteraction hits[2];
  std::optional<Vertex> slots[2];
  const Vertex* previous = nullptr;
  Color absorption(0.0f);  // σ_a of the medium the ray travels in (materials/material.h)
  // One buffer per thread: as a local array its zero-initialised members cost every path, guided
  // or not, 2.7 kB of stores.
  thread_local GuideRecord records[kMaxGuideRecords];
  int recordCount = 0;
  auto addEmission = [&](const Light& light, const Color& Le, const Vec3& pLight,
                         TraceVertex* record) {
    const float w = previous ? emissionWeight(*previous, light, ray.direction, pLight) : 1.0f;
    estimate += throughput * Le * w;
    if (record) {
      record->emissionAdded = throughput * Le * w;
      record->emissionWeight = w;
    }
  };
  for (int depth = 0;; ++depth) {
    SurfaceInteraction& hit = hits[depth & 1];
    ++counters.rays;
    const bool found = scene_.intersect(ray, hit);
    // Beer–Lambert along the segment; a ray that escapes from inside a medium travels forever.
    if (!isBlack(absorption))
      throughput *= beerLambertTransmittance(
          absorption, found ? length(hit.p - ray.origin) : std::numeric_limits<float>::infinity());

    TraceVertex* record = nullptr;
    if (trace) {
      trace->push_back(TraceVertex{depth, found ? hit.p : ray.direction,
                                   found ? hit.material->name : "(environment)",
                                   found ? hit.frontFace : true, Color(0.0f), 1.0f, Color(0.0f),
                                   0.0f, false, 1.0f, throughput});
      record = &trace->back();
    }

    // Emission found by the path itself: the sky it escaped to, or the emitter it hit.
    if (!found) {
      for (const Light* light : scene_.infiniteLights())
        addEmission(*light, light->Le(ray), {}, record);
      break;
    }
    if (hit.areaLight)
      addEmission(*hit.areaLight, hit.areaLight->L(hit.ng, hit.uv, -ray.direction), hit.p, record);
    if (depth == settings_.maxDepth) break;

    const dims::Bounce dim = dims::bounce(depth);
    Vertex& v =
        slots[depth & 1].emplace(hit, -ray.direction, scene_.scene().textures, settings_.nee);
    v.arrivalAbsorption = absorption;

    // Where path guiding has learned something, the continuation mixes with it (below): NEE's MIS
    // weight must see the mixture's density too.
    if (guide_ && !v.bsdf.isSpecular()) {
      v.guideClass = hit.material->glossyLobeAlpha(v.wo.z) ? 1 : 0;
      v.guideLeaf = guide_->leafIndexAt(hit.p, v.frame.n);
      const SdTree::Leaf& leaf = guide_->leaf(v.guideLeaf);
      v.guide = GuideMixture(&leaf.sampling, settings_.guideSelection == GuideSelection::Half
                                                 ? 0.5f
                                                 : leaf.selection.alpha(v.guideClass));
    }

    // Next event estimation at every non-specular vertex that reflects something (its dimensions
    // are reserved either way, so skipping it changes no other sample). Where the BSDF is 0 in
    // every direction (a black diffuse: many-lights' emitter quads) NEE can only add 0 ·
    // throughput = 0 (the throughput is finite; f is tested black before any shadow ray), so the
    // light pick and sampleLi it would spend are saved and the image is the same to the bit
    // (tested in path_integrator_test.cpp).
    if (settings_.nee && !v.bsdf.isSpecular() && !v.bsdf.reflectsNothing()) {
      const Color direct = throughput * sampleDirectLight(v, sampler.getBits(dim.lightPick),
                                                          sampler.get2D(dim.lightPoint), counters);
      estimate += direct;
      if (record) record->directLight = direct;
    }

    // Continue the path: the guide's direction with probability α (where there is a guide), else
    // the path's own; either way weighted by the mixture's density (guiding/guided_mixture.h).
    const Point2 uDirection = sampler.get2D(dim.bsdfDirection);
    float uLobe = sampler.get1D(dim.bsdfLobe);
    Vec3 wi, wiWorld;
    float ownPdf, bsdfCosine;  // the own strategy's density and f |cos θ| along wi (training's)
    if (v.guide.picksGuide(uLobe)) {
      wiWorld = v.guide.guide->sample(uDirection, v.guidePdf);
      wi = v.frame.toLocal(wiWorld);
      ownPdf = ownDirectionPdf(v, wi);
      v.directionPdf = v.guide.mix(v.guidePdf, ownPdf);
      const Color f = v.bsdf.eval(v.wo, wi);
      bsdfCosine = luminance(f) * std::fabs(wi.z);
      throughput *= f * (std::fabs(wi.z) / v.directionPdf);
    } else {
      if (v.bsdf.isSpecular() || settings_.directions == DirectionSampling::Bsdf) {
        const std::optional<BsdfSample> bs = v.bsdf.sample(v.wo, uDirection, uLobe);
        if (!bs) break;
        wi = bs->wi;
        throughput *= bs->weight;
        etaScale *= bs->eta * bs->eta;
        v.specularBounce = bs->specular;
        ownPdf = bs->pdf;
        bsdfCosine = luminance(bs->weight) * ownPdf;
      } else {
        wi = sampleUniformHemisphere(uDirection);
        ownPdf = pdfUniformHemisphere(wi);
        const Color f = v.bsdf.eval(v.wo, wi);
        bsdfCosine = luminance(f) * wi.z;
        throughput *= f * (wi.z / ownPdf);
      }
      wiWorld = v.frame.toWorld(wi);
      v.directionPdf = ownPdf;
      // The own strategy's weight f cos θ / p_own, re-weighted to the mixture's density.
      if (!v.specularBounce && v.guide.guide) {
        v.guidePdf = v.guide.guide->pdf(wiWorld);
        v.directionPdf = v.guide.mix(v.guidePdf, ownPdf);
        throughput *= ownPdf / v.directionPdf;
      }
    }
    if (!v.leavesAsSampled(wi, wiWorld)) break;
    absorption = v.absorptionTowards(wi);

    if (record) {
      record->directionPdf = v.directionPdf;
      record->specular = v.specularBounce;
    }

    // Russian roulette: survive with probability q, divide by q, so E[T] is unchanged.
    if (settings_.russianRoulette && depth + 1 >= kRouletteDepth) {
      const float q = std::min(1.0f, maxComponent(throughput * etaScale));
      if (record) record->survival = q;
      if (sampler.get1D(dim.roulette) >= q) break;
      throughput = throughput / q;
    }
    if (record) record->throughput = throughput;
    if (isBlack(throughput)) break;
    if (recording_ && !v.specularBounce && recordCount < kMaxGuideRecords)
      records[recordCount++] = {hit.p,      v.frame.n,  wiWorld,      v.directionPdf,
                                ownPdf,     bsdfCosine, v.guideClass, v.guideLeaf,
                                v.guidePdf, throughput, estimate};
    ray = Ray{hit.spawnOrigin(wiWorld), wiWorld};
    ray.time = hit.time;
    previous = &v;
  }
  // Path guiding's training (Müller et al. 2017, §4): each vertex's incident radiance estimate
  // over the density its direction was drawn with, an estimate of ∫ L_i over the quadtree cell.
  for (int i = 0; i < recordCount; ++i) {
    const GuideRecord& r = records[i];
    const Color found = estimate - r.estimateBefore;
    const Color& t = r.throughputAfter;
    const Color li(t.x > 0 ? found.x / t.x : 0, t.y > 0 ? found.y / t.y : 0,
                   t.z > 0 ? found.z / t.z : 0);
    guide_->record({r.p, r.n, r.wi, double(luminance(li)), double(r.pdf), double(r.pdfOwn),
                    double(r.bsdfCosine), r.vertexClass, r.leaf, double(r.pdfGuide)});
  }
  return estimate;
}

void PathIntegrator::samplePixel(const AnySampler& sampler, Point2i pixel, uint64_t first,
                                 uint64_t last, PathCounters& counters,
                                 const std::function<void(uint64_t, const Color&)>& sink) const {
  std::visit(
      [&](const auto& prototype) {
        auto s = prototype;
        for (uint64_t i = first; i < last; ++i) {
          s.startPixelSample(pixel, i);
          sink(i, radiance(s, pixel, counters, nullptr));
        }
      },
      sampler);
}

Color PathIntegrator::replaySample(const AnySampler& sampler, Point2i pixel, uint64_t index,
                                   std::vector<TraceVertex>& trace) const {
  PathCounters counters;
  return std::visit(
      [&](const auto& prototype) {
        auto s = prototype;
        s.startPixelSample(pixel, index);
        return radiance(s, pixel, counters, &trace);
      },
      sampler);
}

}  // namespace strata
