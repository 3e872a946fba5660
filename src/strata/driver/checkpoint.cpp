#include "strata/driver/checkpoint.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <variant>

#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/core/hash.h"
#include "strata/samplers/registry.h"

namespace strata {

namespace {

constexpr char kMagic[8] = {'S', 'T', 'R', 'A', 'T', 'A', 'C', '1'};

struct Header {
  char magic[8];
  uint64_t fingerprint;
  uint64_t width, height;
};

}  // namespace

uint64_t renderFingerprint(const Scene& scene, const Settings& settings) {
  uint64_t h = hashCombine(0x5354524154414650ull, scene.contentHash);
  for (const SettingValue& setting : describeSettings(settings)) {
    // The target spp may grow on resume — unless the sampler's numbers depend on it.
    if (setting.name == "spp" && !samplerNeedsFixedSpp(settings.sampler)) continue;
    h = hashCombine(h, hashBytes(setting.name));
    h = hashCombine(h, std::visit(
                           [](const auto& v) {
                             if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>)
                               return hashBytes(v);
                             else
                               return uint64_t(v);
                           },
                           setting.value));
  }
  return h;
}

void saveCheckpoint(const std::string& path, const Film& film, uint64_t fingerprint) {
  Header header;
  std::memcpy(header.magic, kMagic, sizeof kMagic);
  header.fingerprint = fingerprint;
  header.width = uint64_t(film.width());
  header.height = uint64_t(film.height());
  std::string content(sizeof header + film.pixels().size() * sizeof(PixelStats), '\0');
  std::memcpy(content.data(), &header, sizeof header);
  std::memcpy(content.data() + sizeof header, film.pixels().data(),
              film.pixels().size() * sizeof(PixelStats));
  writeFileAtomically(path, content);
}

void loadCheckpoint(const std::string& path, Film& film, uint64_t fingerprint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the checkpoint");
  Header header;
  if (!in.read(reinterpret_cast<char*>(&header), sizeof header) ||
      std::memcmp(header.magic, kMagic, sizeof kMagic) != 0)
    throw InputError(path, "", "not a strata checkpoint");
  if (header.fingerprint != fingerprint || header.width != uint64_t(film.width()) ||
      header.height != uint64_t(film.height()))
    throw InputError(path, "",
                     "the checkpoint belongs to a different render (scene, camera, film size, seed "
                     "or integrator settings differ); refusing to resume");
  std::vector<PixelStats>& pixels = film.pixels();
  if (!in.read(reinterpret_cast<char*>(pixels.data()),
               std::streamsize(pixels.size() * sizeof(PixelStats))) ||
      in.peek() != std::char_traits<char>::eof())
    throw InputError(path, "", "the checkpoint is truncated or damaged");
}

}  // namespace strata
