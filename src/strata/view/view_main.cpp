// strata-view: `strata view` in a process of its own, the only one linked against SDL2. strata
// execs it with its own arguments (`strata-view view SCENE …`); runCli parses them as strata does.
#include "strata/cli/cli.h"
#include "strata/view/viewer.h"

int main(int argc, char** argv) {
  return strata::runCli(argc, argv, strata::processStartTime(), &strata::runViewer);
}
