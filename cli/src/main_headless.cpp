// kinhaptics-headless: the command line without the GUI; the tests and scripted runs use it (it links no GUI library).
#include "kinhaptics/cli/cli.h"

int main(int argc, char** argv) { return kinhaptics::cli::RunCli(argc, argv, nullptr); }
