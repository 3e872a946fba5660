// The man page and the bash and zsh completions, generated from the command definitions themselves
// (the CLI11 App every command adds its options to), so they can never drift from `--help`:
// `strata docs man|bash|zsh` prints them; the build writes them under build/share/ and
// `make install` installs them (CMakeLists.txt).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace strata {

// troff for man(1): NAME, SYNOPSIS, every command with its arguments and options, EXIT STATUS.
std::string manPage(const CLI::App& app, const std::string& version);

// A bash completion script (`complete -F`): the commands, each one's options, `sceneNames` for
// render's scene argument, files elsewhere.
std::string bashCompletion(const CLI::App& app, const std::vector<std::string>& sceneNames);

// A zsh completion function (#compdef strata, _arguments): the same with the options' help.
std::string zshCompletion(const CLI::App& app, const std::vector<std::string>& sceneNames);

}  // namespace strata
