#include "strata/image/image.h"

#include <cctype>
#include <filesystem>

#include "strata/core/error.h"

namespace strata {

std::string lowercaseExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

Image imageFromFilm(const Film& film) {
  Image image;
  image.width = film.width();
  image.height = film.height();
  image.rgb = film.meanRgb();
  image.variance = film.varianceOfMeanRgb();
  return image;
}

void writeImage(const Image& image, const std::string& path, const DisplayTransform& display) {
  const std::string ext = lowercaseExtension(path);
  if (ext == ".exr") return writeExr(image, path);
  if (ext == ".png") return writePng(image, path, display);
  if (ext == ".pfm") return writePfm(image, path);
  throw InputError(path, "", "unknown image format '" + ext + "' (use .exr, .png or .pfm)");
}

}  // namespace strata
