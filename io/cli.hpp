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

/// Range of every strain the pipeline accepts (options and file contents): |γ| <= 1000.
/// Far beyond any run (maps use γ in [0, a few tens]); larger values lose the cell's
/// image arithmetic (L·n·γ must stay exact to ~1e-12) and overflow its integer images.
constexpr double kMaxAbsStrain = 1000;
/// Largest cell side accepted in files (σ_s): ~10^4 × the side of any system the
/// pipeline makes (L ≈ 1.3 √N at jamming).
constexpr double kMaxBoxLength = 1e6;
/// UsageError unless `value` (option `name`) is finite with |value| <= kMaxAbsStrain.
void check_strain(const std::string& name, double value);
/// Largest number of disks accepted (options and catalog files): far above the systems
/// the pipeline can enumerate, below sizes whose arrays would not fit in memory.
constexpr int kMaxDisks = 10000;
/// UsageError unless n (option `name`) is even and in [2, kMaxDisks].
void check_disks(const std::string& name, std::int64_t n);
/// UsageError unless `value` (option `name`) is finite (and, with positive, > 0).
void check_finite(const std::string& name, double value, bool positive = false);

/// The CLI11 check of every --seed option: a decimal integer in [0, 2^64) (CLI11 alone
/// wraps -1 and saturates 2^70 to 2^64 − 1).
CLI::Validator seed_validator();

/// The largest --threads accepted: 4 per core (more only oversubscribes the machine; the
/// OpenMP runtime crashes creating ~10^5 threads).
int max_threads();
/// The CLI11 check of every --threads option: an integer in [0, max_threads()].
CLI::Validator threads_validator();
/// --threads K (default: all cores), checked by threads_validator(). Returns the option.
CLI::Option* add_threads_option(CLI::App& app, int& threads);
/// Resolve threads: 0 means all cores. Throws UsageError outside [0, max_threads()].
int resolve_threads(int threads);

/// Root attributes every output file carries: msfam_version, command_line, stage,
/// parameters (a JSON string) and, when the stage is random, seed.
void write_provenance(io::H5Writer& out, const std::string& stage,
                      const nlohmann::json& parameters);

/// The provenance root attributes of a file written by a stage, as far as it has them:
/// the string attributes among command_line, msfam_version, msfam_git_describe, stage (in
/// that order), and `parameters` parsed (null if absent or not JSON). Throws like
/// io::H5Reader if the file cannot be opened.
struct FileProvenance {
  std::vector<std::pair<std::string, std::string>> strings;
  nlohmann::json parameters;
  [[nodiscard]] std::string get(const std::string& key) const;  ///< "" if absent
};
FileProvenance read_provenance(const std::string& path);

/// Fail early (exit 2) if an output file cannot be written: its directory must exist and
/// be writable, the path must not be a directory, a device or a FIFO, nor the same file
/// as one of `inputs` (io::check_writable_output; H5Writer checks again). Called before
/// the work starts, so a typo in -o does not cost the run.
void check_output_path(const std::string& path, const std::vector<std::string>& inputs = {});

/// Print a JSON object on stdout (one line), for --json; throws std::runtime_error (exit
/// 1) if stdout cannot take it (closed, /dev/full).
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
