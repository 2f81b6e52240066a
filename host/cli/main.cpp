// main.cpp — the kdar command line: parses arguments and hands each
// subcommand to its own file (cli/cmd_*.cpp). No rendering logic lives here.
#include <cstdio>

int main() {
    std::puts("kdar " KDAR_VERSION);
    return 0;
}
