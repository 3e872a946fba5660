// The command line's definitions as a whole — every command and its options — for runCli and for
// another front end that takes the same switches by other names (the Python module's keywords,
// python/): it builds the same argument vector and parses it here, so its names, values, ranges
// and messages are the command line's and cannot drift from them.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "strata/cli/mc_command.h"
#include "strata/cli/merge_command.h"
#include "strata/cli/render_command.h"
#include "strata/cli/study_command.h"
#include "strata/cli/verify_command.h"
#include "strata/cli/view_command.h"

namespace strata {

// What each command's options fill in.
struct CommandArgs {
  RenderArgs render;
  McArgs mc;
  VerifyArgs verify;
  StudyArgs study;
  MergeArgs merge;
  ViewArgs view;
  std::string docsKind;
  std::string compareTest, compareReference, heatmapPath;
};

// Adds every command (render, scenes, mc, verify, study, merge, view, docs, compare) to `app`, filling `args`.
void addCommands(CLI::App& app, CommandArgs& args);

// CLI11's messages in strata's words, each naming the flag, the value and what is allowed.
// `command`: the subcommand being parsed, for the "see 'strata COMMAND --help'" hint.
std::string parseErrorText(const CLI::ParseError& e, const std::string& command);

// Parses `arguments` (the words after "strata": the command, its positionals, its options) into
// `args`; a bad one throws InputError("command line", "", the message runCli prints for it).
void parseCommandLine(const std::vector<std::string>& arguments, CommandArgs& args);

// A command's options by long name (without "--"), and whether each takes a value; the
// positionals and --help are not among them.
struct CommandOption {
  std::string name;
  bool takesValue;
};
std::vector<CommandOption> commandOptions(const std::string& command);

}  // namespace strata
