#pragma once
// Python helpers of the command line (tools/export_gsd.py, tools/draw_packing.py): where
// they are and how they run. The binary looks for a script in share/msfam beside an
// installed binary, else in the source tree; MSFAM_PYTHON overrides the interpreter
// (default /usr/bin/python3, Debian's, which has numpy, h5py, matplotlib, gsd).
#include <filesystem>
#include <string>
#include <vector>

namespace msfam::cli {

/// `name` in <prefix>/share/msfam next to the running binary if installed there, else
/// tools/`name` of the source tree; the environment variable `env_override` (if set)
/// wins.
std::filesystem::path find_script(const std::string& name, const char* env_override);

/// The interpreter: $MSFAM_PYTHON, else /usr/bin/python3, else python3 on PATH.
std::string python_interpreter();

struct ScriptResult {
  int exit_status = -1;     ///< the script's exit status; -1 if killed by a signal
  std::string last_error;   ///< last non-empty line it wrote on stderr
};

/// Runs `python script args…` with stdout discarded, stderr captured (the last line
/// kept for the one-line error). Throws std::runtime_error if the interpreter cannot
/// be started.
ScriptResult run_script(const std::filesystem::path& script, const std::vector<std::string>& args);

}  // namespace msfam::cli
