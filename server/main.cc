// fringe-server: the gRPC rendering service with the WDF cache.
//
// The service arrives with issue 5; this binary already links the generated
// protos and gRPC, parses its flags and reports its version.
#include <CLI/CLI.hpp>
#include <iostream>

#include "fringe/v1/fringe.pb.h"

int main(int argc, char** argv) {
  CLI::App app{"fringe-server: diffraction rendering over gRPC"};
  app.set_version_flag("--version", std::string(FRINGE_VERSION));
  std::string listen = "127.0.0.1:50051";
  app.add_option("--listen", listen, "address to listen on (loopback by default)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  fringe::v1::ServerInfo info;
  info.set_version(FRINGE_VERSION);
  std::cerr << "fringe-server " << info.version() << ": the service is not built yet (issue 5)\n";
  return 2;
}
