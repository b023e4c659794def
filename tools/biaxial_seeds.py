#!/usr/bin/python3
"""Bonded against unbonded biaxial specimens over many seeds: does the bond
make the specimen dilate more at large strain (issue 3's fourth trend)?

    tools/biaxial_seeds.py OUT.png OUT.csv RUN_DIR...

Each RUN_DIR is a finished `orchestrator run` of kind biaxial. Runs are
grouped by confining stress, bond strength, bond model and shear law; each
bonded run is paired with the unbonded run of the same seed and confinement
(the same packing: the bond changes nothing before bonding). Per pair it takes
the difference of the volumetric strain (dilation negative), unbonded minus
bonded, so that a positive value means the bonded specimen dilated more: at
the last row, and averaged over axial strains of 8 % and more. The CSV has
one line per run; the plot one column of points per group, with the mean and
two standard errors. The summary printed per group gives the mean, standard
deviation, standard error and t = mean / standard error of both differences.

Produce the runs with, for example,
    for s in 1 2 3; do for c in U_50kPa B500_50kPa; do
      build/bin/orchestrator run cases/biaxial/$c.yaml --out seeds/s${s}_$c --set seed=$s
    done; done
"""
import csv
import json
import math
import re
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LARGE_STRAIN = 0.08  # axial strain from which the "large strain" mean is taken


def read(run_dir):
    d = Path(run_dir)
    s = json.loads((d / "summary.json").read_text())
    if s.get("kind") != "biaxial" or s.get("status") != "ok":
        raise SystemExit(f"biaxial_seeds: {run_dir} is not a finished biaxial run")
    m = re.search(r"^seed:\s*(\d+)", (d / "case.yaml").read_text(), re.M)
    if not m:
        raise SystemExit(f"biaxial_seeds: no seed in {d / 'case.yaml'}")
    with open(d / "stress_strain.csv") as f:
        rows = [(float(r["axial_strain"]), float(r["volumetric_strain"])) for r in csv.DictReader(f)]
    late = [v for e, v in rows if e >= LARGE_STRAIN]
    if not late:
        raise SystemExit(f"biaxial_seeds: {run_dir} does not reach {LARGE_STRAIN:.0%} axial strain")
    bond = s.get("bond_tensile_strength") or 0.0
    return {
        "run": d.name,
        "seed": int(m.group(1)),
        "confining_stress_pa": s["confining_stress"],
        "bond_strength_n": bond,
        "bond_model": (s.get("bond_model") or "") if bond else "",
        "shear_law": (s.get("bond_shear_law") or "") if bond else "",
        "peak_deviatoric_stress_pa": s["peak_deviatoric_stress"],
        "final_volumetric_strain": rows[-1][1],
        "large_strain_volumetric_strain": sum(late) / len(late),
        "bonds_broken": (s.get("bonds_broken_tensile") or 0) + (s.get("bonds_broken_shear") or 0),
    }


def stats(xs):
    n = len(xs)
    mean = statistics.fmean(xs)
    sd = statistics.stdev(xs) if n > 1 else float("nan")
    se = sd / math.sqrt(n)
    return n, mean, sd, se, mean / se if se > 0 else float("nan")


def main(argv):
    if len(argv) < 4:
        raise SystemExit(__doc__)
    png, out_csv, dirs = argv[1], argv[2], argv[3:]
    runs = [read(d) for d in dirs]
    unbonded = {(r["confining_stress_pa"], r["seed"]): r for r in runs if r["bond_strength_n"] == 0}
    groups = {}
    for r in runs:
        if r["bond_strength_n"] == 0:
            continue
        u = unbonded.get((r["confining_stress_pa"], r["seed"]))
        if u is None:
            print(f"biaxial_seeds: no unbonded run for seed {r['seed']} at {r['confining_stress_pa'] / 1e3:g} kPa; "
                  f"{r['run']} left out")
            continue
        key = (r["confining_stress_pa"], r["bond_strength_n"], r["bond_model"], r["shear_law"])
        groups.setdefault(key, []).append(
            (r["seed"],
             100 * (u["final_volumetric_strain"] - r["final_volumetric_strain"]),
             100 * (u["large_strain_volumetric_strain"] - r["large_strain_volumetric_strain"]),
             r["peak_deviatoric_stress_pa"] > u["peak_deviatoric_stress_pa"]))
    if not groups:
        raise SystemExit("biaxial_seeds: no bonded run with its unbonded partner")

    with open(out_csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(runs[0].keys()))
        w.writeheader()
        for r in sorted(runs, key=lambda r: (r["confining_stress_pa"], r["bond_strength_n"], r["shear_law"], r["seed"])):
            w.writerow(r)

    keys = sorted(groups)
    labels = []
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), sharey=True)
    for i, key in enumerate(keys):
        pa, bond, model, law = key
        pairs = groups[key]
        label = f"{bond:g} N {model}\n{'' if law in ('', 'constant') else law.replace('_', '-') + ' '}{pa / 1e3:g} kPa"
        labels.append(f"{label}\n{len(pairs)} seeds")
        for ax, col, what in ((axes[0], 1, "last row"), (axes[1], 2, f"mean over axial strain >= {LARGE_STRAIN:.0%}")):
            xs = [p[col] for p in pairs]
            n, mean, sd, se, t = stats(xs)
            jitter = [(k % 7 - 3) * 0.03 for k in range(n)]
            ax.plot([i + j for j in jitter], xs, "o", ms=4, alpha=0.6, color=f"C{i}")
            # One seed has no spread: its mean is drawn without an error bar.
            ax.errorbar([i + 0.3], [mean], yerr=[2 * se] if n > 1 else None, fmt="D", color="k", capsize=4)
            ax.set_title(f"volumetric strain, {what}")
            print(f"{label.replace(chr(10), ', ')}, {what}: n {n}, mean {mean:+.3f} %, sd {sd:.3f} %, "
                  f"se {se:.3f} %, t {t:+.2f}, bonded more dilated in {sum(x > 0 for x in xs)} of {n}")
        print(f"{label.replace(chr(10), ', ')}: peak above the unbonded one's in {sum(p[3] for p in pairs)} of {len(pairs)}")
    for ax in axes:
        ax.axhline(0, color="0.3", lw=0.8)
        ax.set_xticks(range(len(keys)))
        ax.set_xticklabels(labels, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("unbonded minus bonded (%)\n> 0: the bonded one dilated more")
    fig.suptitle("biaxial tests, one point per seed (same packing bonded and not); black: mean and 2 standard errors")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(png)
    print(out_csv)


if __name__ == "__main__":
    main(sys.argv)
