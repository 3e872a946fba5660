// Errors in user input (scene files, meshes, command-line values). The CLI turns every InputError
// into exit code 2 and the one line what(): "FILE: PLACE: MESSAGE" — the file and the place in it
// (a JSON path, an OBJ line) so the user can go straight there.
#pragma once

#include <stdexcept>
#include <string>

namespace strata {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& place, const std::string& message)
      : std::runtime_error(format(file, place, message)) {}

 private:
  static std::string format(const std::string& file, const std::string& place,
                            const std::string& message) {
    std::string out = file.empty() ? std::string("<input>") : file;
    if (!place.empty()) out += ": " + place;
    return out + ": " + message;
  }
};

}  // namespace strata
