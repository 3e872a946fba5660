// Portable float map: a text header "PF\nW H\n-1\n" (negative scale = little-endian) and float RGB
// rows stored bottom row first. Simple enough to need no library.
#include <cstring>
#include <string>

#include "strata/core/atomic_file.h"
#include "strata/image/image.h"

namespace strata {

void writePfm(const Image& image, const std::string& path) {
  std::string content =
      "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1\n";
  const size_t rowBytes = size_t(image.width) * 3 * sizeof(float);
  const size_t header = content.size();
  content.resize(header + rowBytes * image.height);
  for (int y = 0; y < image.height; ++y)
    std::memcpy(&content[header + size_t(image.height - 1 - y) * rowBytes],
                image.rgb.data() + size_t(y) * image.width * 3, rowBytes);
  writeFileAtomically(path, content);
}

}  // namespace strata
