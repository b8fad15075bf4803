// kinhaptics-headless: the CLI without the GUI; the tests and scripted runs use it (it links no GUI library).
#include "kinhaptics/scenes/cli.h"

int main(int argc, char** argv) { return kinhaptics::scenes::RunCli(argc, argv, nullptr); }
