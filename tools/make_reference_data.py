#!/usr/bin/python3
"""Write data/reference/ms_packings_gamma0.json from catalog files of `msfam enumerate`.

Usage: tools/make_reference_data.py N4_CATALOG.h5 N6_CATALOG.h5 > data/reference/ms_packings_gamma0.json

The file holds, per N, every eigenvalue class at γ = 0: its exact jamming point φ_J
(Newton-solved), backbone size N', number of backbone contacts and the number of
polarization states, plus the provenance of the catalogs it came from. The test
`Reference.GammaZeroCatalogsMatchGoldenData` re-enumerates and compares.
"""
import datetime
import json
import sys

import h5py


def classes(path):
    f = h5py.File(path, "r")
    rep = f["classes/representative"][()]
    out = []
    for c, k in enumerate(rep):
        out.append({
            "phi_j": float(f["packings/phi_j"][k]),
            "backbone_size": int(f["packings/backbone_size"][k]),
            "contacts": int(f["packings/n_contacts"][k]),
            "states": int(f["classes/states"][c]),
        })
    prov = {a: (f.attrs[a].decode() if isinstance(f.attrs[a], bytes) else
                f.attrs[a].item() if hasattr(f.attrs[a], "item") else f.attrs[a])
            for a in ("msfam_version", "command_line", "trials", "distinct", "distinct_polarized")}
    return int(f.attrs["n"]), {"provenance": prov, "classes": out}


def main():
    data = {"description": "MS packings of N bidisperse disks (1:1.4) at gamma = 0, harmonic law; "
                           "one entry per eigenvalue class",
            "created": datetime.date.today().isoformat(),
            "tolerance_phi_j": 1e-12}
    for path in sys.argv[1:]:
        n, entry = classes(path)
        data[f"N{n}"] = entry
    json.dump(data, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
