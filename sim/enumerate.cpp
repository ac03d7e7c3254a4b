#include "sim/enumerate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <omp.h>

namespace msfam::sim {

EnumerationResult enumerate(const EnumerationOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  CatalogOptions catalog_options = opt.catalog;
  catalog_options.ms_threshold = opt.analysis.ms_threshold;  // flag packings near it
  EnumerationResult out{Catalog(catalog_options), {}, 0, 0, false};
  const Potential pot(Disks::bidisperse(opt.n), PairLaw{opt.alpha});
  const std::int64_t total = std::max<std::int64_t>(0, opt.trial_end - opt.trial_begin);
  out.trials.reserve(static_cast<std::size_t>(total));
  // Blocks bound memory (a block's packings are held until inserted) while keeping
  // every thread busy.
  const std::int64_t block = std::max<std::int64_t>(256, 64 * opt.threads);
  std::vector<Packing> packings;
  const std::int64_t interval = std::max<std::int64_t>(1, opt.check_interval);
  for (std::int64_t b0 = opt.trial_begin; b0 < opt.trial_end && !out.complete; b0 += block) {
    const std::int64_t b1 = std::min(opt.trial_end, b0 + block);
    packings.assign(static_cast<std::size_t>(b1 - b0), Packing{});
#pragma omp parallel for schedule(dynamic, 8) num_threads(opt.threads)
    for (std::int64_t t = b0; t < b1; ++t) {
      packings[static_cast<std::size_t>(t - b0)] =
          run_trial(pot, opt.gamma, opt.protocol, opt.seed, t, opt.analysis);
      if (opt.progress) opt.progress(1);
    }
    for (std::int64_t t = b0; t < b1; ++t) {
      Packing& p = packings[static_cast<std::size_t>(t - b0)];
      TrialRecord rec;
      rec.trial = t;
      rec.minimizations = p.minimizations;
      rec.evaluations = p.evaluations;
      rec.hessian_evaluations = p.hessian_evaluations;
      rec.recoveries = p.recoveries;
      rec.phi_bias = std::numeric_limits<double>::quiet_NaN();
      if (p.mechanically_stable) {
        rec.phi_bias = p.phi_protocol - p.phi_j;
        rec.state = out.catalog.add(std::move(p), t);
        ++out.ms_packings;
      }
      out.trials.push_back(rec);
      // The estimate f1/n resolves masses down to 1/n only (f1 = 0 early on says nothing),
      // so the stop also needs n ≥ 1/until_complete MS packings.
      if (opt.until_complete > 0 && (t + 1 - opt.trial_begin) % interval == 0 &&
          static_cast<double>(out.ms_packings) * opt.until_complete >= 1.0 &&
          state_richness(out.catalog).unseen_mass < opt.until_complete) {
        out.complete = true;
        break;
      }
    }
  }
  const std::vector<int> remap = out.catalog.finalize();
  for (auto& r : out.trials)
    if (r.state >= 0) r.state = remap[static_cast<std::size_t>(r.state)];
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

Richness state_richness(const Catalog& catalog) {
  std::vector<std::int64_t> counts;
  counts.reserve(catalog.states().size());
  for (const auto& s : catalog.states()) counts.push_back(s.count);
  return richness(counts);
}

Richness class_richness(const Catalog& catalog) {
  std::vector<std::int64_t> counts;
  counts.reserve(catalog.classes().size());
  for (const auto& c : catalog.classes()) counts.push_back(c.count);
  return richness(counts);
}

std::vector<RichnessPoint> richness_curve(const EnumerationResult& run, std::int64_t interval) {
  interval = std::max<std::int64_t>(1, interval);
  const auto& states = run.catalog.states();
  std::vector<std::int64_t> state_count(states.size(), 0), class_count(run.catalog.classes().size(), 0);
  std::vector<RichnessPoint> curve;
  std::int64_t ms = 0;
  for (std::size_t k = 0; k < run.trials.size(); ++k) {
    const int s = run.trials[k].state;
    if (s >= 0) {
      ++ms;
      ++state_count[static_cast<std::size_t>(s)];
      ++class_count[static_cast<std::size_t>(states[static_cast<std::size_t>(s)].class_id)];
    }
    const auto done = static_cast<std::int64_t>(k + 1);
    if (done % interval == 0 || k + 1 == run.trials.size())
      curve.push_back({done, ms, richness(state_count), richness(class_count)});
  }
  return curve;
}

EnumerationResult merge(std::vector<EnumerationResult> slices, const CatalogOptions& opt) {
  struct Item {
    std::size_t slice;
    int state;
    std::int64_t first_trial;
  };
  std::vector<Item> items;
  for (std::size_t s = 0; s < slices.size(); ++s)
    for (std::size_t k = 0; k < slices[s].catalog.states().size(); ++k)
      items.push_back({s, static_cast<int>(k), slices[s].catalog.states()[k].first_trial});
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.first_trial < b.first_trial; });
  EnumerationResult out{Catalog(opt), {}, 0, 0, false};
  std::vector<std::vector<int>> slice_map(slices.size());
  for (std::size_t s = 0; s < slices.size(); ++s)
    slice_map[s].assign(slices[s].catalog.states().size(), -1);
  for (const Item& it : items) {
    const CatalogState& st = slices[it.slice].catalog.states()[static_cast<std::size_t>(it.state)];
    slice_map[it.slice][static_cast<std::size_t>(it.state)] =
        out.catalog.add(st.packing, st.first_trial, st.count);
  }
  const std::vector<int> remap = out.catalog.finalize();
  for (std::size_t s = 0; s < slices.size(); ++s) {
    out.seconds += slices[s].seconds;
    out.ms_packings += slices[s].ms_packings;
    for (TrialRecord r : slices[s].trials) {
      if (r.state >= 0)
        r.state = remap[static_cast<std::size_t>(slice_map[s][static_cast<std::size_t>(r.state)])];
      out.trials.push_back(r);
    }
  }
  std::stable_sort(out.trials.begin(), out.trials.end(),
                   [](const TrialRecord& a, const TrialRecord& b) { return a.trial < b.trial; });
  return out;
}

}  // namespace msfam::sim
