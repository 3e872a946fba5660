#include "strata/driver/checkpoint.h"

#include <fmt/core.h>

#include <cstring>
#include <fstream>
#include <type_traits>
#include <variant>

#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/core/hash.h"
#include "strata/samplers/registry.h"

namespace strata {

namespace {

// Format 1 held only a hash of the settings, so a refusal could not say which one differed.
constexpr char kMagic[8] = {'S', 'T', 'R', 'A', 'T', 'A', 'C', '2'};
constexpr char kMagicFormat1[8] = {'S', 'T', 'R', 'A', 'T', 'A', 'C', '1'};
// The settings' text is a few hundred bytes; a larger length is damage, not a render.
constexpr uint64_t kMaxSettingsBytes = 1 << 20;

// Followed by `settingsBytes` of "name=value\n" lines, then the pixels.
struct Header {
  char magic[8];
  uint64_t sceneHash;
  uint64_t width, height;
  uint64_t settingsBytes;
};

std::string settingsText(const RenderIdentity& identity) {
  std::string text;
  for (const auto& [name, value] : identity.settings) text += name + "=" + value + "\n";
  return text;
}

std::vector<std::pair<std::string, std::string>> parseSettings(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> settings;
  size_t begin = 0;
  while (begin < text.size()) {
    const size_t end = text.find('\n', begin);
    const std::string line = text.substr(begin, end - begin);
    const size_t eq = line.find('=');
    settings.emplace_back(line.substr(0, eq),
                          eq == std::string::npos ? std::string() : line.substr(eq + 1));
    begin = end == std::string::npos ? text.size() : end + 1;
  }
  return settings;
}

// Why `saved` is not `wanted`: the first setting (in describeSettings() order) that differs or
// that only one of them has, else the scene files.
std::string difference(const RenderIdentity& saved, const RenderIdentity& wanted) {
  auto find = [](const RenderIdentity& identity, const std::string& name) -> const std::string* {
    for (const auto& [n, value] : identity.settings)
      if (n == name) return &value;
    return nullptr;
  };
  for (const auto& [name, value] : wanted.settings) {
    const std::string* old = find(saved, name);
    if (!old)
      return fmt::format("the checkpoint has no setting {} (this render's is {})", name, value);
    if (*old != value)
      return fmt::format("{} differs: the checkpoint's is {}, this render's is {}", name, *old,
                         value);
  }
  for (const auto& [name, value] : saved.settings)
    if (!find(wanted, name))
      return fmt::format("the checkpoint's setting {} ({}) is unknown to this render", name, value);
  return "the scene differs: its files are not the ones the checkpoint was rendered from";
}

}  // namespace

RenderIdentity renderIdentity(const Scene& scene, const Settings& settings) {
  RenderIdentity identity{scene.contentHash, {}};
  for (const SettingValue& setting : describeSettings(settings)) {
    // The target spp may grow on resume — unless the sampler's numbers depend on it.
    if (setting.name == "spp" && !samplerNeedsFixedSpp(settings.sampler)) continue;
    identity.settings.emplace_back(setting.name, std::visit(
                                                     [](const auto& v) -> std::string {
                                                       using T = std::decay_t<decltype(v)>;
                                                       if constexpr (std::is_same_v<T, std::string>)
                                                         return v;
                                                       else if constexpr (std::is_same_v<T, bool>)
                                                         return v ? "true" : "false";
                                                       else
                                                         return std::to_string(v);
                                                     },
                                                     setting.value));
  }
  return identity;
}

uint64_t renderFingerprint(const Scene& scene, const Settings& settings) {
  const RenderIdentity identity = renderIdentity(scene, settings);
  uint64_t h = hashCombine(0x5354524154414650ull, identity.sceneHash);
  for (const auto& [name, value] : identity.settings)
    h = hashCombine(hashCombine(h, hashBytes(name)), hashBytes(value));
  return h;
}

void saveCheckpoint(const std::string& path, const Film& film, const RenderIdentity& identity) {
  const std::string settings = settingsText(identity);
  Header header;
  std::memcpy(header.magic, kMagic, sizeof kMagic);
  header.sceneHash = identity.sceneHash;
  header.width = uint64_t(film.width());
  header.height = uint64_t(film.height());
  header.settingsBytes = settings.size();
  const size_t pixelBytes = film.pixels().size() * sizeof(PixelStats);
  std::string content(sizeof header + settings.size() + pixelBytes, '\0');
  std::memcpy(content.data(), &header, sizeof header);
  std::memcpy(content.data() + sizeof header, settings.data(), settings.size());
  std::memcpy(content.data() + sizeof header + settings.size(), film.pixels().data(), pixelBytes);
  writeFileAtomically(path, content);
}

void loadCheckpoint(const std::string& path, Film& film, const RenderIdentity& identity) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the checkpoint");
  Header header;
  if (!in.read(reinterpret_cast<char*>(&header.magic), sizeof header.magic))
    throw InputError(path, "", "not a strata checkpoint");
  if (std::memcmp(header.magic, kMagicFormat1, sizeof kMagicFormat1) == 0)
    throw InputError(path, "",
                     "a checkpoint of an older strata (format 1, which does not record the "
                     "render's settings): this version cannot resume it; render again");
  if (std::memcmp(header.magic, kMagic, sizeof kMagic) != 0)
    throw InputError(path, "", "not a strata checkpoint");
  std::string settings;
  if (in.read(reinterpret_cast<char*>(&header) + sizeof header.magic,
              sizeof header - sizeof header.magic) &&
      header.settingsBytes <= kMaxSettingsBytes) {
    settings.resize(header.settingsBytes);
    in.read(settings.data(), std::streamsize(settings.size()));
  }
  if (!in || header.settingsBytes > kMaxSettingsBytes)
    throw InputError(path, "", "the checkpoint is truncated or damaged");
  const RenderIdentity saved{header.sceneHash, parseSettings(settings)};
  if (saved != identity)
    throw InputError(path, "",
                     "the checkpoint belongs to a different render (" +
                         difference(saved, identity) + "); refusing to resume");
  std::vector<PixelStats>& pixels = film.pixels();
  if (header.width != uint64_t(film.width()) || header.height != uint64_t(film.height()) ||
      !in.read(reinterpret_cast<char*>(pixels.data()),
               std::streamsize(pixels.size() * sizeof(PixelStats))) ||
      in.peek() != std::char_traits<char>::eof())
    throw InputError(path, "", "the checkpoint is truncated or damaged");
}

}  // namespace strata
