// palpad: the daemon. The foundation issue fills this in; for now it only knows its version.
#include <cstring>
#include <iostream>

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    std::cout << "palpad " << PALPA_VERSION << "\n";
    return 0;
  }
  std::cerr << "palpad: usage: palpad --version\n";
  return 2;
}
