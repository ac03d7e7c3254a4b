#include "markov/sweep.hpp"

#include <chrono>
#include <cmath>

#include <fmt/core.h>

#include "markov/rng.hpp"

namespace msfam::markov {

namespace {
nlohmann::json parse_value(const std::string& s) {
  nlohmann::json v = nlohmann::json::parse(s, nullptr, false);
  if (v.is_discarded()) v = s;
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const auto pos = s.find(sep, start);
    out.push_back(s.substr(start, pos - start));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  return out;
}

bool known_key(const std::string& key) {
  for (const auto& k : TapParams::keys())
    if (key == k.name) return true;
  return false;
}
}  // namespace

SweepAxis parse_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InvalidParameter("sweep axis '" + text + "' must be KEY=v1,v2,... or KEY=lo:hi:n");
  SweepAxis ax;
  ax.key = text.substr(0, eq);
  if (!known_key(ax.key)) {
    TapParams probe;
    probe.set(ax.key, 0);  // throws the "unknown parameter" message with the known keys
  }
  const std::string rhs = text.substr(eq + 1);
  const auto range = split(rhs, ':');
  if (range.size() == 3) {
    const auto lo = parse_value(range[0]), hi = parse_value(range[1]), n = parse_value(range[2]);
    if (!lo.is_number() || !hi.is_number() || !n.is_number_integer() || n.get<long long>() < 2)
      throw InvalidParameter("sweep range '" + text + "' must be KEY=lo:hi:n with numbers lo, hi and integer n >= 2");
    const auto cnt = n.get<long long>();
    if (cnt > 100000) throw InvalidParameter("sweep range '" + text + "' has too many points");
    const double a = lo.get<double>(), b = hi.get<double>();
    const bool integers = lo.is_number_integer() && hi.is_number_integer() &&
                          (hi.get<long long>() - lo.get<long long>()) % (cnt - 1) == 0;
    for (long long i = 0; i < cnt; ++i) {
      if (integers)
        ax.values.emplace_back(lo.get<long long>() + i * (hi.get<long long>() - lo.get<long long>()) / (cnt - 1));
      else
        ax.values.emplace_back(a + (b - a) * static_cast<double>(i) / static_cast<double>(cnt - 1));
    }
  } else if (range.size() == 1) {
    for (const auto& v : split(rhs, ',')) {
      if (v.empty()) throw InvalidParameter("sweep axis '" + text + "' has an empty value");
      ax.values.push_back(parse_value(v));
    }
  } else {
    throw InvalidParameter("sweep axis '" + text + "' must be KEY=v1,v2,... or KEY=lo:hi:n");
  }
  return ax;
}

TapParams SweepSpec::run_params(std::size_t i) const {
  TapParams p = base;
  std::string where;
  for (std::size_t k = 0; k < keys.size(); ++k)
    where += fmt::format("{}{}={}", k ? ", " : "", keys[k], points[i][k].dump());
  try {
    for (std::size_t k = 0; k < keys.size(); ++k) p.set(keys[k], points[i][k]);
    if (independent_seeds) p.seed = stream_seed(base.seed, {i}) >> 11;  // < 2^53: JSON-exact
    p.validate();
  } catch (const InvalidParameter& e) {
    throw InvalidParameter(fmt::format("sweep run {} ({}): {}", i, where, e.what()));
  }
  return p;
}

SweepSpec sweep_grid(const TapParams& base, const std::vector<SweepAxis>& axes) {
  SweepSpec s;
  s.base = base;
  std::size_t total = 1;
  for (const auto& ax : axes) {
    for (const auto& k : s.keys)
      if (k == ax.key) throw InvalidParameter("sweep axis '" + ax.key + "' given twice");
    if (ax.values.empty()) throw InvalidParameter("sweep axis '" + ax.key + "' has no values");
    s.keys.push_back(ax.key);
    s.grid_shape.push_back(static_cast<std::int64_t>(ax.values.size()));
    total *= ax.values.size();
    if (total > 1000000) throw InvalidParameter("sweep has more than 10^6 runs");
  }
  s.points.resize(total);
  for (std::size_t r = 0; r < total; ++r) {
    std::size_t rem = r;
    std::vector<nlohmann::json> pt(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      pt[a] = axes[a].values[rem % axes[a].values.size()];
      rem /= axes[a].values.size();
    }
    s.points[r] = std::move(pt);
  }
  return s;
}

SweepSpec sweep_list(const TapParams& base, const nlohmann::json& list) {
  if (!list.is_array() || list.empty()) throw InvalidParameter("sweep list must be a non-empty JSON array of objects");
  SweepSpec s;
  s.base = base;
  for (const auto& [k, v] : list[0].items()) s.keys.push_back(k);
  for (std::size_t r = 0; r < list.size(); ++r) {
    const auto& obj = list[r];
    if (!obj.is_object() || obj.size() != s.keys.size())
      throw InvalidParameter(fmt::format("sweep list entry {} must be an object with the same keys as entry 0", r));
    std::vector<nlohmann::json> pt;
    for (const auto& k : s.keys) {
      if (!obj.contains(k))
        throw InvalidParameter(fmt::format("sweep list entry {} lacks key '{}' of entry 0", r, k));
      pt.push_back(obj.at(k));
    }
    s.points.push_back(std::move(pt));
  }
  return s;
}

SweepResult run_sweep(const SweepSpec& spec, int threads, const std::function<void()>& on_done) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = spec.runs();
  std::vector<TapParams> params;
  params.reserve(n);
  for (std::size_t i = 0; i < n; ++i) params.push_back(spec.run_params(i));
  // Models are built (and explicit-C column sums checked) before anything runs, too.
  std::vector<TapModel> models;
  models.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    try {
      models.emplace_back(params[i]);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter(fmt::format("sweep run {}: {}", i, e.what()));
    }
  }
  SweepResult res;
  res.metrics.resize(n);
  res.C.resize(n);
  res.seconds.resize(n);
  res.plateau_phi.resize(n);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    TapResult r = models[i].run(1);
    res.metrics[i] = r.metrics;
    res.C[i] = r.C;
    res.seconds[i] = r.seconds;
    res.plateau_phi[i] = std::move(r.plateau_phi);
    if (on_done) on_done();
  }
  res.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace msfam::markov
