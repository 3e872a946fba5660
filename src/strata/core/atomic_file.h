// Writes that are all or nothing: content goes to a temporary file beside the target, which is then
// renamed over it (rename(2) is atomic within a file system). A crash or an interrupt leaves either
// the old file or the new one, never half of one.
#pragma once

#include <functional>
#include <string>

namespace strata {

// The temporary name a write of `path` goes through: `.strata-tmp-PID-NAME` beside it (the
// extension last, for libraries that pick a codec by it). The CLI's signal handler removes it.
std::string temporaryPathFor(const std::string& path);

// Calls write(tempPath) and renames tempPath to path; removes the temporary file if write throws.
void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

// The same for a plain text or binary string.
void writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace strata
