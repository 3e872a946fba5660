// How a kind — a material kind, a light kind — reads its parameters from a scene file, whatever
// the file's format: the kind names each field and its range, the reader finds it and refuses a
// missing or out-of-range value with one line naming the file and the place (core/error.h). The
// scene loader implements it for JSON (scene/loader.cpp). pbrt-v4's ParameterDictionary and
// Mitsuba 3's Properties play the same part: each type reads its own parameters, so a new kind
// needs no parsing code of its own outside its file.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include "strata/core/vec.h"

namespace strata {

// The limits of a scene file's values. Positions (camera, look_at, sphere centres, mesh vertices,
// lights) and radii lie within ±kMaxCoordinate: Embree refuses rays whose origin lies beyond about
// 1.8e18 (it asserts, and the process aborts), and every hit point becomes a ray origin. With
// |centre| and radius both within the limit, every surface point stays well inside Embree's range.
// Radiances, intensities and directions lie within ±kMaxSceneValue, so that their products stay
// finite in float arithmetic's double intermediates.
inline constexpr double kMaxCoordinate = 1e17;
inline constexpr double kMaxSceneValue = 1e30;

// A file a field names, resolved relative to the scene file, and its bytes.
struct NamedFile {
  std::string path;
  std::string bytes;
};

class ParameterReader {
 public:
  virtual ~ParameterReader() = default;
  virtual bool has(std::string_view field) const = 0;
  // Each component in [min, max].
  virtual Color color(std::string_view field, float min, float max) const = 0;
  virtual Vec3 vector(std::string_view field, double min, double max) const = 0;
  virtual float number(std::string_view field, double min, double max) const = 0;
  // The index in `options` of the string the field holds (any other string fails).
  virtual size_t choice(std::string_view field,
                        std::initializer_list<std::string_view> options) const = 0;
  // The file the field names; `what` says what it is for the message when it cannot be read
  // ("FIELD: cannot read WHAT: PATH: why").
  virtual NamedFile file(std::string_view field, std::string_view what) const = 0;
  // A problem the kind finds with the field beyond its range (a combination of fields).
  [[noreturn]] virtual void fail(std::string_view field, const std::string& message) const = 0;
};

}  // namespace strata
