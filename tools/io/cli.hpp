#pragma once
// Shared plumbing of the `msfam` subcommands: the command registry, the error types
// that map to exit codes, the options every stage has (--threads, --json), provenance
// attributes for output files, and a progress bar on stderr.
//
// Adding a subcommand: write tools/cmd_NAME.cpp with
//     static const bool registered = msfam::cli::register_command(
//         {"NAME", "one-line description", setup});
// where setup(CLI::App& sub) declares the options and sets sub.callback(...) to run it;
// then add the file to MSFAM_COMMAND_SOURCES in tools/CMakeLists.txt.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace msfam::io {
class H5Writer;
}

namespace msfam::cli {

/// Bad command-line input or parameters: one-line message, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Command {
  std::string name;
  std::string description;
  std::function<void(CLI::App&)> setup;
};

bool register_command(Command cmd);
const std::vector<Command>& commands();

/// The full command line as typed (set by main), recorded in every output file.
const std::string& command_line();
void set_command_line(int argc, char** argv);

/// Parse "A:B" (integers, 0 <= A <= B) given to `option` (e.g. "--trial-range"); a
/// UsageError names the option and the text otherwise.
std::pair<std::int64_t, std::int64_t> parse_range(const std::string& option, const std::string& text);

/// --threads K (default: all cores). Returns the option; `threads` is filled in.
CLI::Option* add_threads_option(CLI::App& app, int& threads);
/// Resolve threads: 0 means all cores. Throws UsageError for negative values.
int resolve_threads(int threads);

/// Root attributes every output file carries: msfam_version, command_line, stage,
/// parameters (a JSON string) and, when the stage is random, seed.
void write_provenance(io::H5Writer& out, const std::string& stage,
                      const nlohmann::json& parameters);

/// Fail early (UsageError, exit 2) if an output file cannot be written: its directory
/// must exist and be writable, and the path must not be a directory. Called before the
/// work starts, so a typo in -o does not cost the run.
void check_output_path(const std::string& path);

/// Print a JSON object on stdout (one line), for --json.
void print_json(const nlohmann::json& j);

/// A progress bar on stderr, drawn only when stderr is a terminal. Thread-safe tick().
class Progress {
 public:
  Progress(std::string label, std::int64_t total);
  ~Progress();
  void tick(std::int64_t n = 1);
  void finish();

 private:
  void draw(std::int64_t done);
  std::string label_;
  std::int64_t total_;
  std::int64_t done_ = 0;
  std::int64_t last_drawn_ = -1;
  bool enabled_;
  bool finished_ = false;
  double start_;
};

/// Wall-clock seconds since an arbitrary epoch (steady clock).
double now_seconds();
/// CPU seconds used by the calling thread (CLOCK_THREAD_CPUTIME_ID): a per-core rate that
/// other processes on the machine do not inflate.
double thread_cpu_seconds();
/// CPU seconds used by the whole process, all threads summed (CLOCK_PROCESS_CPUTIME_ID).
double process_cpu_seconds();

/// A progress note "STAGE: WHAT" on stderr, only when stderr is a terminal (like Progress),
/// so that a failing run prints exactly its one-line error.
void note(const std::string& stage, const std::string& what);

}  // namespace msfam::cli
