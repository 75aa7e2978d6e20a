// fringe: the thin command-line client of fringe-server.
//
// The render, rays, wdf, cache and health commands arrive with the gRPC
// service; until then the binary builds, reports its version and says so.
#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"fringe: render diffraction and interference through a fringe-server"};
  app.set_version_flag("--version", std::string(FRINGE_VERSION));
  app.require_subcommand(0, 1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::cout << app.help();
  std::cerr
      << "fringe: no server commands yet; see README.md (fringe-demo runs the core locally)\n";
  return 2;
}
