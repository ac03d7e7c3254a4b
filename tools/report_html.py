#!/usr/bin/python3
"""One self-contained HTML report of a `tools/reproduce.sh` run: tables beside the
published values, every figure inline (base64 PNG).

    tools/report_html.py OUTDIR [-o OUTDIR/report.html]

Reads what reproduce.sh leaves in OUTDIR (n{N}/catalog.h5, map.h5, orbits.h5, the
γ = 0.23 catalog, the figures *.png) through the package python/msfam and writes the
report atomically (temporary file, then rename). Sections that have no input files are
listed as not run. The page carries a small script that counts the images that decoded
(`body[data-images-loaded]` of `body[data-images]`), which tests/tools/test_reproduce.sh
reads back from headless Chromium.

Published values (docs/methods.md §4 and §7): N = 4: N_s = 3, N_s^p = 6; N = 6: N_s = 20,
N_s^p = 68; N = 6 at γ ≈ 0.23: N_s^p = 26; every N = 4 and N = 6 start ends on one
period-1 orbit.
"""
import argparse
import base64
import datetime
import html
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))

import numpy as np  # noqa: E402

import msfam  # noqa: E402

# (N, γ) → published (N_s, N_s^p); None where the paper gives no value. docs/methods.md §4.
PUBLISHED_COUNTS = {(4, 0.0): (3, 6), (6, 0.0): (20, 68), (6, 0.23): (None, 26)}
# Published orbit structure at integer strain (docs/methods.md §7): one period-1 orbit.
PUBLISHED_ORBITS = {4: "one period-1 orbit", 6: "one period-1 orbit (all 68 starts)"}

FIGURES = [  # (file name in OUTDIR, caption)
    ("n6/state0.png", "N = 6, catalog state 0 at its jamming point: disks by species, the sheared cell "
                      "(dashed) and its periodic images, contacts of width ∝ force, rattlers hatched "
                      "(msfam draw)."),
    ("n6/event.png", "N = 6: one shear event, before and after, contacts lost (blue) and gained (green) "
                     "(msfam draw --event)."),
    ("n6/phi_gamma.png", r"N = 6: φ_J(γ) under quasistatic shear of catalog states (tools/plot_shear.py)."),
    ("n6/orbits_tree.png", "N = 6 tree diagram: every catalog state followed under the integer-strain map "
                           "(tools/plot_orbits.py)."),
    ("n6/orbits_contraction.png", "N = 6 contraction: distinct states still visited after γ strain units, "
                                  "per start."),
    ("n4/orbits_tree.png", "N = 4 tree diagram."),
    ("tapping.png", "Tapping master-equation model (docs/methods.md §8): φ against the forcing λ for the first "
                    "up ramp (irreversible branch I) and the last cycle (reversible branch R), and the time series "
                    "(tools/plot_master.py)."),
    ("n4/families_map.png", "N = 4 family map φ_J(γ): every geometrical family's arc, kinks and jumps at "
                            "its ends, jump connectors (tools/plot_families.py)."),
    ("n4/families_length.png", "N = 4 family lengths."),
    ("n4/families_curvature.png", "N = 4 family curvature d²φ_J/dγ²."),
    ("n4/families_count.png", "N = 4: N_s^p(γ) of the family map."),
    ("n6/families_map.png", "N = 6 family map φ_J(γ) (tools/reproduce.sh --families-n6)."),
    ("n6/families_length.png", "N = 6 family lengths."),
    ("n6/families_curvature.png", "N = 6 family curvature."),
    ("n6/families_count.png", "N = 6: N_s^p(γ) of the family map."),
]


def esc(x):
    return html.escape(str(x))


# Symbols typed as in docs/methods.md, shown with real sub- and superscripts.
_SYMBOLS = (("N_s^p", "N<sub>s</sub><sup>p</sup>"), ("N_s", "N<sub>s</sub>"), ("φ_J", "φ<sub>J</sub>"),
            ("γ_t^max", "γ<sub>t</sub><sup>max</sup>"))


def pretty(x):
    """esc(x) with the symbols of _SYMBOLS typeset."""
    t = esc(x)
    for plain, marked in _SYMBOLS:
        t = t.replace(plain, marked)
    return t


def table(head, rows):
    h = "".join(f"<th>{pretty(c)}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def fmt_pub(v):
    return "—" if v is None else str(v)


def counts_section(out):
    rows = []
    for sub, n, gamma in (("n4", 4, 0.0), ("n6", 6, 0.0), ("n6", 6, 0.23)):
        name = "catalog.h5" if gamma == 0 else f"catalog_gamma{gamma:g}.h5"
        p = os.path.join(out, sub, name)
        if not os.path.exists(p):
            continue
        c = msfam.load(p)
        pub = PUBLISHED_COUNTS[(n, gamma)]
        a = c.provenance.attrs
        ok = (pub[0] is None or pub[0] == c.distinct) and pub[1] == c.distinct_polarized
        rows.append((n, f"{gamma:g}", c.distinct, fmt_pub(pub[0]), c.distinct_polarized, fmt_pub(pub[1]),
                     int(a.get("trials", 0)), f"{float(a.get('good_turing_unseen_polarized', float('nan'))):.2g}",
                     "yes" if ok else "NO"))
    if not rows:
        return "<p>No catalogs (not run).</p>"
    return table(("N", "γ", "N_s", "published N_s", "N_s^p", "published N_s^p", "trials",
                  "Good–Turing unseen", "matches"), rows)


def transitions_section(out):
    p = os.path.join(out, "n6", "map.h5")
    if not os.path.exists(p):
        return "<p>No N = 6 transition map (not run).</p>"
    m = msfam.load(p)
    ev = m.events
    rows = []
    for k in range(m.catalog_states):
        sel = ev["path"] == k if len(ev) else np.zeros(0, bool)
        types = ev["type"][sel] if len(ev) else np.zeros(0)
        d = int(m.dest[k])
        rows.append((k, f"{m.phi_j[k]:.10f}", d if d >= 0 else "?", f"{m.phi_j[d]:.10f}" if d >= 0 else "",
                     int(np.sum(types == 0)), int(np.sum(types == 1)), int(np.sum(types == 2))))
    ndest = len(set(int(d) for d in m.dest[:m.catalog_states] if d >= 0))
    head = (f"<p>{m.catalog_states} catalog states, {m.states - m.catalog_states} new states reached; "
            f"{ndest} distinct destinations after one strain unit. Events per path: jumps, kinks, other "
            f"continuous changes (data/schema/map.md).</p>")
    return head + table(("start", "φ_J", "dest (γ = 1)", "φ_J dest", "jumps", "kinks", "other"), rows)


def orbits_section(out):
    parts = []
    for sub, n in (("n4", 4), ("n6", 6)):
        p = os.path.join(out, sub, "orbits.h5")
        if not os.path.exists(p):
            continue
        r = msfam.load(p)
        rows = [(n, o.index, o.period, o.transient_max, f"{o.mean_phi_j:.10f}", o.basin_size, o.basin_starts,
                 f"{o.mean_transient:.3g}", " ".join(map(str, o.states))) for o in r.orbits]
        parts.append(f"<h3>N = {n}</h3><p>{len(r.orbits)} orbit(s), {r.undetermined} undetermined start(s); "
                     f"published: {esc(PUBLISHED_ORBITS[n])}.</p>")
        parts.append(table(("N", "orbit", "period T", "γ_t^max", "⟨φ_J⟩", "basin size", "catalog starts in basin",
                            "mean transient", "states"), rows))
    return "".join(parts) or "<p>No orbit reports (not run).</p>"


def probability_figure(out):
    """PNG bytes: each catalog state's probability (trials reaching it / MS packings)
    against its φ_J, N = 4 and N = 6 at γ = 0; None without catalogs."""
    cats = [(n, os.path.join(out, f"n{n}", "catalog.h5")) for n in (4, 6)]
    cats = [(n, p) for n, p in cats if os.path.exists(p)]
    if not cats:
        return None
    import io

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (n, p), m in zip(cats, ("o", "s")):
        c = msfam.load(p)
        ms = float(c.provenance.attrs.get("ms_packings", np.sum(c.counts)))
        ax.semilogy(c.phi_j, c.counts / ms, m, ms=4, ls="none", label=f"N = {n}: {len(c.states)} states, "
                    f"{int(ms)} MS packings")
    ax.set_xlabel(r"$\phi_J$")
    ax.set_ylabel("probability of the state (trials reaching it / MS packings)")
    ax.set_title(r"catalog states at $\gamma$ = 0: probability against $\phi_J$", fontsize=10)
    ax.legend(fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def figure(png, name, caption):
    data = base64.b64encode(png).decode()
    return (f'<figure><img alt="{esc(name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{pretty(caption)} <code>{esc(name)}</code></figcaption></figure>")


def figures_section(out):
    parts, missing = [], []
    prob = probability_figure(out)
    if prob is not None:
        parts.append(figure(prob, "state probability", "Probability of each catalog state under the enumeration "
                            "protocol against its φ_J (N = 4 and 6, γ = 0; drawn by tools/report_html.py)."))
    for name, caption in FIGURES:
        p = os.path.join(out, name)
        if not os.path.exists(p):
            missing.append(name)
            continue
        parts.append(figure(open(p, "rb").read(), name, caption))
    images = len(parts)
    if missing:
        parts.append(f"<p>Not made in this run: {esc(', '.join(missing))}.</p>")
    return "".join(parts), images


def provenance(out):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        describe = subprocess.run(["git", "-C", root, "describe", "--always", "--dirty", "--tags"],
                                  capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        describe = ""
    cmds = []
    log = os.path.join(out, "commands.txt")
    if os.path.exists(log):
        cmds = [l.rstrip() for l in open(log) if l.strip()]
    versions = set()
    for sub in ("n4", "n6"):
        p = os.path.join(out, sub, "catalog.h5")
        if os.path.exists(p):
            prov = msfam.load(p).provenance
            versions.add(f"{prov.msfam_version} ({prov.git_describe or 'no git describe'})")
    return describe, sorted(versions), cmds


CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}
td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}
figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}figcaption{font-size:0.9em;color:#444}
pre{background:#f6f6f6;padding:0.5em;font-size:0.8em;overflow-x:auto}"""

SCRIPT = """<script>
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var k = 0; k < imgs.length; k++) if (imgs[k].complete && imgs[k].naturalWidth > 0) ok++;
  document.body.setAttribute('data-images-loaded', String(ok));
});
</script>"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("-o", "--output")
    a = ap.parse_args(argv)
    if not os.path.isdir(a.outdir):
        print(f"report_html.py: error: {a.outdir} is not a directory", file=sys.stderr)
        return 2
    out = a.output or os.path.join(a.outdir, "report.html")
    describe, versions, cmds = provenance(a.outdir)
    figs, nfig = figures_section(a.outdir)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>msfam: reproduced results</title>
<style>{CSS}</style></head>
<body data-images="{nfig}">
<h1>msfam: what it reproduces of Gao, Blawzdziewicz &amp; O'Hern (2009) and the counts it builds on</h1>
<p>Made {esc(datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC'))} by
<code>tools/reproduce.sh</code>; source <code>{esc(describe or 'unknown')}</code>, msfam_version of the files:
<code>{esc(', '.join(versions) or 'unknown')}</code>. Published values: docs/methods.md §4 and §7.</p>
<h2>Counts of MS packings</h2>
{counts_section(a.outdir)}
<h2>Orbits of the integer-strain map</h2>
{orbits_section(a.outdir)}
<h2>N = 6 transition catalog (one strain unit from every catalog state)</h2>
{transitions_section(a.outdir)}
<h2>Figures</h2>
{figs}
<h2>Commands</h2>
<pre>{esc(chr(10).join(cmds))}</pre>
{SCRIPT}
</body></html>
"""
    tmp = f"{out}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, out)
    print(json.dumps({"stage": "report", "output": out, "images": nfig}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
