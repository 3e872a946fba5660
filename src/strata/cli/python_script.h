// The lab's plots and reports are Python scripts (scripts/*.py, matplotlib). They are found beside
// the binary, never by a path compiled in, and run as an argument vector — no shell ever sees a
// path, so a quote, a space or a ';' in an output name is just a character of the name.
//
// Where the scripts are: `<dir>/../share/strata/scripts` or `<dir>/share/strata/scripts`, <dir>
// the running binary's directory. The first is the installed layout (`<prefix>/bin/strata`,
// `<prefix>/share/strata/scripts`); the build tree holds `share/strata/scripts` as a link to the
// source tree's scripts/ (CMakeLists.txt), which strata and the test and bench binaries one folder
// below it both find.
//
// The interpreter: $STRATA_PYTHON if set, else /usr/bin/python3 (the one Debian's
// python3-matplotlib serves; a python3 earlier on the PATH, e.g. pyenv's, may lack matplotlib),
// else python3 from the PATH.
#pragma once

#include <string>
#include <vector>

#include "strata/core/error.h"

namespace strata {

// The path of scripts/`name`; throws InputError naming the places looked in when it is in none.
std::string scriptPath(const std::string& name);

// Another place scriptPath looks in, first: the Python module's (python/strata/__init__.py), whose
// process is python3, so that the scripts are not beside /proc/self/exe.
void addScriptPlace(const std::string& directory);

// The script stopped for the user's Ctrl-C (killed by SIGINT, or its own exit 130).
struct ScriptInterrupted : InputError {
  using InputError::InputError;
};

// Runs the interpreter on `script` with `args` and waits for it. Its stdout is strata's; its
// stderr is collected, and a failure (it cannot start, it is killed, it exits non-zero) throws
// InputError(`blame`, "", …) with the exit status and the last line the script wrote on stderr —
// ScriptInterrupted when the user interrupted it.
void runPythonScript(const std::string& script, const std::vector<std::string>& args,
                     const std::string& blame);

}  // namespace strata
