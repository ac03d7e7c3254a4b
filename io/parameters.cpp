#include "io/parameters.hpp"

namespace msfam::io {

nlohmann::json protocol_parameters(const sim::ProtocolOptions& p) {
  return {{"minimizer", sim::to_string(p.minimizer)},
          {"phi_start", p.phi_start},
          {"dphi_initial", p.dphi_initial},
          {"fast_dphi_initial", p.fast_dphi_initial},
          {"fast_bracket", p.fast_bracket},
          {"fast_dphi_max", p.fast_dphi_max},
          {"fast_near_tolerance", p.fast_near_tolerance},
          {"fast_window_fallback", p.fast_window_fallback},
          {"trial_recoveries", p.trial_recoveries},
          {"trial_nudge", p.trial_nudge},
          {"window_lo", p.window_lo},
          {"window_hi", p.window_hi},
          {"force_tolerance", p.minimize.force_tolerance},
          {"force_floor", p.minimize.force_floor},
          {"max_step", p.minimize.max_step},
          {"lm_gauss_newton", p.minimize.gauss_newton},
          {"lm_rejection_damping", p.minimize.lm_rejection_damping},
          {"cg_breakpoint_step", p.minimize.cg_breakpoint_step},
          {"cg_curvature_condition", p.minimize.cg_curvature_condition},
          {"max_iterations", p.minimize.max_iterations}};
}

nlohmann::json shear_parameters(const sim::ShearOptions& s) {
  nlohmann::json j = protocol_parameters(s.protocol);
  j.update({{"ms_threshold", s.analysis.ms_threshold},
            {"continuation", s.continuation},
            {"refine_events", s.refine_events},
            {"event_resolution", s.event_resolution},
            {"jump_displacement", s.jump_displacement},
            {"rejam_budget", s.rejam_budget},
            {"lm_max_iterations", s.lm_max_iterations},
            {"max_recoveries", s.max_recoveries},
            {"nudge", s.nudge},
            {"rattler_replacement", s.rattler_replacement},
            {"event_driven", s.event_driven},
            {"max_step", s.branch.max_step},
            {"first_step", s.branch.first_step},
            {"overshoot", s.branch.overshoot},
            {"event_tolerance", s.branch.event_tolerance},
            {"gap_horizon", s.branch.gap_horizon},
            {"jump_offset", s.jump_offset},
            {"settle", s.settle}});
  return j;
}

}  // namespace msfam::io
