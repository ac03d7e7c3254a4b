// msfam draw --catalog CAT.h5 --index I [--second J | --map MAP.h5] -o OUT.png|svg|pdf
// msfam draw --trajectory TRAJ.h5 --frame F | --event E -o OUT.png|svg|pdf
//
// A picture of a packing: disks by species, the sheared cell with its periodic images,
// backbone contacts of width ∝ force, rattlers hatched; for a shear event the frames
// before and after with the contacts lost and gained highlighted, for a map transition
// the state and its destination. Drawn by tools/draw_packing.py (matplotlib; its
// docstring says how contacts of frames are found); this command checks the options,
// runs the script and maps its exit status (2 bad input, else 1) to ours.
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "script.hpp"
#include "msfam_version.hpp"

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string catalog, map, trajectory, output;
  std::optional<std::int64_t> index, second, frame, event;
  double margin = 0.35;
  int dpi = 150;
  bool json = false;
};

void require_file(const std::string& path, const char* what) {
  if (!path.empty() && !fs::is_regular_file(path))
    throw msfam::cli::UsageError(fmt::format("{} {} does not exist", what, path));
}

void run(const Options& opt) {
  const std::string ext = fs::path(opt.output).extension().string();
  if (ext != ".png" && ext != ".svg" && ext != ".pdf")
    throw msfam::cli::UsageError("-o " + opt.output + ": the file name must end in .png, .svg or .pdf");
  if (opt.trajectory.empty() == opt.catalog.empty())
    throw msfam::cli::UsageError("give either --catalog CAT.h5 --index I or --trajectory TRAJ.h5 --frame F|--event E");
  if (!opt.catalog.empty() && !opt.index)
    throw msfam::cli::UsageError("--catalog needs --index I");
  if (!opt.trajectory.empty() && opt.frame.has_value() == opt.event.has_value())
    throw msfam::cli::UsageError("--trajectory needs exactly one of --frame F, --event E");
  require_file(opt.catalog, "catalog");
  require_file(opt.map, "map");
  require_file(opt.trajectory, "trajectory");
  msfam::cli::check_output_path(opt.output);
  const double t0 = msfam::cli::now_seconds();
  std::vector<std::string> args = {"-o", opt.output, "--margin", fmt::format("{}", opt.margin),
                                   "--dpi", std::to_string(opt.dpi)};
  auto add = [&](const char* flag, const std::string& v) {
    if (!v.empty()) args.insert(args.end(), {flag, v});
  };
  auto add_int = [&](const char* flag, const std::optional<std::int64_t>& v) {
    if (v) args.insert(args.end(), {flag, std::to_string(*v)});
  };
  add("--catalog", opt.catalog);
  add("--map", opt.map);
  add("--trajectory", opt.trajectory);
  add_int("--index", opt.index);
  add_int("--second", opt.second);
  add_int("--frame", opt.frame);
  add_int("--event", opt.event);
  const auto script = msfam::cli::find_script("draw_packing.py", "MSFAM_DRAW_PACKING");
  const auto res = msfam::cli::run_script(script, args);
  // The script prints "draw_packing.py: error: …"; keep the message after that prefix.
  std::string msg = res.last_error;
  if (const auto p = msg.find("error: "); p != std::string::npos) msg = msg.substr(p + 7);
  if (res.exit_status == 2) throw msfam::cli::UsageError(msg);
  if (res.exit_status != 0)
    throw std::runtime_error("draw (" + script.string() + ") failed: " + (msg.empty() ? "no message" : msg));
  if (opt.json)
    msfam::cli::print_json({{"stage", "draw"},
                            {"version", MSFAM_VERSION},
                            {"output", opt.output},
                            {"catalog", opt.catalog},
                            {"map", opt.map},
                            {"trajectory", opt.trajectory},
                            {"seconds", msfam::cli::now_seconds() - t0}});
}

void setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--catalog", opt->catalog, "catalog file (enumerate / merge / explore / catalog)");
  sub.add_option("--index", opt->index, "catalog state (row of /packings, 0-based)");
  sub.add_option("--second", opt->second, "a second catalog state drawn beside --index");
  sub.add_option("--map", opt->map, "transition map made from --catalog: draw --index and its destination")
      ->excludes(sub.get_option("--second"));
  sub.add_option("--trajectory", opt->trajectory, "shear trajectory (msfam shear)")
      ->excludes(sub.get_option("--catalog"));
  sub.add_option("--frame", opt->frame, "row of the trajectory's /frames");
  sub.add_option("--event", opt->event, "row of the trajectory's /events (needs frames at steps k-1 and k)");
  sub.add_option("-o,--output", opt->output, "image file: .png, .svg or .pdf")->required();
  sub.add_option("--margin", opt->margin, "periodic images shown this fraction of L beyond the cell")
      ->default_val(0.35)->check(CLI::Range(0.0, 2.0));
  sub.add_option("--dpi", opt->dpi, "resolution of a PNG")->default_val(150)->check(CLI::Range(10, 1200));
  sub.add_flag("--json", opt->json, "print a JSON summary");
  sub.callback([opt] { run(*opt); });
}

const bool registered = msfam::cli::register_command(
    {"draw", "a picture of a catalog state, a trajectory frame, a shear event or a map transition", setup});

}  // namespace
