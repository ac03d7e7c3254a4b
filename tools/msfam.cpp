// msfam — the command-line front end. Each subcommand lives in tools/cmd_*.cpp and
// registers itself (see io/cli.hpp). Exit codes: 0 success, 1 runtime failure (I/O,
// numerical), 2 usage error or bad input (bad options or parameters, an input file that
// is missing, malformed or non-physical, an output path that must not be written).
// Errors are one line on stderr.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "msfam_version.hpp"

namespace {
int run(int argc, char** argv) {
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
    std::string what = e.what();
    // CLI11 says only "A subcommand is required" for an unknown first word: name it.
    if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty())
      what = std::string("unknown subcommand '") + argv[1] + "'";
    std::cerr << "msfam: error: " << what << " (run with --help for usage)\n";
    return 2;
  } catch (const msfam::cli::UsageError& e) {
    std::cerr << "msfam: error: " << e.what() << "\n";
    return 2;
  } catch (const msfam::io::InputError& e) {
    std::cerr << "msfam: error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "msfam: error: out of memory (the run needs more memory than is available: fewer trials, disks or states)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "msfam: error: " << e.what() << "\n";
    return 1;
  }
  std::cout.flush();
  if (!std::cout) {
    std::cerr << "msfam: error: cannot write the results to stdout\n";
    return 1;
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const int code = run(argc, argv);
  if (msfam::io::hdf5_write_failed()) {
    // An HDF5 file that could not be flushed is still open inside the library, and its
    // atexit shutdown would touch it (segfault in H5F__close_cb): end without it. The
    // temporary file was removed when its writer was destroyed.
    std::cout.flush();
    std::fflush(nullptr);
    std::_Exit(code);
  }
  return code;
}
