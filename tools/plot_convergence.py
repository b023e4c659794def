#!/usr/bin/python3
"""Grid convergence of Poiseuille runs: the centreline error against h.

    tools/plot_convergence.py OUT.png RUN_DIR... [--label NAME RUN_DIR...]...

Each RUN_DIR is a finished `orchestrator run` of kind poiseuille; runs given
after a `--label NAME` form one series (the first series is unlabelled unless
a label comes first). The plot is log-log with a slope-2 guide and the study's
errors (Fig. 4: 9.61, 3.77, 0.23 % at h = 5, 2, 1 mm) for comparison.
"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

STUDY = {"h_mm": [5, 2, 1], "error_pct": [9.61, 3.77, 0.23]}


def read(run_dir):
    s = json.loads((Path(run_dir) / "summary.json").read_text())
    if s.get("kind") != "poiseuille":
        raise SystemExit(f"plot_convergence: {run_dir} is not a poiseuille run")
    return s["numerics"]["h_m"] * 1e3, 100 * s["relative_error_u_max"]


def main(argv):
    if len(argv) < 3:
        raise SystemExit(__doc__)
    out = Path(argv[1])
    series, label = {}, "bdl"
    for arg in argv[2:]:
        if arg == "--label":
            label = None
            continue
        if label is None:
            label = arg
            continue
        series.setdefault(label, []).append(read(arg))
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    ax.loglog(STUDY["h_mm"], STUDY["error_pct"], "s--", color="grey", label="the study (Fig. 4)")
    for name, pts in series.items():
        pts.sort()
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=name)
    first = min(series.items(), key=lambda kv: kv[0])[1]
    h0, e0 = max(first)
    hs = [1, 5]
    ax.loglog(hs, [e0 * (h / h0) ** 2 for h in hs], ":", color="black", label="slope 2")
    ax.set_xticks([1, 2, 5])
    ax.get_xaxis().set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.get_xaxis().set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("lattice spacing h (mm)")
    ax.set_ylabel("centreline velocity error (%)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("Poiseuille channel (the study's Table 1), tau = 0.8")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main(sys.argv)
