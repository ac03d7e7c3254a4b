// Audit of accepted states (sim/audit.hpp): genuine packings pass, a hand-made
// hypostatic one is rejected; multi-protocol exploration bookkeeping.
#include <gtest/gtest.h>

#include <numeric>

#include "sim/audit.hpp"
#include "sim/enumerate.hpp"
#include "sim/explore.hpp"
#include "six_disks.hpp"

using namespace msfam::sim;

using msfam::sim::testing::six_disks;

TEST(Audit, EveryAcceptedSixDiskStateCarriesItsLoad) {
  const auto run = six_disks(3000, 1);
  const Potential pot(Disks::bidisperse(6), PairLaw{2.0});
  AuditSummary sum;
  for (const auto& st : run.catalog.states()) {
    const StateAudit a = audit_state(pot, st.packing);
    EXPECT_FALSE(a.rejected()) << a.reason();
    EXPECT_GE(a.excess, 0);
    EXPECT_GT(a.min_gap, 0);
    EXPECT_LT(a.balance_residual, 1e-12);
    EXPECT_GT(a.ms_margin, 1e-9);
    sum.add(a);
  }
  EXPECT_EQ(sum.states, run.catalog.distinct_polarized());
  EXPECT_EQ(sum.hypostatic + sum.unbalanced, 0);
  EXPECT_EQ(sum.isostatic + sum.hyperstatic, sum.states);
}

// A hand-made hypostatic state: a genuine isostatic packing with one backbone contact
// taken out of its network (as if the stop had missed it). Fewer than 2N' − 1 contacts
// cannot carry a pressure: the audit rejects it, and says why.
TEST(Audit, RejectsAHandMadeHypostaticState) {
  const auto run = six_disks(500, 1);
  const Potential pot(Disks::bidisperse(6), PairLaw{2.0});
  const Packing* iso = nullptr;
  for (const auto& st : run.catalog.states())
    if (static_cast<int>(st.packing.contacts.size()) == 2 * st.packing.backbone_size - 1) iso = &st.packing;
  ASSERT_NE(iso, nullptr);
  ASSERT_FALSE(audit_state(pot, *iso).rejected());
  Packing p = *iso;
  p.contacts.erase(p.contacts.begin());
  const StateAudit a = audit_state(pot, p);
  EXPECT_TRUE(a.hypostatic);
  EXPECT_EQ(a.excess, -1);
  EXPECT_TRUE(a.rejected());
  EXPECT_NE(a.reason().find("hypostatic"), std::string::npos);
  // The missing contact is a non-contact pair image at zero gap now.
  EXPECT_LT(std::abs(a.min_gap), 1e-9);
  EXPECT_TRUE(a.near_gap);
}

TEST(Explore, SeveralProtocolsKeepPerProtocolHitsAndAreThreadIndependent) {
  const Potential pot(Disks::bidisperse(6), PairLaw{2.0});
  std::vector<ExploreProtocol> protocols{{"fast", ProtocolOptions::named("fast"), 10, MoveKind::Kick, {}},
                                         {"reference", ProtocolOptions::named("reference"), 3, MoveKind::Kick, {}}};
  ExploreOptions e;
  e.max_rounds = 2;
  e.until_complete = 1e-9;  // two full rounds
  auto run1 = six_disks(300, 3);
  auto run2 = run1;
  e.threads = 1;
  const ExploreResult x1 = explore(run1, pot, protocols, {}, e);
  e.threads = 2;
  const ExploreResult x2 = explore(run2, pot, protocols, {}, e);
  ASSERT_EQ(x1.protocol_hits.size(), 2u);
  EXPECT_EQ(x1.protocol_hits, x2.protocol_hits);
  EXPECT_EQ(x1.found_by_protocol, x2.found_by_protocol);
  for (std::size_t s = 0; s < x1.hits.size(); ++s) EXPECT_EQ(x1.hits[s], x1.protocol_hits[0][s] + x1.protocol_hits[1][s]);
  for (std::size_t q = 0; q < 2; ++q) {
    std::int64_t kicks = 0, ms = 0;
    for (const auto& r : x1.rounds) {
      kicks += r.protocol_kicks[q];
      ms += r.protocol_ms_packings[q];
    }
    EXPECT_GT(kicks, 0);
    EXPECT_EQ(kicks % protocols[q].kicks, 0);
    EXPECT_EQ(ms, std::accumulate(x1.protocol_hits[q].begin(), x1.protocol_hits[q].end(), std::int64_t{0}));
    EXPECT_GT(ms, 0);
  }
  // The stop rule counts, per protocol, every class it reached at most once: not closed
  // after 2 short rounds, and each protocol's estimate is recorded.
  EXPECT_FALSE(x1.closed);
  EXPECT_EQ(x1.rounds.back().protocol_unseen_mass.size(), 2u);
}
