// The man page and the completions come from the command definitions: every command and every
// render option appears in each (issue 23).
#include "strata/cli/command_docs.h"

#include <gtest/gtest.h>

#include "strata/cli/cli.h"
#include "tests/support/render.h"

namespace strata {
namespace {

TEST(CommandDocs, EveryCommandAndOptionIsInTheManPageAndTheCompletions) {
  const test::CliResult man = test::runStrata({"docs", "man"});
  const test::CliResult bash = test::runStrata({"docs", "bash"});
  const test::CliResult zsh = test::runStrata({"docs", "zsh"});
  ASSERT_EQ(man.code, kExitOk) << man.err;
  ASSERT_EQ(bash.code, kExitOk) << bash.err;
  ASSERT_EQ(zsh.code, kExitOk) << zsh.err;
  EXPECT_EQ(man.out.rfind(".TH STRATA 1", 0), 0u);
  for (const char* command : {"render", "scenes", "mc", "verify", "study", "compare", "docs", "view"}) {
    EXPECT_NE(man.out.find(std::string(".SS strata ") + command), std::string::npos) << command;
    EXPECT_NE(bash.out.find(std::string("    ") + command + ") opts="), std::string::npos)
        << command;
    EXPECT_NE(zsh.out.find(std::string("    ") + command + ")\n"), std::string::npos) << command;
  }
  for (const char* option : {"--time-budget", "--size", "--exposure", "--tone-map", "--resume",
                             "--replicates", "--light-select", "--split", "--reference"}) {
    std::string roff;
    for (const char* c = option; *c; ++c) roff += *c == '-' ? "\\-" : std::string(1, *c);
    EXPECT_NE(man.out.find("\\fB" + roff), std::string::npos) << option;
    EXPECT_NE(bash.out.find(std::string(" ") + option + " "), std::string::npos) << option;
    EXPECT_NE(zsh.out.find(std::string("'") + option + "["), std::string::npos) << option;
  }
  EXPECT_NE(bash.out.find("cornell-box"), std::string::npos) << "the built-in scenes";
  EXPECT_EQ(test::runStrata({"docs", "pdf"}).code, kExitBadInput);
}

}  // namespace
}  // namespace strata
