// The light kinds a scene file names: the lights that are not a shape's emissive material (those
// are made from the shapes, render/render_scene.cpp). Each kind is a description, plain data the
// loaded Scene holds, with
// - `kName` (its "type" in a scene file's "lights" list), `kFields` (its fields besides "type"),
// - `static Desc read(const ParameterReader&)` (core/parameter_reader.h),
// - `make(LightContext)`: the Light it is at render time (none if it sends no light),
// - `kDelta`: no ray can hit it, so only NEE finds it (the CLI warns under reference and bsdf).
// The scene loader reads a kind by its name, RenderScene makes every light of the scene by
// make(), and docs/scene-format.md is checked against kName and kFields (light_kinds_test.cpp).
//
// Adding a light kind: its file (description and Light), one entry in LightDesc below, its test.
#pragma once

#include <memory>
#include <string_view>
#include <variant>

#include "strata/lights/environment_light.h"
#include "strata/lights/punctual_light.h"

namespace strata {

using LightDesc =
    std::variant<EnvironmentDesc, PointLightDesc, SpotLightDesc, DirectionalLightDesc>;

inline std::unique_ptr<Light> makeLight(const LightDesc& desc, const LightContext& context) {
  return std::visit([&](const auto& d) { return d.make(context); }, desc);
}
inline bool isDelta(const LightDesc& desc) {
  return std::visit([](const auto& d) { return d.kDelta; }, desc);
}
// The kind a punctual emitter is (glTF's KHR_lights_punctual gives emitters, not kinds).
inline LightDesc punctualLightDesc(const PunctualEmitter& e) {
  switch (e.kind) {
    case PunctualEmitter::Kind::Spot:
      return SpotLightDesc{{e}};
    case PunctualEmitter::Kind::Directional:
      return DirectionalLightDesc{{e}};
    case PunctualEmitter::Kind::Point:
      break;
  }
  return PointLightDesc{{e}};
}
inline std::string_view kindName(const LightDesc& desc) {
  return std::visit([](const auto& d) { return d.kName; }, desc);
}

}  // namespace strata
