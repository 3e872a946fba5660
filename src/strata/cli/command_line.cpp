#include "strata/cli/command_line.h"

#include <fmt/core.h>

#include <regex>
#include <sstream>

#include "strata/core/error.h"
#include "strata/scene/printable.h"

namespace strata {

void addCommands(CLI::App& app, CommandArgs& args) {
  addRenderCommand(app, args.render);
  app.add_subcommand("scenes", "list the built-in scenes");
  addMcCommand(app, args.mc);
  addVerifyCommand(app, args.verify);
  addStudyCommand(app, args.study);
  addMergeCommand(app, args.merge);
  addViewCommand(app, args.view);

  app.add_subcommand("docs",
                     "print the man page (man) or a shell completion script (bash, zsh), "
                     "generated from these command definitions; make install installs them")
      ->add_option("kind", args.docsKind, "man | bash | zsh")
      ->required()
      ->check(CLI::IsMember({"man", "bash", "zsh"}));

  CLI::App* compare = app.add_subcommand(
      "compare",
      "compare an EXR with a reference EXR: MSE, relMSE = mean (t-r)^2/(r^2+0.01), per-channel "
      "mean bias and its z-score (when the test image carries a variance layer)");
  compare->add_option("test", args.compareTest, "the image under test (.exr)")->required();
  compare->add_option("reference", args.compareReference, "the reference image (.exr)")->required();
  compare->add_option("--heatmap", args.heatmapPath,
                      "write the per-pixel relMSE as a false-colour PNG (log scale 1e-4..10)");
}

// The messages CLI11 words badly (issue 23: "The following arguments were not expected: 1
// --max-depth", "abc not in range", "Check maybe value in {none->0,…} OR {0,1,2} FAILED").
std::string parseErrorText(const CLI::ParseError& e, const std::string& command) {
  const std::string what = e.what();
  std::smatch m;
  static const std::regex range(R"((\S+): Value (.*) not in range (\S+) to (\S+))");
  static const std::regex members(R"((\S+): (.*) not in \{(.*)\})");
  static const std::regex mapped(R"((\S+): Check (.*) value in \{(.*)\} OR \{.*\} FAILED)");
  static const std::regex missing(R"((\S+): \d+ required \S+ (?:in \[(.*)\] )?missing)");
  static const std::regex extras(R"(The following arguments? (?:was|were) not expected: (.*))");
  if (std::regex_match(what, m, range))
    return fmt::format("{}: must be a number from {} to {}, got '{}'", m[1].str(), m[3].str(),
                       m[4].str(), printable(m[2].str()));
  if (std::regex_match(what, m, members) || std::regex_match(what, m, mapped)) {
    std::string allowed;  // "none->0,balance->1" or "mis,nee": the names
    std::stringstream list(m[3].str());
    for (std::string item; std::getline(list, item, ',');)
      allowed += (allowed.empty() ? "" : ", ") + item.substr(0, item.find("->"));
    return fmt::format("{}: unknown value '{}' (allowed: {})", m[1].str(), printable(m[2].str()),
                       allowed);
  }
  if (std::regex_match(what, m, missing))
    return fmt::format(
        "{}: needs a value{}", m[1].str(),
        m[2].matched ? " (from " + std::regex_replace(m[2].str(), std::regex(" - "), " to ") + ")"
                     : "");
  if (std::regex_match(what, m, extras)) {
    // CLI11 lists them last first.
    std::vector<std::string> words;
    std::stringstream list(m[1].str());
    for (std::string w; list >> w;) words.insert(words.begin(), w);
    std::string text;
    for (const std::string& w : words) text += (text.empty() ? "'" : " '") + printable(w) + "'";
    return fmt::format("unexpected argument{} {} (see 'strata {}--help')",
                       words.size() > 1 ? "s" : "", text, command.empty() ? "" : command + " ");
  }
  return printable(what);
}

void parseCommandLine(const std::vector<std::string>& arguments, CommandArgs& args) {
  CLI::App app;
  addCommands(app, args);
  try {
    app.parse(std::vector<std::string>(arguments.rbegin(), arguments.rend()));  // from the back
  } catch (const CLI::ParseError& e) {
    throw InputError("command line", "", parseErrorText(e, arguments.empty() ? "" : arguments[0]));
  }
}

std::vector<CommandOption> commandOptions(const std::string& command) {
  CLI::App app;
  CommandArgs args;
  addCommands(app, args);
  std::vector<CommandOption> out;
  for (const CLI::Option* option : app.get_subcommand(command)->get_options()) {
    const std::vector<std::string>& names = option->get_lnames();
    if (names.empty() || names[0] == "help") continue;
    out.push_back({names[0], option->get_expected_max() > 0});
  }
  return out;
}

}  // namespace strata
