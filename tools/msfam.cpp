// msfam — the command-line front end. Each subcommand lives in tools/cmd_*.cpp and
// registers itself (see io/cli.hpp). Exit codes: 0 success, 1 runtime failure,
// 2 usage error (bad options or parameters). Errors are one line on stderr.
#include <iostream>

#include <CLI/CLI.hpp>

#include "io/cli.hpp"
#include "msfam_version.hpp"

int main(int argc, char** argv) {
  msfam::cli::set_command_line(argc, argv);
  CLI::App app{"msfam — mechanically stable packings of bidisperse disks under shear"};
  app.set_version_flag("--version", std::string(MSFAM_VERSION) + " (" + MSFAM_GIT_DESCRIBE + ")");
  app.require_subcommand(1);
  for (const auto& cmd : msfam::cli::commands()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    cmd.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help / --version
  } catch (const CLI::ParseError& e) {
    std::cerr << "msfam: error: " << e.what() << " (run with --help for usage)\n";
    return 2;
  } catch (const msfam::cli::UsageError& e) {
    std::cerr << "msfam: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "msfam: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
