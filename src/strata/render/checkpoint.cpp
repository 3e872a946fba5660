#include "strata/render/checkpoint.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/core/hash.h"

namespace strata {

namespace {

constexpr char kMagic[8] = {'S', 'T', 'R', 'A', 'T', 'A', 'C', '1'};

struct Hasher {
  uint64_t h = 0x5354524154414650ull;
  void add(uint64_t v) { h = hashCombine(h, v); }
  void add(float v) { add(uint64_t(std::bit_cast<uint32_t>(v))); }
  void add(const Vec3& v) {
    add(v.x);
    add(v.y);
    add(v.z);
  }
  void add(const std::string& s) {
    add(uint64_t(s.size()));
    for (char c : s) add(uint64_t(uint8_t(c)));
  }
};

struct Header {
  char magic[8];
  uint64_t fingerprint;
  uint64_t width, height;
};

}  // namespace

uint64_t renderFingerprint(const Scene& scene, const IntegratorSettings& settings) {
  Hasher h;
  h.add(scene.camera.position);
  h.add(scene.camera.lookAt);
  h.add(scene.camera.up);
  h.add(scene.camera.fovYDegrees);
  h.add(uint64_t(scene.settings.width));
  h.add(uint64_t(scene.settings.height));
  h.add(scene.settings.seed);
  for (const Material& m : scene.materials) {
    h.add(m.name);
    h.add(uint64_t(m.type));
    h.add(m.albedo);
    h.add(m.reflectance);
    h.add(m.ior);
    h.add(m.roughness);
    h.add(m.emission);
  }
  for (const Vec3& p : scene.mesh.positions) h.add(p);
  for (const auto& t : scene.mesh.triangles)
    for (uint32_t i : t) h.add(uint64_t(i));
  for (uint32_t m : scene.mesh.materialIds) h.add(uint64_t(m));
  for (const Sphere& s : scene.spheres) {
    h.add(s.center);
    h.add(s.radius);
    h.add(uint64_t(s.materialId));
  }
  h.add(uint64_t(settings.maxDepth));
  h.add(uint64_t(settings.directions));
  h.add(uint64_t(settings.nextEventEstimation));
  h.add(uint64_t(settings.mis));
  h.add(uint64_t(settings.lightSelection));
  h.add(uint64_t(settings.triangleSampling));
  h.add(uint64_t(settings.russianRoulette));
  h.add(settings.misWeightScaleForTests);
  return h.h;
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
