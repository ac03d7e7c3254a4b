#!/usr/bin/env python3
"""Events of a transition map against the ends of a family map (#19 "Accuracy of events").

    compare_events.py MAP.h5 FAMILIES.h5 [--match 1e-8]

Every event of `msfam transitions` (data/schema/map.md /events) at a strain γ in (0, 1/2]
is a family end crossed forwards: the upper end of a family of the map at γ; one at γ in
[1/2, 1) is, by the mirror x → −x (docs/methods.md §1), the lower end of a family at
1 − γ. An event is matched to the family end of that side with the nearest strain among
those within --match in strain and φ_J before (`gamma_lo`/`phi_before` against
`gamma`/`phi_end`). Prints, per event type, the events, the matched ones, and the largest
|Δγ|, |Δφ_J before| and |Δφ_J after| (`phi_after` against `phi_next`: for kinks and
continuous changes both are the new network's φ_J at the event strain; for jumps both
are the packing the protocol lands on, 1e-6 past the event).
"""
import argparse
import sys

import h5py
import numpy as np

EVENT_TYPES = ("jump", "kink", "other")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map")
    ap.add_argument("families")
    ap.add_argument("--match", type=float, default=1e-8)
    a = ap.parse_args()
    with h5py.File(a.map, "r") as f:
        ev = {k: f["events"][k][()] for k in ("type", "gamma_lo", "phi_before", "phi_after", "rejammed")}
    with h5py.File(a.families, "r") as f:
        fam = f["families"]
        valid = fam["valid"][()].astype(bool)
        ends = {s: {k: fam[s][k][()][valid] for k in ("gamma", "phi_end", "phi_next", "type")} for s in ("lower", "upper")}
    rows = {}
    unmatched = []
    for k in range(len(ev["type"])):
        g = ev["gamma_lo"][k]
        if 0 < g <= 0.5:
            side, gf = "upper", g
        elif 0.5 <= g < 1:
            side, gf = "lower", 1 - g
        else:
            continue
        e = ends[side]
        dg = np.abs(e["gamma"] - gf)
        ok = (dg <= a.match) & (np.abs(e["phi_end"] - ev["phi_before"][k]) <= a.match)
        t = EVENT_TYPES[min(int(ev["type"][k]), 2)]
        r = rows.setdefault(t, {"events": 0, "matched": 0, "dg": 0.0, "before": 0.0, "after": 0.0, "after_n": 0})
        r["events"] += 1
        if not ok.any():
            unmatched.append((t, g, ev["phi_before"][k]))
            continue
        i = int(np.flatnonzero(ok)[np.argmin(dg[ok])])
        r["matched"] += 1
        r["dg"] = max(r["dg"], float(dg[i]))
        r["before"] = max(r["before"], abs(float(e["phi_end"][i] - ev["phi_before"][k])))
        if np.isfinite(e["phi_next"][i]) and e["phi_next"][i] > 0:
            r["after"] = max(r["after"], abs(float(e["phi_next"][i] - ev["phi_after"][k])))
            r["after_n"] += 1
    for t, r in rows.items():
        print(f"{t}: {r['events']} events in (0, 1), {r['matched']} matched to a family end; "
              f"max |dgamma| {r['dg']:.2e}, max |dphi_before| {r['before']:.2e}, "
              f"max |dphi_after| {r['after']:.2e} (over {r['after_n']})")
    for t, g, p in unmatched[:20]:
        print(f"unmatched {t} at gamma {g:.12f}, phi_before {p:.12f}")
    print(f"{len(unmatched)} events unmatched")
    return 0


if __name__ == "__main__":
    sys.exit(main())
