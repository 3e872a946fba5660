// Where scene files come from: the disk, or the scenes embedded in the binary (built-ins).
// The loaders read every file through this, so a built-in scene and a scene on disk take exactly
// the same code path.
#pragma once

#include <map>
#include <string>

namespace strata {

class FileSource {
 public:
  virtual ~FileSource() = default;
  // The whole file; throws InputError naming the path when it cannot be read.
  virtual std::string read(const std::string& path) const = 0;
};

// DiskFileSource reads regular files only, of at most this size (scene, OBJ and MTL alike).
inline constexpr unsigned long long kMaxInputFileBytes = 1ULL << 30;  // 1 GiB

class DiskFileSource : public FileSource {
 public:
  std::string read(const std::string& path) const override;
};

// Files compiled into the binary from scenes/ (see cmake/EmbedScenes.cmake).
class EmbeddedFileSource : public FileSource {
 public:
  std::string read(const std::string& path) const override;
};

// "relative" resolved against the directory of "base" (scene files name meshes relative to
// themselves).
std::string resolveRelative(const std::string& base, const std::string& relative);

}  // namespace strata
