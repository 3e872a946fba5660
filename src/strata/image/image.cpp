#include "strata/image/image.h"

#include <filesystem>

#include "strata/core/error.h"

namespace strata {

Image imageFromFilm(const Film& film) {
  Image image;
  image.width = film.width();
  image.height = film.height();
  image.rgb = film.meanRgb();
  image.variance = film.varianceOfMeanRgb();
  return image;
}

void writeImage(const Image& image, const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".exr") return writeExr(image, path);
  if (ext == ".png") return writePng(image, path);
  if (ext == ".pfm") return writePfm(image, path);
  throw InputError(path, "", "unknown image format '" + ext + "' (use .exr, .png or .pfm)");
}

}  // namespace strata
