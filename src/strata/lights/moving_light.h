// A light that translates: `motion` from time 0 to time 1 (scene.h's motion convention). A
// translation changes neither directions, nor radiance, nor densities, so the light at time t seen
// from p is exactly the static light (at time 0) seen from p − t·motion, with its points moved by
// t·motion. Every light kind moves by this one wrapper, NEE included: a shadow ray at the path's
// time aims at where the light is at that time. power() is unchanged by a translation.
#pragma once

#include <memory>

#include "strata/lights/light.h"

namespace strata {

class MovingLight : public Light {
 public:
  MovingLight(std::unique_ptr<Light> light, const Vec3& motion)
      : Light(light->type(), light->index()), light_(std::move(light)), motion_(motion) {}

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override {
    std::optional<LightLiSample> s = light_->sampleLi(atTimeZero(ctx), u);
    if (s) s->pLight += offset(ctx.time);
    return s;
  }
  float pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3& pLight) const override {
    return light_->pdfLi(atTimeZero(ctx), wi, pLight - offset(ctx.time));
  }
  Color L(const Vec3& n, const TexCoords& uv, const Vec3& w) const override {
    return light_->L(n, uv, w);
  }
  Color Le(const Ray& ray) const override { return light_->Le(ray); }
  Color power() const override { return light_->power(); }
  // The static light's bounds swept over the motion (a translation keeps the normals).
  std::optional<LightBounds> bounds() const override {
    std::optional<LightBounds> b = light_->bounds();
    if (b) {
      b->lo = min(b->lo, b->lo + motion_);
      b->hi = max(b->hi, b->hi + motion_);
    }
    return b;
  }

 private:
  Vec3 offset(float time) const { return motion_ * time; }
  LightSampleContext atTimeZero(const LightSampleContext& ctx) const {
    LightSampleContext moved = ctx;
    moved.p = ctx.p - offset(ctx.time);
    moved.time = 0;
    return moved;
  }

  std::unique_ptr<Light> light_;
  Vec3 motion_;
};

}  // namespace strata
