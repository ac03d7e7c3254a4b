#pragma once
// The options of the simulator as JSON, for the `parameters` attribute every output file
// carries (and for --resume checks): one definition per options struct, so every stage
// records the same keys for the same setting.
#include <nlohmann/json.hpp>

#include "sim/jamming.hpp"
#include "sim/shear.hpp"

namespace msfam::io {

/// Protocol name, minimizer, steps, target window and minimization tolerances.
nlohmann::json protocol_parameters(const sim::ProtocolOptions& p);

/// protocol_parameters of the re-jam protocol plus the shear stage's own settings.
nlohmann::json shear_parameters(const sim::ShearOptions& s);

}  // namespace msfam::io
