#include "strata/core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "strata/core/error.h"

namespace strata {

std::string temporaryPathFor(const std::string& path) {
  const std::filesystem::path target(path);
  return (target.parent_path() /
          (".strata-tmp-" + std::to_string(getpid()) + "-" + target.filename().string()))
      .string();
}

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const std::string temp = temporaryPathFor(path);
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
    errno = 0;
    std::ofstream out(temp, std::ios::binary);
    out << content;
    out.close();
    if (!out)
      throw InputError(path, "",
                       std::string("cannot write the output file") +
                           (errno ? std::string(" (") + std::strerror(errno) + ")" : ""));
  });
}

}  // namespace strata
