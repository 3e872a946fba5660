#include "strata/scene/file_source.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "strata/core/error.h"
#include "strata/scene/builtin_scenes.h"

namespace strata {

std::string DiskFileSource::read(const std::string& path) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "", "no such file");
  if (fs::is_directory(path, ec)) throw InputError(path, "", "is a directory, not a file");
  // A scene may name any path: /dev/zero or /dev/urandom would be read until memory runs out,
  // a FIFO nobody writes to blocks forever. Only regular files are read, and only up to a size
  // far beyond any scene this renderer is meant for (a sparse file can claim terabytes).
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "", "is not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxInputFileBytes)
    throw InputError(path, "",
                     "is " + std::to_string(size) + " bytes, more than the limit of " +
                         std::to_string(kMaxInputFileBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the file");
  // One read into a string of the file's size: streaming into an std::ostringstream grew its
  // buffer by doubling and copied the result once more (a 36 MB OBJ: 79 MB at the peak).
  std::string content(ec ? 0 : size, '\0');
  in.read(content.data(), std::streamsize(content.size()));
  content.resize(size_t(in.gcount()));  // it may have shrunk since file_size
  std::ostringstream rest;  // and grown: what lies beyond (all of it when the size was unknown)
  rest << in.rdbuf();
  content += rest.str();
  if (in.bad()) throw InputError(path, "", "cannot read the file");
  return content;
}

std::string EmbeddedFileSource::read(const std::string& path) const {
  const std::string key = std::filesystem::path(path).lexically_normal().generic_string();
  for (const EmbeddedFile& file : embeddedSceneFiles())
    if (key == file.path) return std::string(file.content);
  throw InputError(path, "", "no such built-in file");
}

std::string resolveRelative(const std::string& base, const std::string& relative) {
  const std::filesystem::path rel(relative);
  if (rel.is_absolute()) return relative;
  return (std::filesystem::path(base).parent_path() / rel).lexically_normal().generic_string();
}

}  // namespace strata
