#include "strata/core/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "strata/core/error.h"

namespace strata {

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  // The extension stays last so that libraries choosing a codec by extension still see it.
  const std::string temp = (target.parent_path() / (".strata-tmp-" + std::to_string(getpid()) +
                                                    "-" + target.filename().string()))
                               .string();
  try {
    write(temp);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw InputError(path, "", "cannot write the output file (" + ec.message() + ")");
  }
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  writeAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    out << content;
    out.close();
    if (!out) throw InputError(path, "", "cannot write the output file");
  });
}

}  // namespace strata
