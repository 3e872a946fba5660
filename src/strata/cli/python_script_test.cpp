// The plot and report scripts run as an argument vector: an output path is a name, whatever it
// holds (issue 23: `mc -o "x';touch INJECTED;'.png"` ran `touch` through a shell).
#include "strata/cli/python_script.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "strata/cli/cli.h"
#include "strata/core/error.h"
#include "tests/support/render.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

// Quotes, spaces and ';': each would end or chain a command in a shell line. The tests run in
// `dir`, where a shell would have made INJECTED.
const std::string kHostileName = "a b\"c';touch INJECTED;'";

class InDirectory {
 public:
  explicit InDirectory(const std::string& dir) : previous_(fs::current_path()) {
    fs::current_path(dir);
  }
  ~InDirectory() { fs::current_path(previous_); }

 private:
  fs::path previous_;
};

TEST(PythonScript, McPlotPathWithQuotesSpacesAndSemicolonsIsAName) {
  const std::string dir = test::makeTempDir();
  const InDirectory in(dir);
  const std::string plot = kHostileName + ".png";
  const test::CliResult r = test::runStrata({"mc", "dice", "--samples", "2000", "-o", plot});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_GT(fs::file_size(plot), 1000u);
  EXPECT_FALSE(fs::exists("INJECTED"));
}

TEST(PythonScript, StudyDirectoryWithQuotesSpacesAndSemicolonsIsAName) {
  const std::string dir = test::makeTempDir();
  const InDirectory in(dir);
  const std::string out = kHostileName + " study";
  const test::CliResult r =
      test::runStrata({"study", "cornell-box", "--size", "8", "--spp", "1", "--seeds", "1",
                       "--reference-spp", "4", "--vary", "integrator=mis", "-o", out});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_TRUE(fs::exists(out + "/report.md"));
  EXPECT_TRUE(fs::exists(out + "/index.html"));
  EXPECT_FALSE(fs::exists("INJECTED"));
}

// A failing script is reported with its exit status and the last line it wrote on stderr (not a
// guess about matplotlib), naming the output it was making.
TEST(PythonScript, AFailureReportsTheExitStatusAndTheScriptsLastErrorLine) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/fail.py",
                  "import sys\nprint('working', file=sys.stderr)\n"
                  "print('ValueError: no rows in ' + sys.argv[1], file=sys.stderr)\nsys.exit(3)\n");
  try {
    runPythonScript(dir + "/fail.py", {"x;y"}, "out.png");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "out.png: fail.py exited with status 3: ValueError: no rows in x;y");
  }
  test::writeFile(dir + "/ok.py", "import sys\nsys.exit(0)\n");
  EXPECT_NO_THROW(runPythonScript(dir + "/ok.py", {}, "out.png"));
}

// The scripts are found beside the binary (the build tree links share/strata/scripts to the
// source tree's scripts/), never by a path compiled in.
TEST(PythonScript, ScriptsAreFoundBesideTheBinary) {
  const fs::path found = scriptPath("plot-mc.py");
  EXPECT_EQ(found.parent_path().filename(), "scripts");
  EXPECT_EQ(found.parent_path().parent_path().filename(), "strata");
  try {
    scriptPath("no-such-script.py");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("share/strata/scripts"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace strata
