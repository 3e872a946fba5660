#include "strata/cli/command_docs.h"

#include <fmt/core.h>

namespace strata {

namespace {

std::vector<const CLI::App*> commands(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App*) { return true; });
}

// The options a user types (help included), without positional arguments.
std::vector<const CLI::Option*> flags(const CLI::App& command) {
  return command.get_options([](const CLI::Option* o) { return !o->get_positional(); });
}

std::vector<const CLI::Option*> positionals(const CLI::App& command) {
  return command.get_options([](const CLI::Option* o) { return o->get_positional(); });
}

std::vector<std::string> spellings(const CLI::Option& o) {
  std::vector<std::string> out;
  for (const std::string& s : o.get_snames()) out.push_back("-" + s);
  for (const std::string& l : o.get_lnames()) out.push_back("--" + l);
  return out;
}

bool takesValue(const CLI::Option& o) { return o.get_items_expected_max() > 0; }

// man(7) text: backslashes doubled, '-' as \-, and no line starting with a control character.
std::string roff(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '-')
      out += "\\-";
    else
      out += c;
  }
  if (!out.empty() && (out[0] == '.' || out[0] == '\'')) out = "\\&" + out;
  return out;
}

// Inside a zsh _arguments spec 'NAME[HELP]': brackets, colons, quotes and backslashes escaped.
std::string zshHelp(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\'')
      out += "'\\''";
    else if (c == '[' || c == ']' || c == ':' || c == '\\')
      out += std::string("\\") + c;
    else
      out += c;
  }
  return out;
}

std::string words(const std::vector<std::string>& list) {
  std::string out;
  for (const std::string& w : list) out += (out.empty() ? "" : " ") + w;
  return out;
}

}  // namespace

std::string manPage(const CLI::App& app, const std::string& version) {
  std::string out = fmt::format(".TH STRATA 1 \"\" \"{}\" \"User Commands\"\n", roff(version));
  // The description reads "strata — what it is"; NAME is "strata \- what it is".
  const std::string description = app.get_description();
  const size_t dash = description.find("— ");
  out += ".SH NAME\nstrata \\- " +
         roff(dash == std::string::npos ? description : description.substr(dash + 4)) + "\n";
  out +=
      ".SH SYNOPSIS\n.B strata\n.I COMMAND\n[\\fIOPTIONS\\fR]\n.br\n.B strata\n"
      "\\-\\-version | \\-V\n";
  out += ".SH COMMANDS\n";
  for (const CLI::App* command : commands(app)) {
    std::string synopsis = "strata " + command->get_name();
    for (const CLI::Option* p : positionals(*command)) synopsis += " " + p->get_name();
    out += ".SS " + roff(synopsis) + "\n" + roff(command->get_description()) + "\n";
    for (const CLI::Option* p : positionals(*command))
      out += ".TP\n.I " + roff(p->get_name()) + "\n" + roff(p->get_description()) + "\n";
    for (const CLI::Option* o : flags(*command)) {
      std::string names;
      for (const std::string& s : spellings(*o)) names += (names.empty() ? "" : ", ") + s;
      out += ".TP\n\\fB" + roff(names) + "\\fR" + (takesValue(*o) ? " \\fIVALUE\\fR" : "") + "\n" +
             roff(o->get_description()) + "\n";
    }
  }
  out +=
      ".SH EXIT STATUS\n0 success; 1 an internal error or a technique that failed "
      "\\fBstrata verify\\fR; 2 bad input (one line on stderr: FILE: PLACE: MESSAGE); 130 "
      "interrupted (the image of the samples so far is written).\n"
      ".SH SEE ALSO\nThe README and docs/ installed in share/doc/strata.\n";
  return out;
}

std::string bashCompletion(const CLI::App& app, const std::vector<std::string>& sceneNames) {
  std::vector<std::string> names;
  for (const CLI::App* command : commands(app)) names.push_back(command->get_name());
  std::string out =
      "# bash completion for strata, generated from its command definitions (strata docs bash)\n"
      "_strata() {\n"
      "  local cur=\"${COMP_WORDS[COMP_CWORD]}\" prev=\"${COMP_WORDS[COMP_CWORD-1]}\" opts=\"\"\n"
      "  if [ \"$COMP_CWORD\" -eq 1 ]; then\n"
      "    COMPREPLY=($(compgen -W \"" +
      words(names) +
      " --help --version\" -- \"$cur\"))\n"
      "    return\n"
      "  fi\n"
      "  case \"${COMP_WORDS[1]}\" in\n";
  for (const CLI::App* command : commands(app)) {
    std::vector<std::string> all;
    for (const CLI::Option* o : flags(*command))
      for (const std::string& s : spellings(*o)) all.push_back(s);
    out += "    " + command->get_name() + ") opts=\"" + words(all) + "\" ;;\n";
  }
  out +=
      "  esac\n"
      "  if [[ \"$cur\" == -* ]]; then\n"
      "    COMPREPLY=($(compgen -W \"$opts\" -- \"$cur\"))\n"
      "  elif [ \"${COMP_WORDS[1]}\" = render ] && [ \"$COMP_CWORD\" -eq 2 ]; then\n"
      "    COMPREPLY=($(compgen -W \"" +
      words(sceneNames) +
      "\" -- \"$cur\") $(compgen -f -- \"$cur\"))\n"
      "  else\n"
      "    COMPREPLY=($(compgen -f -- \"$cur\"))\n"
      "  fi\n"
      "}\n"
      "complete -o filenames -F _strata strata\n";
  return out;
}

std::string zshCompletion(const CLI::App& app, const std::vector<std::string>& sceneNames) {
  std::string out =
      "#compdef strata\n"
      "# zsh completion for strata, generated from its command definitions (strata docs zsh)\n"
      "_strata() {\n"
      "  local -a commands\n"
      "  commands=(\n";
  for (const CLI::App* command : commands(app))
    out +=
        "    '" + zshHelp(command->get_name()) + ":" + zshHelp(command->get_description()) + "'\n";
  out +=
      "  )\n"
      "  if (( CURRENT == 2 )); then\n"
      "    _describe command commands\n"
      "    return\n"
      "  fi\n"
      "  local command=$words[2]\n"
      "  shift words; (( CURRENT-- ))\n"
      "  case $command in\n";
  for (const CLI::App* command : commands(app)) {
    out += "    " + command->get_name() + ")\n      _arguments -s";
    for (const CLI::Option* o : flags(*command))
      for (const std::string& s : spellings(*o))
        out += " \\\n        '" + s + "[" + zshHelp(o->get_description()) + "]" +
               (takesValue(*o) ? ":value:_files" : "") + "'";
    out += command->get_name() == "render"
               ? " \\\n        '1:scene:(" + words(sceneNames) + ")' '*:file:_files'\n"
               : " \\\n        '*:file:_files'\n";
    out += "      ;;\n";
  }
  out += "  esac\n}\n_strata \"$@\"\n";
  return out;
}

}  // namespace strata
