// msfam — the command-line front end. Each subcommand lives in tools/cmd_*.cpp and
// registers itself (see io/cli.hpp). Exit codes: 0 success, 1 runtime failure (I/O,
// numerical), 2 usage error or bad input (bad options or parameters, an input file that
// is missing, malformed or non-physical, an output path that must not be written).
// Errors are one line on stderr. Under mpirun (tools/mpi/mpi.hpp) every rank exits with
// the code of the lowest failing rank and only rank 0 prints, "rank R of K: " before the
// message.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>

#include "io/cli.hpp"
#include "io/files.hpp"
#include "mpi/distributed.hpp"
#include "mpi/mpi.hpp"
#include "msfam_version.hpp"

namespace {
/// Runs the command line; the status is what main reports (message without "msfam: error: ").
/// `agreed`: the failure is a RankFailure, which every rank of an MPI job already knows.
msfam::mpi::Status run(int argc, char** argv, bool& agreed) {
  msfam::cli::set_command_line(argc, argv);
  CLI::App app{"msfam — mechanically stable packings of bidisperse disks under shear"};
  app.set_version_flag("--version", std::string(MSFAM_VERSION) + " (" + MSFAM_GIT_DESCRIBE + ")");
  app.require_subcommand(1);
  for (const auto& cmd : msfam::cli::commands()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    cmd.setup(*sub);
  }
  // Under mpirun every rank runs the command line: only the distributed stages may.
  if (msfam::mpi::distributed() && argc > 1 && argv[1][0] != '-' && !msfam::mpi::distributes(argv[1]))
    return {2, std::string("msfam ") + argv[1] + " does not run over MPI ranks (" + msfam::mpi::distributed_commands() +
                   " do): run it without mpirun"};
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    if (!msfam::mpi::root()) return {0, ""};
    return {app.exit(e), ""};  // --help / --version
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    // CLI11 says only "A subcommand is required" for an unknown first word: name it.
    if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty())
      what = std::string("unknown subcommand '") + argv[1] + "'";
    return {2, what + " (run with --help for usage)"};
  } catch (const msfam::mpi::RankFailure& e) {
    agreed = true;
    return {e.exit_code, e.what()};
  } catch (...) {
    return msfam::mpi::status_of(std::current_exception());
  }
  std::cout.flush();
  if (!std::cout) return {1, "cannot write the results to stdout"};
  return {0, ""};
}
}  // namespace

int main(int argc, char** argv) {
  const msfam::mpi::Session mpi_session(&argc, &argv);  // MPI only under mpirun / srun
  bool agreed = false;
  msfam::mpi::Status status = run(argc, argv, agreed);
  status = msfam::mpi::finish(std::move(status), agreed);  // every rank: the same exit code
  if (!status.message.empty()) std::cerr << "msfam: error: " << status.message << "\n";
  const int code = status.exit_code;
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
