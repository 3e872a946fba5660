// A float RGB image with optional per-pixel variance, and its readers and writers.
// Each codec is behind its own file: exr.cpp (OpenEXR), png.cpp (stb), pfm.cpp (no library).
// Every writer writes a temporary file beside the target and renames it: never a half-written file.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "strata/image/film.h"
#include "strata/image/tone_map.h"

namespace strata {

// A metadata value: written as a typed EXR attribute (int, float or string).
using MetadataValue = std::variant<int, float, std::string>;

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;       // linear, row 0 at the top, 3 floats a pixel
  std::vector<float> variance;  // variance of each pixel's mean, same layout; may be empty
  std::map<std::string, MetadataValue> metadata;  // EXR header attributes "strata:KEY"
  std::vector<uint32_t> count;  // samples in each pixel's mean, 1 a pixel; may be empty (EXR only)
};

// A film's pixel means and the variances of those means (no metadata).
Image imageFromFilm(const Film& film);

// A path's extension in lower case (".PNG" is a PNG).
std::string lowercaseExtension(const std::string& path);

// Chooses the format by the file's extension, in any case: .exr, .png, .pfm. Throws InputError
// otherwise. `display` shapes only the PNG (tone_map.h); EXR and PFM hold the linear values.
void writeImage(const Image& image, const std::string& path, const DisplayTransform& display = {});
// Reads an EXR written by strata (or any RGB EXR); throws InputError naming the file.
Image readExr(const std::string& path);

// What a PNG of the image holds: 8-bit sRGB after `display`, 3 bytes a pixel, row 0 at the top
// (the live viewer shows these same bytes).
std::vector<uint8_t> displayBytes(const Image& image, const DisplayTransform& display = {});

void writeExr(const Image& image, const std::string& path);
void writePng(const Image& image, const std::string& path, const DisplayTransform& display = {});
void writePfm(const Image& image, const std::string& path);

}  // namespace strata
