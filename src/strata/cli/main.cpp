#include "strata/cli/cli.h"

int main(int argc, char** argv) { return strata::runCli(argc, argv, strata::processStartTime()); }
