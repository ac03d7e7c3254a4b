#include "io/cli.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <unistd.h>

#include <fmt/core.h>
#include <omp.h>

#include "io/h5.hpp"
#include "msfam_version.hpp"

namespace msfam::cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}
std::string& command_line_storage() {
  static std::string s;
  return s;
}
std::mutex progress_mutex;
}  // namespace

bool register_command(Command cmd) {
  registry().push_back(std::move(cmd));
  return true;
}
const std::vector<Command>& commands() { return registry(); }

const std::string& command_line() { return command_line_storage(); }
void set_command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i) s += ' ';
    s += argv[i];
  }
  command_line_storage() = s;
}

std::pair<std::int64_t, std::int64_t> parse_range(const std::string& option, const std::string& text) {
  const auto colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used_a = 0, used_b = 0;
    const std::int64_t a = std::stoll(text.substr(0, colon), &used_a);
    const std::int64_t b = std::stoll(text.substr(colon + 1), &used_b);
    if (used_a != colon || used_b != text.size() - colon - 1) throw std::invalid_argument("junk");
    if (a < 0 || b < a) throw UsageError(option + " " + text + ": need 0 <= A <= B");
    return {a, b};
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception&) {
    throw UsageError(option + " must be A:B with integers, got '" + text + "'");
  }
}

void check_strain(const std::string& name, double value) {
  if (!(std::abs(value) <= kMaxAbsStrain))
    throw UsageError(name + " must be a finite strain with |gamma| <= " + std::to_string(static_cast<int>(kMaxAbsStrain)) +
                     ", got " + fmt::format("{}", value));
}

void check_disks(const std::string& name, std::int64_t n) {
  if (n < 2 || n > kMaxDisks || n % 2 != 0)
    throw UsageError(name + " must be even and in [2, " + std::to_string(kMaxDisks) + "], got " + std::to_string(n));
}

void check_finite(const std::string& name, double value, bool positive) {
  if (!std::isfinite(value) || (positive && !(value > 0)))
    throw UsageError(name + (positive ? " must be finite and > 0" : " must be finite") + ", got " + fmt::format("{}", value));
}

CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
        errno = 0;
        if (digits) (void)std::strtoull(s.c_str(), nullptr, 10);
        if (!digits || errno == ERANGE) return "--seed must be an integer in [0, 2^64), got '" + s + "'";
        return {};
      },
      "INT in [0, 2^64)", "seed");
}

int max_threads() { return 4 * std::max(1, omp_get_num_procs()); }

CLI::Validator threads_validator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        int k = 0;
        if (!CLI::detail::lexical_cast(s, k)) return "--threads must be an integer, got '" + s + "'";
        if (k < 0 || k > max_threads())
          return "--threads must be in [0, " + std::to_string(max_threads()) + "] (0 = all cores, at most 4 per core), got " + s;
        return {};
      },
      "INT in [0, 4 x cores]", "threads");
}

CLI::Option* add_threads_option(CLI::App& app, int& threads) {
  threads = 0;
  return app.add_option("--threads", threads, "worker threads (0 = all cores, at most 4 per core)")
      ->check(threads_validator());
}

int resolve_threads(int threads) {
  if (threads < 0 || threads > max_threads())
    throw UsageError("--threads must be in [0, " + std::to_string(max_threads()) + "], got " + std::to_string(threads));
  return threads == 0 ? omp_get_num_procs() : threads;
}

void write_provenance(io::H5Writer& out, const std::string& stage,
                      const nlohmann::json& parameters) {
  out.attr("/", "msfam_version", std::string(MSFAM_VERSION));
  out.attr("/", "msfam_git_describe", std::string(MSFAM_GIT_DESCRIBE));
  out.attr("/", "command_line", command_line());
  out.attr("/", "stage", stage);
  // replace: a non-UTF-8 file name in the parameters becomes U+FFFD instead of throwing.
  out.attr("/", "parameters", parameters.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  if (parameters.contains("seed"))
    out.attr("/", "seed", parameters.at("seed").get<std::int64_t>());
}

FileProvenance read_provenance(const std::string& path) {
  const io::H5Reader in(path);
  FileProvenance p;
  for (const char* key : {"command_line", "msfam_version", "msfam_git_describe", "stage"})
    if (in.has_attr("/", key)) p.strings.emplace_back(key, in.attr_string("/", key));
  if (in.has_attr("/", "parameters")) p.parameters = nlohmann::json::parse(in.attr_string("/", "parameters"), nullptr, false);
  if (p.parameters.is_discarded()) p.parameters = nullptr;
  return p;
}

std::string FileProvenance::get(const std::string& key) const {
  for (const auto& [k, v] : strings)
    if (k == key) return v;
  return "";
}

void check_output_path(const std::string& path, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (path.empty()) throw UsageError("an output file (-o) is required");
  std::error_code ec;
  for (const auto& in : inputs)
    if (fs::exists(in, ec) && fs::exists(path, ec) && fs::equivalent(in, path, ec))
      throw UsageError("output " + path + " is the input file " + in + "; refusing to overwrite an input (choose another -o)");
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw UsageError("output directory " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw UsageError("output directory " + dir.string() + " is not writable");
  if (fs::is_directory(p)) throw UsageError("output " + path + " is a directory");
  io::check_writable_output(path);
}

void print_json(const nlohmann::json& j) {
  // error_handler::replace: a non-UTF-8 string (e.g. a file name) becomes U+FFFD instead of
  // throwing json's type_error.
  std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
  if (!std::cout) throw std::runtime_error("cannot write the --json output to stdout");
}

double now_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

namespace {
double cpu_clock_seconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

double thread_cpu_seconds() { return cpu_clock_seconds(CLOCK_THREAD_CPUTIME_ID); }
double process_cpu_seconds() { return cpu_clock_seconds(CLOCK_PROCESS_CPUTIME_ID); }

Progress::Progress(std::string label, std::int64_t total)
    : label_(std::move(label)), total_(total), enabled_(::isatty(STDERR_FILENO) != 0),
      start_(now_seconds()) {}

Progress::~Progress() { finish(); }

void Progress::tick(std::int64_t n) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(progress_mutex);
  done_ += n;
  // Redraw at most ~200 times over the run.
  std::int64_t step = std::max<std::int64_t>(1, total_ / 200);
  if (done_ / step != last_drawn_ / step || done_ == total_) draw(done_);
}

void Progress::draw(std::int64_t done) {
  last_drawn_ = done;
  const int width = 30;
  double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  int filled = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  double elapsed = now_seconds() - start_;
  std::fprintf(stderr, "\r%s [%s] %lld/%lld  %.1fs", label_.c_str(), bar.c_str(),
               static_cast<long long>(done), static_cast<long long>(total_), elapsed);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::fprintf(stderr, "\n");
}

void note(const std::string& stage, const std::string& what) {
  static const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (tty) std::cerr << stage << ": " << what << "\n";
}

}  // namespace msfam::cli
