// Two quick Ctrl-C never leave a temporary file behind (issue 23: `.strata-tmp-PID-NAME.exr` was
// left in 2 of 4 tries): the second signal, arriving while the outputs are written, removes them.
#include "strata/cli/signals.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <thread>

#include "strata/cli/cli.h"
#include "tests/support/render.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

bool holdsATemporaryFile(const std::string& dir) {
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().rfind(".strata-tmp", 0) == 0) return true;
  return false;
}

TEST(Signals, ASecondSignalWhileTheOutputsAreWrittenLeavesOnlyOutputs) {
  const std::string dir = test::makeTempDir();
  pid_t pid;
  // A film large enough that writing the checkpoint (64 MiB) and the images takes a while; a
  // checkpoint after every pass, whose first file shows the signal guard is in place.
  ASSERT_EQ(
      test::spawnStrata({"render", "cornell-box", "--width", "1024", "--height", "1024", "--spp",
                         "100000", "--quiet", "-o", dir + "/a.exr", "-o", dir + "/a.png",
                         "--checkpoint", dir + "/a.ckpt", "--checkpoint-every", "0"},
                        &pid),
      0);
  int status = 0;
  const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir + "/a.ckpt") && waitpid(pid, &status, WNOHANG) == 0 &&
         std::chrono::steady_clock::now() < giveUp)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(dir + "/a.ckpt")) << "no first checkpoint";
  kill(pid, SIGINT);
  // The second signal the moment a temporary file appears: the window where it was left.
  bool sent = false;
  while (!sent && waitpid(pid, &status, WNOHANG) == 0 &&
         std::chrono::steady_clock::now() < giveUp) {
    if (holdsATemporaryFile(dir)) {
      kill(pid, SIGINT);
      sent = true;
    }
  }
  ASSERT_TRUE(sent) << "the process ended before a temporary file was seen";
  EXPECT_EQ(test::waitExitCode(pid), kExitInterrupted);
  const std::set<std::string> outputs = {"a.exr", "a.png", "a.ckpt"};
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_TRUE(outputs.count(entry.path().filename().string())) << entry.path();
}

}  // namespace
}  // namespace strata
