#include "strata/cli/output_path.h"

#include <algorithm>
#include <filesystem>

#include "strata/core/error.h"

namespace strata {

void checkOutputPath(const std::string& path, const std::vector<std::string>& extensions) {
  namespace fs = std::filesystem;
  const std::string ext = fs::path(path).extension().string();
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
}

}  // namespace strata
