#include "strata/image/image.h"

#include <filesystem>

#include "strata/core/error.h"

namespace strata {

void writeImage(const Image& image, const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".exr") return writeExr(image, path);
  if (ext == ".png") return writePng(image, path);
  if (ext == ".pfm") return writePfm(image, path);
  throw InputError(path, "", "unknown image format '" + ext + "' (use .exr, .png or .pfm)");
}

}  // namespace strata
