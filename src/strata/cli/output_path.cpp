#include "strata/cli/output_path.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "strata/core/error.h"
#include "strata/image/image.h"

namespace strata {

void checkOutputPath(const std::string& path, const std::vector<std::string>& extensions) {
  namespace fs = std::filesystem;
  const std::string ext = lowercaseExtension(path);
  if (!extensions.empty() &&
      std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) {
    std::string list;
    for (const std::string& e : extensions) list += (list.empty() ? "" : ", ") + e;
    throw InputError(path, "", "unknown output format '" + ext + "' (use " + list + ")");
  }
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError(path, "", "the output directory does not exist");
  if (fs::is_directory(path, ec)) throw InputError(path, "", "is a directory");
  // A file can be made there: a read-only or pseudo file system (/proc) refuses now, not after
  // the render.
  std::string probe = ((parent.empty() ? fs::path(".") : parent) / ".strata-probe-XXXXXX").string();
  const int fd = mkstemp(probe.data());
  if (fd < 0)
    throw InputError(
        path, "",
        std::string("cannot create a file in the output directory (") + std::strerror(errno) + ")");
  close(fd);
  unlink(probe.c_str());
}

}  // namespace strata
