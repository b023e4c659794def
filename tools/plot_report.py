#!/usr/bin/python3
"""Plots the results of finished bdl runs (called by `orchestrator report DIR`).

    tools/plot_report.py DIR

One run: DIR holds summary.json. Reads it, picks the plots for its "kind" and
writes PNG files into DIR, one path per line on standard output.

Several runs: DIR holds no summary.json but subfolders that do (e.g. the
parent of the run folders of `orchestrator sweep cases/biaxial/*.yaml`). The
biaxial and ucs runs among them are drawn together in the layout of the
study's Fig. 9: one row per confining stress, deviatoric stress (left) and
volumetric strain (right) against axial strain, one curve per bond strength.
Writes DIR/stress_strain_comparison.png and DIR/stress_strain_comparison.csv
(one row per run: the summary's peak, post-peak drop, residual and final
volumetric strain). The confining stress and bond strength come from each
run's summary.json (`confining_stress`, `bond_tensile_strength`) or, for runs
written before those keys, from its case.yaml.

The sand production runs among them are drawn as production against stress
(the study's Fig. 13; DIR/sanding_comparison.png and .csv) and, the bonded
ones, as the study's Figs. 19 and 20: catastrophic and initiation stress
ratios against the normalised UCS, one line per cavity diameter
(DIR/sanding_fig19_catastrophic.png, DIR/sanding_fig20_initiation.png and the
numbers in DIR/sanding_strength.csv). The UCS of each bond strength is that
of the ucs runs in DIR, else the study's Table 3 (which one is said on the
figure and standard error); the bond strength and cavity of a sand production
run come from its case.yaml and summary.json.

The CSV columns are those of DESIGN.md section 6. A kind's optional files that
are missing are skipped with a note on standard error; a missing DIR,
summary.json or required file is an error (one line on standard error, exit
status 1).

To add a plot: write a function `plot_x(run: Run) -> list[Path]` and list it
under its kind in PLOTTERS.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PROG = "plot_report"


class ReportError(Exception):
    """A problem that makes the report impossible; one line for the user."""


@dataclass
class Run:
    dir: Path
    summary: dict

    @property
    def name(self) -> str:
        return str(self.summary.get("name") or self.dir.name)


def note(msg: str) -> None:
    print(f"{PROG}: {msg}", file=sys.stderr)


def read_csv(path: Path, required: list[str], optional: list[str] = ()) -> dict[str, np.ndarray]:
    """Columns of a CSV file as float arrays; empty cells become NaN.

    Raises FileNotFoundError if the file is absent and ReportError if a required
    column is missing or a cell is not a number.
    """
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = [h.strip() for h in (reader.fieldnames or [])]
        missing = [c for c in required if c not in header]
        if missing:
            raise ReportError(f"{path}: missing column(s) {', '.join(missing)}")
        wanted = [c for c in list(required) + list(optional) if c in header]
        cols: dict[str, list[float]] = {c: [] for c in wanted}
        for lineno, row in enumerate(reader, start=2):
            row = {(k or "").strip(): v for k, v in row.items()}
            for c in wanted:
                cell = (row.get(c) or "").strip()
                try:
                    cols[c].append(float(cell) if cell else math.nan)
                except ValueError:
                    raise ReportError(f"{path}:{lineno}: column {c}: not a number: {cell!r}") from None
    return {c: np.asarray(v, dtype=float) for c, v in cols.items()}


def has_data(a: np.ndarray | None) -> bool:
    return a is not None and a.size > 0 and bool(np.isfinite(a).any())


def save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def fmt_pct(x) -> str:
    return "n/a" if x is None else f"{100.0 * float(x):.2f} %"


# --------------------------------------------------------------------------- poiseuille


def plot_profile(run: Run) -> list[Path]:
    """Velocity profile across the channel: numeric points vs the analytic parabola
    (the layout of the study's Fig. 4: velocity on x, position across on y)."""
    path = run.dir / "profile.csv"
    try:
        d = read_csv(path, ["y", "u_numeric", "u_analytic"])
    except FileNotFoundError:
        raise ReportError(f"{path}: not found (a poiseuille run writes it)") from None
    y, un, ua = d["y"], d["u_numeric"], d["u_analytic"]
    if y.size == 0:
        raise ReportError(f"{path}: no rows")

    rel = run.summary.get("relative_error_u_max")
    if rel is None and has_data(ua) and has_data(un):
        ua_max = np.nanmax(np.abs(ua))
        if ua_max > 0:
            rel = abs(np.nanmax(np.abs(un)) - ua_max) / ua_max

    fig, ax = plt.subplots(figsize=(5.5, 5.0))
    y_mm = y * 1e3
    # The analytic profile is a parabola: fit it exactly through the analytic
    # column and draw it smoothly between its roots (the walls).
    ok = np.isfinite(y) & np.isfinite(ua)
    drawn = False
    if ok.sum() >= 3:
        coeff = np.polyfit(y[ok], ua[ok], 2)
        roots = np.roots(coeff)
        if coeff[0] < 0 and np.all(np.isreal(roots)):
            lo, hi = sorted(float(np.real(r)) for r in roots)
            lo, hi = min(lo, float(np.nanmin(y))), max(hi, float(np.nanmax(y)))
            ys = np.linspace(lo, hi, 200)
            ax.plot(np.polyval(coeff, ys), ys * 1e3, "-", color="black", label="analytic")
            drawn = True
    if not drawn:
        ax.plot(ua, y_mm, "-", color="black", label="analytic")
    ax.plot(un, y_mm, "o", color="tab:red", markersize=4, markerfacecolor="none", label="bdl (LBM)")

    ax.set_xlabel("velocity u_x (m/s)")
    ax.set_ylabel("y (mm)")
    ax.set_xlim(left=0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    numerics = run.summary.get("numerics")
    spacing = numerics.get("h_m") if isinstance(numerics, dict) else None
    extra = f", h = {spacing * 1e3:g} mm" if isinstance(spacing, (int, float)) else ""
    ax.set_title(f"{run.name}: Poiseuille profile{extra}\nrelative error of u_max: {fmt_pct(rel)}")
    return [save(fig, run.dir / "profile.png")]


# --------------------------------------------------------------------------- biaxial, ucs


def plot_stress_strain(run: Run) -> list[Path]:
    """Deviatoric stress and volumetric strain against axial strain, side by side
    (the layout of the study's Fig. 9, one confining stress per figure)."""
    path = run.dir / "stress_strain.csv"
    try:
        d = read_csv(path, ["axial_strain", "deviatoric_stress"], ["volumetric_strain"])
    except FileNotFoundError:
        note(f"{path}: not found, stress-strain plot skipped")
        return []
    ea = d["axial_strain"] * 100.0
    q = d["deviatoric_stress"] / 1e3
    ev = d.get("volumetric_strain")

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.0, 4.2))
    a1.plot(ea, q, "-", color="tab:blue")
    peak = run.summary.get("peak_deviatoric_stress")
    at = run.summary.get("axial_strain_at_peak")
    if isinstance(peak, (int, float)) and isinstance(at, (int, float)):
        a1.plot([at * 100.0], [peak / 1e3], "v", color="tab:red", label=f"peak {peak / 1e3:.1f} kPa")
        a1.legend(loc="best")
    a1.set_xlabel("axial strain (%)")
    a1.set_ylabel("deviatoric stress (kPa)")
    a1.set_title("(a) deviatoric stress")
    a1.grid(True, alpha=0.3)

    if has_data(ev):
        a2.plot(ea, ev * 100.0, "-", color="tab:green")
    else:
        a2.text(0.5, 0.5, "no volumetric strain recorded", ha="center", va="center",
                transform=a2.transAxes)
    a2.set_xlabel("axial strain (%)")
    a2.set_ylabel("volumetric strain (%)")
    a2.set_title("(b) volumetric strain")
    a2.grid(True, alpha=0.3)

    kind = run.summary.get("kind", "")
    title = f"{run.name}: {kind} test"
    ucs = run.summary.get("ucs")
    if isinstance(ucs, (int, float)):
        title += f", UCS = {ucs / 1e3:.1f} kPa"
    fig.suptitle(title)
    return [save(fig, run.dir / "stress_strain.png")]


# --------------------------------------------------------------------------- sedimentation


def plot_trajectory(run: Run) -> list[Path]:
    """Settling grain, the study's Fig. 6 layout: height and settling velocity
    against time (terminal velocity and the 99 % time marked), and the path."""
    path = run.dir / "trajectory.csv"
    try:
        d = read_csv(path, ["time", "x", "y", "vx", "vy"], ["omega"])
    except FileNotFoundError:
        note(f"{path}: not found, trajectory plot skipped")
        return []
    t, x, y, vx, vy = d["time"], d["x"], d["y"], d["vx"], d["vy"]

    fig, (a0, a1, a2) = plt.subplots(1, 3, figsize=(13.0, 4.2), gridspec_kw={"width_ratios": [2, 2, 1]})
    a0.plot(t, y * 1e3, "-", color="tab:green")
    a0.set_xlabel("time (s)")
    a0.set_ylabel("height of the centre y (mm)")
    a0.grid(True, alpha=0.3)
    a0.set_title("y(t)")

    a1.plot(t, -vy, "-", color="tab:blue", label="settling velocity -v_y")
    vt = run.summary.get("terminal_velocity")
    if isinstance(vt, (int, float)):
        a1.axhline(vt, color="black", linestyle="--", label=f"terminal {vt:.4g} m/s")
    tt = run.summary.get("time_to_terminal")
    if isinstance(tt, (int, float)):
        for ax in (a0, a1):
            ax.axvline(tt, color="tab:gray", linestyle=":", label=f"99 % at {tt:.3g} s" if ax is a1 else None)
    a1.set_xlabel("time (s)")
    a1.set_ylabel("velocity (m/s)")
    a1.grid(True, alpha=0.3)
    a1.legend(loc="best")
    a1.set_title("v(t)")

    a2.plot(x * 1e3, y * 1e3, "-", color="tab:orange")
    a2.set_xlabel("x (mm)")
    a2.set_ylabel("y (mm)")
    a2.set_aspect("equal", adjustable="datalim")
    a2.grid(True, alpha=0.3)
    a2.set_title("path")

    re = run.summary.get("reynolds_terminal")
    fig.suptitle(f"{run.name}: sedimentation" + (f", Re = {re:.3g}" if isinstance(re, (int, float)) else ""))
    return [save(fig, run.dir / "trajectory.png")]


def plot_permeability(run: Run) -> list[Path]:
    """Permeability against LBM steps up to the steady state, with the reference."""
    path = run.dir / "convergence.csv"
    try:
        d = read_csv(path, ["step", "permeability"], ["superficial_velocity"])
    except FileNotFoundError:
        note(f"{path}: not found, permeability plot skipped")
        return []
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    ax.plot(d["step"], d["permeability"], "-o", ms=3, color="tab:blue", label="bdl (Darcy)")
    for key, label, style in (("gebart", "Gebart (1992)", "--"), ("kozeny_carman", "Kozeny-Carman", ":")):
        v = run.summary.get(key)
        if isinstance(v, (int, float)):
            ax.axhline(v, color="black", linestyle=style, label=f"{label} {v:.3e} m2")
    n = run.summary.get("porosity")
    ax.set_xlabel("LBM step")
    ax.set_ylabel("permeability (m2)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    ax.set_title(f"{run.name}" + (f": porosity {n:.4f}" if isinstance(n, (int, float)) else ""))
    return [save(fig, run.dir / "permeability.png")]


# --------------------------------------------------------------------------- sand production

def counts_from_zero(ax):
    """A count's axis starts at 0 (a hair below, so that a line at 0 shows) and
    is at least 1 high: a run that produced nothing reads as a line on the
    floor, not as one in the middle of -0.04 to 0.04."""
    top = max(ax.get_ylim()[1], 1.0)
    ax.set_ylim(-0.03 * top, top)


TIMESERIES = ["cycle", "time", "confining_stress", "pressure_difference", "produced", "mean_stress",
              "sxx", "syy", "sxy", "bonds_intact", "bonds_broken_tensile", "bonds_broken_shear",
              "r_tensile", "r_shear", "max_mach", "kinetic_energy"]


def plot_timeseries(run: Run) -> list[Path]:
    """Loading, production and bond breakage against DEM cycles."""
    path = run.dir / "timeseries.csv"
    try:
        d = read_csv(path, ["cycle"], TIMESERIES[1:])
    except FileNotFoundError:
        note(f"{path}: not found, time-series plot skipped")
        return []
    c = d["cycle"]
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(8.0, 9.0), sharex=True)

    for key, label, style in [("confining_stress", "confining stress", "-"),
                              ("mean_stress", "mean assembly stress", "--")]:
        if has_data(d.get(key)):
            a1.plot(c, d[key] / 1e3, style, label=label)
    if has_data(d.get("pressure_difference")):
        tw = a1.twinx()
        tw.plot(c, d["pressure_difference"] / 1e3, ":", color="tab:green", label="pressure difference")
        tw.set_ylabel("pressure difference (kPa)", color="tab:green")
    a1.set_ylabel("stress (kPa)")
    a1.grid(True, alpha=0.3)
    if a1.get_lines():
        a1.legend(loc="upper left")

    if has_data(d.get("produced")):
        a2.plot(c, d["produced"], "-", color="tab:red")
    a2.set_ylabel("produced grains")
    counts_from_zero(a2)
    a2.grid(True, alpha=0.3)
    for key in ("initiation_stress", "catastrophic_stress"):
        v = run.summary.get(key)
        if isinstance(v, (int, float)):
            a2.text(0.01, 0.9 if key.startswith("init") else 0.78,
                    f"{key.replace('_', ' ')}: {v / 1e3:.0f} kPa", transform=a2.transAxes)

    for key, label in [("bonds_broken_tensile", "broken in tension"), ("bonds_broken_shear", "broken in shear")]:
        if has_data(d.get(key)):
            a3.plot(c, d[key], "-", label=label)
    a3.set_ylabel("broken bonds")
    a3.set_xlabel("DEM cycle")
    a3.grid(True, alpha=0.3)
    if a3.get_lines():
        a3.legend(loc="upper left")

    fig.suptitle(f"{run.name}: sand production")
    return [save(fig, run.dir / "timeseries.png")]


def plot_stages(run: Run) -> list[Path]:
    """Per stress level: produced grains (the study's Fig. 13) and the tensile and
    shear zone radii (Fig. 16), from summary.json's stages."""
    stages = run.summary.get("stages")
    stages = [st for st in stages if isinstance(st, dict)] if isinstance(stages, list) else []
    # A failed run's last level, cut short: drawn hollow, never as a finished level.
    cut = run.summary.get("interrupted_stage")
    cut = cut if isinstance(cut, dict) else None
    if not stages and cut is None:
        note(f"{run.dir}: no stages in summary.json, stage plots skipped")
        return []
    levels = stages + ([cut] if cut else [])
    sigma = np.array([st.get("stress", np.nan) for st in levels], float) / 1e3
    produced = np.cumsum([st.get("produced", 0) for st in levels])
    rt = np.array([st.get("r_tensile") or np.nan for st in levels], float) * 1e3
    rs = np.array([st.get("r_shear") or np.nan for st in levels], float) * 1e3
    done = len(stages)  # levels that ran to their end; a cut one is drawn apart, hollow
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    a1.plot(sigma[:done], produced[:done], "o-", color="tab:red")
    if cut:
        label = f"interrupted after {cut.get('cycles_run', '?')} cycles"
        a1.plot(sigma[done:], produced[done:], "o", mfc="white", mec="tab:red", ms=8, label=label)
    for key, marker, label in (("initiation_stress", "s", "initiation"), ("catastrophic_stress", "o", "catastrophic")):
        v = run.summary.get(key)
        if isinstance(v, (int, float)):
            k = int(np.argmin(np.abs(sigma - v / 1e3)))
            a1.plot([sigma[k]], [produced[k]], marker, mfc="none", mec="black", ms=12, label=label)
    a1.set_xlabel("confining stress (kPa)")
    a1.set_ylabel("produced grains (cumulative)")
    counts_from_zero(a1)
    a1.grid(True, alpha=0.3)
    if len(a1.get_lines()) > 1:
        a1.legend(loc="upper left")
    a1.set_title("production against stress")
    for r, marker, colour, label in ((rt, "o", "tab:blue", "r_tensile"), (rs, "s", "tab:orange", "r_shear")):
        a2.plot(sigma[:done], r[:done], marker + "-", color=colour, label=label)
        if cut:
            a2.plot(sigma[done:], r[done:], marker, mfc="white", mec=colour, ms=8)
    a2.set_xlabel("confining stress (kPa)")
    a2.set_ylabel("mean distance from the centre (mm)")
    a2.grid(True, alpha=0.3)
    a2.legend(loc="best")
    a2.set_title("tensile and shear zone radii")
    fig.suptitle(f"{run.name}: per stress level")
    return [save(fig, run.dir / "stages.png")]


def _last(paths: list[Path]) -> Path | None:
    return sorted(paths)[-1] if paths else None


_VTK_TYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt32": "<u4", "UInt8": "u1"}


def _vtk_binary(body: str, dtype: str, compressed: bool) -> np.ndarray:
    """A "binary" DataArray's values: a UInt32 header and the data, each
    base64 on its own; with zlib, the header counts the blocks and gives
    each one's compressed size (VTK's layout)."""
    import base64
    import zlib
    body = "".join(body.split())
    if not compressed:
        size = int(np.frombuffer(base64.b64decode(body[:8]), "<u4")[0])
        return np.frombuffer(base64.b64decode(body[8:])[:size], dtype)
    blocks = int(np.frombuffer(base64.b64decode(body[:16]), "<u4")[0])
    head_chars = 4 * -(-(12 + 4 * blocks) // 3)
    head = np.frombuffer(base64.b64decode(body[:head_chars]), "<u4")
    packed = base64.b64decode(body[head_chars:])
    raw, at = [], 0
    for size in head[3:3 + blocks]:
        raw.append(zlib.decompress(packed[at:at + int(size)]))
        at += int(size)
    return np.frombuffer(b"".join(raw), dtype)


def _vtk_arrays(text: str) -> dict[str, np.ndarray]:
    """The data arrays of a .vti/.vtp file the orchestrator wrote (binary,
    zlib-compressed; ASCII as older runs wrote them), by name; the points of
    a .vtp as `_points` (n x 3)."""
    import re
    compressed = 'compressor="vtkZLibDataCompressor"' in text

    def values(tag: str, body: str) -> np.ndarray:
        fmt = re.search(r'format="([^"]+)"', tag).group(1)
        if fmt == "ascii":
            return np.array(body.split(), float)
        dtype = _VTK_TYPES[re.search(r'type="([^"]+)"', tag).group(1)]
        return _vtk_binary(body, dtype, compressed).astype(float)

    out = {}
    for m in re.finditer(r'(<DataArray[^>]*Name="([^"]+)"[^>]*>)([^<]*)<', text):
        out[m.group(2)] = values(m.group(1), m.group(3))
    m = re.search(r"<Points>\s*(<DataArray[^>]*>)([^<]*)<", text)
    if m:
        out["_points"] = values(m.group(1), m.group(2)).reshape(-1, 3)
    return out


def plot_bond_map(run: Run) -> list[Path]:
    """The grains of the last particle snapshot coloured by bond state (the
    study's Figs. 17 and 21): intact, fewer than half broken, more than half,
    none left; the cavity outlined."""
    from matplotlib.collections import PolyCollection
    snap = _last(list((run.dir / "vtk").glob("particles_*.vtp")))
    if snap is None:
        note(f"{run.dir}: no particle snapshot in vtk/, bond map skipped")
        return []
    a = _vtk_arrays(snap.read_text())
    pts, offsets, frac = a["_points"], a["offsets"].astype(int), a["broken_bond_fraction"]
    polys, start = [], 0
    for end in offsets:
        polys.append(pts[start:end, :2] * 1e3)
        start = end
    colours = np.where(frac <= 0, 0, np.where(frac < 0.5, 1, np.where(frac < 1, 2, 3)))
    palette = ["black", "#1f4e99", "#7fb3ff", "white"]
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    ax.add_collection(PolyCollection(polys, facecolors=[palette[k] for k in colours], edgecolors="0.5",
                                     linewidths=0.3))
    spec = run.summary.get("specimen", {})
    cav = (spec.get("cavity_diameter_m") or 0) / 2
    if cav:
        ax.add_patch(plt.Circle((0, 0), cav * 1e3, fill=False, color="tab:red", lw=1))
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    from matplotlib.patches import Patch
    ax.legend(handles=[Patch(facecolor=palette[0], label="intact"),
                       Patch(facecolor=palette[1], label="< half broken"),
                       Patch(facecolor=palette[2], label="> half broken"),
                       Patch(facecolor=palette[3], edgecolor="0.5", label="no bond left")],
              loc="upper right", fontsize=8)
    cycle = snap.stem.split("_")[-1].lstrip("0") or "0"
    # Two lines: with a long run name one would run past the figure's edge.
    ax.set_title(f"{run.name}: bond state at cycle {cycle}" +
                 (f"\n{spec.get('grains_after_drilling')} grains after drilling" if spec else ""))
    return [save(fig, run.dir / "bond_map.png")]


def _read_vti(snap: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A fluid snapshot as cell-centre coordinates x, y (mm), velocity
    (ny, nx, 3) in m/s and solid fraction (ny, nx)."""
    import re
    text = snap.read_text()
    ext = [int(v) for v in re.search(r'WholeExtent="([^"]+)"', text).group(1).split()]
    org = [float(v) for v in re.search(r'Origin="([^"]+)"', text).group(1).split()]
    h = float(re.search(r'Spacing="([^"]+)"', text).group(1).split()[0])
    nx, ny = ext[1] - ext[0] + 1, ext[3] - ext[2] + 1
    a = _vtk_arrays(text)
    v = a["velocity"].reshape(ny, nx, 3)
    sf = a.get("solid_fraction", np.zeros(nx * ny)).reshape(ny, nx)
    return (org[0] + h * np.arange(nx)) * 1e3, (org[1] + h * np.arange(ny)) * 1e3, v, sf


def plot_flow_field(run: Run) -> list[Path]:
    """The fluid speed of the last fluid snapshot with streamlines, the grains
    outlined where the solid fraction is one half: around the settling grain
    (four diameters each way) for sedimentation, the whole medium for
    permeability."""
    snap = _last(list((run.dir / "vtk").glob("fluid_*.vti")))
    if snap is None:
        note(f"{run.dir}: no fluid snapshot in vtk/, flow field plot skipped")
        return []
    x, y, v, sf = _read_vti(snap)
    ix, iy = np.arange(len(x)), np.arange(len(y))
    sedimentation = run.summary.get("kind") == "sedimentation"
    if sedimentation:
        numerics = run.summary.get("numerics", {})
        pos = run.summary.get("final_position")
        cells = numerics.get("cells_per_diameter")
        if isinstance(pos, list) and len(pos) == 2 and isinstance(cells, (int, float)) and len(x) > 1:
            d = cells * (x[1] - x[0])  # mm
            ix = np.where(np.abs(x - pos[0] * 1e3) <= 4 * d)[0]
            iy = np.where(np.abs(y - pos[1] * 1e3) <= 4 * d)[0]
    window, sf = v[np.ix_(iy, ix)], sf[np.ix_(iy, ix)]
    u, w = window[..., 0], window[..., 1]
    speed = np.hypot(u, w)
    xs, ys = x[ix], y[iy]
    fig, ax = plt.subplots(figsize=(6.5, 6.0))
    im = ax.imshow(speed, origin="lower", extent=[xs[0], xs[-1], ys[0], ys[-1]], cmap="viridis")
    fig.colorbar(im, ax=ax, label="fluid speed (m/s)")
    solid = sf > 0.5
    if len(xs) > 2 and len(ys) > 2 and speed.max() > 0:
        # Not through the grains: inside a fixed one the velocity is noise.
        ax.streamplot(xs, ys, np.ma.masked_where(solid, u), np.ma.masked_where(solid, w), color="white",
                      linewidth=0.5, density=1.2, arrowsize=0.6)
    if solid.any():
        ax.contour(xs, ys, sf, levels=[0.5], colors="tab:red", linewidths=0.8)
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    count = snap.stem.split("_")[-1].lstrip("0") or "0"
    steady = " (steady state)" if run.summary.get("status") == "ok" else ""
    what = f"cycle {count}" if sedimentation else f"LBM step {count}{steady}"
    ax.set_title(f"{run.name}: fluid speed, {what}")
    return [save(fig, run.dir / "flow_field.png")]


def plot_cavity_flow(run: Run) -> list[Path]:
    """Fluid velocity vectors near the cavity from the last fluid snapshot (the
    study's Fig. 14), over the solid fraction."""
    snap = _last(list((run.dir / "vtk").glob("fluid_*.vti")))
    if snap is None:
        note(f"{run.dir}: no fluid snapshot in vtk/, flow plot skipped")
        return []
    x, y, v, sf = _read_vti(snap)
    cav = (run.summary.get("specimen", {}).get("cavity_diameter_m") or 0.02) / 2 * 1e3
    win = 2.5 * cav
    ix = np.where(np.abs(x) <= win)[0]
    iy = np.where(np.abs(y) <= win)[0]
    fig, ax = plt.subplots(figsize=(6.5, 6.0))
    ax.imshow(sf[np.ix_(iy, ix)], origin="lower", extent=[x[ix[0]], x[ix[-1]], y[iy[0]], y[iy[-1]]],
              cmap="Greys", vmin=0, vmax=1, alpha=0.6)
    step = max(1, len(ix) // 40)
    sx, sy = ix[::step], iy[::step]
    X, Y = np.meshgrid(x[sx], y[sy])
    U, V = v[np.ix_(sy, sx)][..., 0], v[np.ix_(sy, sx)][..., 1]
    q = ax.quiver(X, Y, U, V, np.hypot(U, V), cmap="viridis", scale_units="xy")
    fig.colorbar(q, ax=ax, label="fluid speed (m/s)")
    ax.add_patch(plt.Circle((0, 0), cav, fill=False, color="tab:red", lw=1))
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    cycle = snap.stem.split("_")[-1].lstrip("0") or "0"
    ax.set_title(f"{run.name}: fluid near the cavity, cycle {cycle}")
    return [save(fig, run.dir / "cavity_flow.png")]


# --------------------------------------------------------------------------- several runs


def load_summary(path: Path) -> dict:
    try:
        summary = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}:{e.lineno}: invalid JSON: {e.msg}") from None
    if not isinstance(summary, dict):
        raise ReportError(f"{path}: expected a JSON object")
    return summary


def number(x) -> float | None:
    return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else None


def case_of(run_dir: Path) -> dict:
    """The run's case.yaml as a dict ({} if absent or unreadable)."""
    path = run_dir / "case.yaml"
    if not path.is_file():
        return {}
    try:
        import yaml  # only needed for runs whose summary.json predates the keys
    except ImportError:
        return {}
    try:
        c = yaml.safe_load(path.read_text())
    except yaml.YAMLError:
        note(f"{path}: not valid YAML, ignored")
        return {}
    return c if isinstance(c, dict) else {}


def test_parameters(run: Run) -> tuple[float, float | None]:
    """(confining stress in Pa, bond tensile strength in N or None if unbonded)."""
    s = run.summary
    sigma3 = number(s.get("confining_stress"))
    has_bond_key = "bond_tensile_strength" in s
    bond = number(s.get("bond_tensile_strength"))
    if sigma3 is None or not has_bond_key:
        c = case_of(run.dir)
        if sigma3 is None:
            if s.get("kind") == "ucs":
                sigma3 = 0.0
            else:
                b = c.get("biaxial")
                sigma3 = number(b.get("confining_stress")) if isinstance(b, dict) else None
                if sigma3 is None:
                    raise ReportError(f"{run.dir}: no confining stress in summary.json or case.yaml")
        if not has_bond_key:
            d = c.get("dem")
            b = d.get("bond") if isinstance(d, dict) else None
            bond = number(b.get("tensile_strength")) if isinstance(b, dict) else None
    return sigma3, bond


def bond_label(bond: float | None) -> str:
    return "unbonded" if bond is None else f"bonds {bond:g} N"


def confinement_label(sigma3: float) -> str:
    return "unconfined (UCS)" if sigma3 == 0 else f"confining stress {sigma3 / 1e3:g} kPa"


def find_runs(parent: Path) -> list[Run]:
    runs = []
    for sub in sorted(p for p in parent.iterdir() if p.is_dir()):
        if (sub / "summary.json").is_file():
            runs.append(Run(sub, load_summary(sub / "summary.json")))
    return runs


def plot_comparison(parent: Path, runs: list[Run]) -> list[Path]:
    """The study's Fig. 9 layout over several biaxial / ucs runs."""
    curves = []  # (sigma3, bond, run, data)
    for run in runs:
        kind = run.summary.get("kind")
        if kind not in ("biaxial", "ucs"):
            note(f"{run.dir}: kind {kind}, not a biaxial or ucs run, skipped")
            continue
        if run.summary.get("status") not in (None, "ok"):
            note(f"{run.dir}: status {run.summary.get('status')!r}, skipped")
            continue
        path = run.dir / "stress_strain.csv"
        try:
            d = read_csv(path, ["axial_strain", "deviatoric_stress"], ["volumetric_strain"])
        except FileNotFoundError:
            note(f"{path}: not found, run skipped")
            continue
        sigma3, bond = test_parameters(run)
        curves.append((sigma3, bond, run, d))
    if not curves:
        raise ReportError(f"{parent}: none of its {len(runs)} run folder(s) is a finished biaxial or ucs run")

    confinements = sorted({c[0] for c in curves})
    bonds = sorted({c[1] for c in curves}, key=lambda b: -1.0 if b is None else b)
    colours = {b: plt.get_cmap("tab10")(i % 10) for i, b in enumerate(bonds)}
    # Two runs with the same confinement and bond strength: tell them apart by name.
    counts: dict[tuple, int] = {}
    for sigma3, bond, _, _ in curves:
        counts[(sigma3, bond)] = counts.get((sigma3, bond), 0) + 1

    rows = len(confinements)
    fig, axes = plt.subplots(rows, 2, figsize=(10.0, 3.8 * rows), squeeze=False)
    letters = "abcdefghijklmnopqrstuvwxyz"
    for i, sigma3 in enumerate(confinements):
        aq, av = axes[i]
        for s3, bond, run, d in sorted((c for c in curves if c[0] == sigma3),
                                       key=lambda c: (-1.0 if c[1] is None else c[1], c[2].name)):
            label = bond_label(bond) + (f" ({run.name})" if counts[(s3, bond)] > 1 else "")
            ea = d["axial_strain"] * 100.0
            aq.plot(ea, d["deviatoric_stress"] / 1e3, "-", color=colours[bond], label=label)
            peak, at = number(run.summary.get("peak_deviatoric_stress")), number(run.summary.get("axial_strain_at_peak"))
            if peak is not None and at is not None:
                aq.plot([at * 100.0], [peak / 1e3], "v", color=colours[bond], markersize=5)
            ev = d.get("volumetric_strain")
            if has_data(ev):
                av.plot(ea, ev * 100.0, "-", color=colours[bond], label=label)
        aq.set_title(f"({letters[2 * i % 26]}) {confinement_label(sigma3)}")
        av.set_title(f"({letters[(2 * i + 1) % 26]}) {confinement_label(sigma3)}")
        aq.set_ylabel("deviatoric stress q (kPa)")
        av.set_ylabel("volumetric strain (%), contraction +")
        av.axhline(0.0, color="black", linewidth=0.6)
        for a in (aq, av):
            a.set_xlabel("axial strain (%)")
            a.grid(True, alpha=0.3)
            a.legend(loc="best", fontsize="small")
    fig.suptitle("biaxial tests: deviatoric stress and volumetric strain against axial strain (v: peak)")
    written = [save(fig, parent / "stress_strain_comparison.png")]

    table = parent / "stress_strain_comparison.csv"
    keys = ["peak_deviatoric_stress", "axial_strain_at_peak", "post_peak_drop", "residual_deviatoric_stress",
            "final_volumetric_strain", "max_volumetric_strain"]
    with table.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "kind", "confining_stress", "bond_tensile_strength"] + keys)
        for sigma3, bond, run, _ in sorted(curves, key=lambda c: (c[0], -1.0 if c[1] is None else c[1], c[2].name)):
            vals = [run.summary.get(k) for k in keys]
            w.writerow([run.dir.name, run.summary.get("kind"), f"{sigma3:g}", "" if bond is None else f"{bond:g}"]
                       + ["" if number(v) is None else f"{v:.6g}" for v in vals])
    written.append(table)
    return written


# --------------------------------------------------------------------------- dispatch

PLOTTERS = {
    "poiseuille": [plot_profile],
    "biaxial": [plot_stress_strain],
    "ucs": [plot_stress_strain],
    "sedimentation": [plot_trajectory, plot_flow_field],
    "permeability": [plot_permeability, plot_flow_field],
    "sand_production": [plot_timeseries, plot_stages, plot_bond_map, plot_cavity_flow],
}


def plot_sanding_comparison(parent: Path, runs: list[Run]) -> list[Path]:
    """Cumulative production against confining stress for several sand
    production runs (the study's Fig. 13), with initiation (square) and
    catastrophic (circle) stresses, and a table of the headline results."""
    rows = []
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for run in runs:
        stages = run.summary.get("stages")
        if run.summary.get("kind") != "sand_production" or not isinstance(stages, list) or not stages:
            continue
        sigma = np.array([st.get("stress", np.nan) for st in stages], float) / 1e3
        produced = np.cumsum([st.get("produced", 0) for st in stages])
        line, = ax.plot(sigma, produced, "o-", ms=4, label=run.dir.name)
        for key, marker in (("initiation_stress", "s"), ("catastrophic_stress", "o")):
            v = number(run.summary.get(key))
            if v is not None:
                k = int(np.argmin(np.abs(sigma - v / 1e3)))
                ax.plot([sigma[k]], [produced[k]], marker, mfc="none", mec=line.get_color(), ms=11)
        spec = run.summary.get("specimen", {})
        rows.append([run.dir.name, run.summary.get("status"), spec.get("cavity_diameter_m"),
                     spec.get("grains_after_drilling"), run.summary.get("initiation_stress"),
                     run.summary.get("catastrophic_stress"), run.summary.get("produced_total")])
    if not rows:
        plt.close(fig)
        return []
    ax.set_xlabel("confining stress (kPa)")
    ax.set_ylabel("produced grains (cumulative)")
    counts_from_zero(ax)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("sand production against stress (square: initiation, circle: catastrophic)")
    written = [save(fig, parent / "sanding_comparison.png")]
    table = parent / "sanding_comparison.csv"
    with table.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "status", "cavity_diameter", "grains_after_drilling", "initiation_stress",
                    "catastrophic_stress", "produced_total"])
        for r in rows:
            w.writerow(["" if v is None else v for v in r])
    written.append(table)
    return written


# The study's UCS of its bonded models (Table 3), keyed by bond strength in N
# (tensile = shear). The OCR of the table reads 47.20 / 47.29 and "87 70" /
# "07.79" for the two cavities of B2 and B3; one specimen per bond strength was
# tested, so both rows are the same value: 47.29 and 87.79 kPa.
STUDY_UCS_PA = {50.0: 10.65e3, 500.0: 47.29e3, 5000.0: 87.79e3}

SANDING_STRENGTH_COLUMNS = ["run", "bond_n", "cavity_m", "ucs_pa", "ucs_source", "normalised_ucs",
                            "initiation_pa", "initiation_ratio", "catastrophic_pa", "catastrophic_ratio",
                            "status", "highest_stress_pa"]


def sand_parameters(run: Run) -> tuple[bool, float | None, float | None]:
    """(bond known, bond tensile strength in N or None if unbonded, cavity
    diameter in m) of a sand production run. Its summary.json has the cavity
    but not the bond, so the bond comes from case.yaml: without one, whether
    the run was bonded is unknown (False, None, cavity)."""
    s = run.summary
    spec = s.get("specimen")
    cavity = number(spec.get("cavity_diameter_m")) if isinstance(spec, dict) else None
    c = case_of(run.dir)
    d = c.get("dem") if isinstance(c.get("dem"), dict) else {}
    if cavity is None and isinstance(d.get("specimen"), dict):
        cavity = number(d["specimen"].get("cavity_diameter"))
    if "bond_tensile_strength" in s:
        return True, number(s.get("bond_tensile_strength")), cavity
    if not c:
        return False, None, cavity
    b = d.get("bond")
    return True, (number(b.get("tensile_strength")) if isinstance(b, dict) else None), cavity


def measured_ucs(runs: list[Run]) -> dict[float, tuple[float, str]]:
    """UCS (Pa) per bond strength from the finished ucs runs among `runs`, with
    the source named after them ("run:NAME"; several runs of one bond strength
    are averaged, "runs:A+B")."""
    found: dict[float, list[tuple[float, str]]] = {}
    for run in runs:
        if run.summary.get("kind") != "ucs" or run.summary.get("status") not in (None, "ok"):
            continue
        ucs = number(run.summary.get("ucs"))
        _, bond = test_parameters(run)
        if ucs is None or bond is None:
            continue
        found.setdefault(bond, []).append((ucs, run.dir.name))
    return {b: (sum(u for u, _ in v) / len(v), ("run:" if len(v) == 1 else "runs:") + "+".join(n for _, n in v))
            for b, v in found.items()}


def _stress_ratios(rows: list[dict], key: str, ref: dict | None) -> None:
    """Fills row[key + '_ratio'] (exact, both stresses known) or row[key +
    '_bound'] ((value, +1) a lower bound: the run's stress was not reached by
    its highest level; (value, -1) an upper bound: the reference's was not)."""
    for r in rows:
        r[key + "_ratio"], r[key + "_bound"] = None, None
        if ref is None:
            continue
        v, v_ref = r[key], ref[key]
        if v is not None and v_ref is not None:
            r[key + "_ratio"] = v / v_ref
        elif v is None and v_ref is not None and r["highest"]:
            r[key + "_bound"] = (r["highest"] / v_ref, +1)
        elif v is not None and v_ref is None and ref["highest"]:
            r[key + "_bound"] = (v / ref["highest"], -1)


def plot_sanding_strength(parent: Path, runs: list[Run]) -> list[Path]:
    """The study's Figs. 19 and 20: catastrophic and initiation stress ratios
    against the normalised UCS, one line per cavity diameter. Normalised UCS =
    UCS / UCS of the weakest bonds; a stress ratio = the run's stress / that of
    the run with the weakest bonds and the same cavity. The UCS of a bond
    strength comes from the ucs runs in the folder, else the study's Table 3.
    A stress never reached in a run's schedule gives no ratio: the CSV leaves
    it empty and the figure draws the bound it implies, with an arrow."""
    bonded: list[dict] = []
    left_out: list[str] = []
    for run in runs:
        if run.summary.get("kind") != "sand_production":
            continue
        known, bond, cavity = sand_parameters(run)
        if not known:
            note(f"{run.dir}: no case.yaml, bond strength unknown: left out of Figs. 19/20")
            continue
        if bond is None:
            left_out.append(run.dir.name)
            continue
        if cavity is None:
            note(f"{run.dir}: no cavity diameter in summary.json or case.yaml: left out of Figs. 19/20")
            continue
        stages = run.summary.get("stages")
        levels = [number(st.get("stress")) for st in stages if isinstance(st, dict)] if isinstance(stages, list) else []
        levels = [v for v in levels if v is not None]
        bonded.append({"run": run, "name": run.dir.name, "bond": bond, "cavity": round(cavity, 9),
                       "status": run.summary.get("status"),
                       "initiation": number(run.summary.get("initiation_stress")),
                       "catastrophic": number(run.summary.get("catastrophic_stress")),
                       "highest": max(levels) if levels else None, "first": min(levels) if levels else None})
    if left_out:
        note(f"unbonded run(s) {', '.join(left_out)}: no UCS, left out of Figs. 19/20")
    if not bonded:
        return []

    measured = measured_ucs(runs)
    for r in bonded:
        if r["bond"] in measured:
            r["ucs"], r["source"] = measured[r["bond"]]
        elif r["bond"] in STUDY_UCS_PA:
            r["ucs"], r["source"] = STUDY_UCS_PA[r["bond"]], "study"
        else:
            r["ucs"], r["source"] = None, ""
            note(f"{r['run'].dir}: no ucs run for {r['bond']:g} N bonds and none in the study: no normalised UCS")
    sources = {r["bond"]: (r["ucs"], r["source"]) for r in bonded}
    for b in sorted(sources):
        u, src = sources[b]
        if u is not None:
            note(f"UCS of {b:g} N bonds: {u / 1e3:.4g} kPa, "
                 + ("the study's (Table 3; no ucs run of this bond strength here)" if src == "study" else f"from {src[src.index(':') + 1:]}"))
    if len({src == "study" for u, src in sources.values() if u is not None}) > 1:
        note("the UCS values mix ucs runs and the study's Table 3: the normalised UCS compares different specimens")

    # The weakest model is the weakest bonds of the folder, for every cavity,
    # so that both axes are normalised by the same (B1) model.
    weakest = min(r["bond"] for r in bonded)
    ucs_ref = sources[weakest][0]
    for r in bonded:
        r["nucs"] = r["ucs"] / ucs_ref if r["ucs"] is not None and ucs_ref else None
    cavities = sorted({r["cavity"] for r in bonded})
    for cav in cavities:
        rows = sorted((r for r in bonded if r["cavity"] == cav), key=lambda r: (r["bond"], r["name"]))
        refs = [r for r in rows if r["bond"] == weakest]
        if not refs:
            note(f"cavity {cav * 1e3:g} mm: no run with {weakest:g} N bonds, no stress ratios")
        elif len(refs) > 1:
            note(f"cavity {cav * 1e3:g} mm: {len(refs)} runs with {weakest:g} N bonds, ratios against {refs[0]['name']}")
        for key in ("initiation", "catastrophic"):
            _stress_ratios(rows, key, refs[0] if refs else None)
    for r in sorted(bonded, key=lambda r: (r["cavity"], r["bond"], r["name"])):
        for key in ("initiation", "catastrophic"):
            if r[key] is None:
                by = f"{r['highest'] / 1e3:g} kPa" if r["highest"] else "its first stage"
                failed = "" if r["status"] in (None, "ok") else f" (status {r['status']}: the run stopped in the next stage)"
                note(f"{r['name']}: {key} stress not reached by {by}{failed}: no {key} ratio")
    # Sanding in the first stage only says the onset is at or below that
    # level: the schedule cannot resolve it (all runs alike give ratio 1).
    at_first = [r["name"] for r in bonded if r["initiation"] is not None and r["initiation"] == r["first"]]
    if at_first:
        note(f"initiation at the first stress level of the schedule (an upper bound of the onset): {', '.join(at_first)}")

    written = []
    letters = {"catastrophic": ("19", "catastrophic"), "initiation": ("20", "initiation")}
    colours = {cav: plt.get_cmap("tab10")(i % 10) for i, cav in enumerate(cavities)}
    # Lines of equal ratios lie on each other: a marker and dash per cavity.
    styles = {cav: (["o", "s", "D", "^"][i % 4], ["-", "--", "-.", ":"][i % 4], 7 + 3 * (i % 2) if i < 2 else 6)
              for i, cav in enumerate(cavities)}
    for key in ("catastrophic", "initiation"):
        fig_no, word = letters[key]
        fig, ax = plt.subplots(figsize=(7.0, 6.0))
        top = 1.0  # the highest point or arrow tip: autoscaling ignores annotations
        for cav in cavities:
            rows = sorted((r for r in bonded if r["cavity"] == cav and r["nucs"] is not None), key=lambda r: r["nucs"])
            exact = [r for r in rows if r[key + "_ratio"] is not None]
            col = colours[cav]
            marker, dash, size = styles[cav]
            bounds = [r for r in rows if r[key + "_bound"] is not None]
            ax.plot([r["nucs"] for r in exact], [r[key + "_ratio"] for r in exact], marker=marker, linestyle=dash,
                    ms=size, mfc="none", mew=1.5, color=col,
                    label=f"cavity {cav * 1e3:g} mm" + ("" if exact or bounds else " (no ratio)"))
            top = max([top] + [r[key + "_ratio"] for r in exact])
            for r in rows:
                b = r[key + "_bound"]
                if b is None:
                    continue
                y, sign = b
                top = max(top, y * 1.35)
                # An arrow from the bound towards where the true ratio lies.
                ax.plot([r["nucs"]], [y], "^" if sign > 0 else "v", mfc="none", mec=col, ms=9)
                ax.annotate("", xy=(r["nucs"], y * (1.35 if sign > 0 else 1 / 1.35)), xytext=(r["nucs"], y),
                            arrowprops=dict(arrowstyle="->", color=col))
                who = r if sign > 0 else next(x for x in rows if x["bond"] == weakest)
                failed = "" if who["status"] in (None, "ok") else "\n(failed in the next stage)"
                ax.annotate(f"{who['name']}: not reached\nby {who['highest'] / 1e3:g} kPa{failed}", (r["nucs"], y),
                            textcoords="offset points", xytext=(6, -4 if sign > 0 else 4), fontsize=7, color=col,
                            va="top" if sign > 0 else "bottom")
        missing = [r["name"] for r in bonded if r["nucs"] is not None and r[key + "_ratio"] is None
                   and r[key + "_bound"] is None]
        lines = []
        for b in sorted(sources):
            u, src = sources[b]
            if u is not None:
                lines.append(f"{b:g} N: UCS {u / 1e3:.4g} kPa ({'study, Table 3' if src == 'study' else src})")
        if left_out:
            lines.append(f"unbonded, no UCS, left out: {', '.join(left_out)}")
        if missing:
            lines.append(f"no ratio (reference or run not reached): {', '.join(missing)}")
        if key == "initiation" and at_first:
            lines.append(f"sanding from the first level (onset at or below it): {', '.join(at_first)}")
        # Below the axes, where it cannot hide a point.
        ax.text(0.0, -0.13, "\n".join(lines), transform=ax.transAxes, va="top", fontsize=7)
        ax.set_xlabel(f"normalised UCS  (UCS / UCS of the {weakest:g} N model)")
        ax.set_ylabel(f"{word} stress ratio  (/ {weakest:g} N model, same cavity)")
        ax.set_xlim(left=0)
        ax.set_ylim(0, 1.15 * top)
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            # "best": a fixed corner hid the strongest model's point when its
            # ratio stays near 1 (the 12 mm line of the reduced sweep).
            ax.legend(loc="best")
        ax.set_title(f"{word} stress ratio against normalised UCS (the study's Fig. {fig_no})")
        written.append(save(fig, parent / f"sanding_fig{fig_no}_{word}.png"))

    table = parent / "sanding_strength.csv"

    def cell(x):
        return "" if x is None else f"{x:.6g}"
    with table.open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")  # not csv's default \r\n: read by shell tools and tests
        w.writerow(SANDING_STRENGTH_COLUMNS)
        for r in sorted(bonded, key=lambda r: (r["cavity"], r["bond"], r["name"])):
            w.writerow([r["name"], cell(r["bond"]), cell(r["cavity"]), cell(r["ucs"]), r["source"], cell(r["nucs"]),
                        cell(r["initiation"]), cell(r["initiation_ratio"]), cell(r["catastrophic"]),
                        cell(r["catastrophic_ratio"]), r["status"] or "", cell(r["highest"])])
    written.append(table)
    return written


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(f"usage: {Path(argv[0]).name} DIR", file=sys.stderr)
        return 2
    run_dir = Path(argv[1])
    try:
        if not run_dir.is_dir():
            raise ReportError(f"{run_dir}: no such run folder")
        summary_path = run_dir / "summary.json"
        if not summary_path.is_file():
            runs = find_runs(run_dir)
            if not runs:
                raise ReportError(f"{run_dir}: neither a run folder (no summary.json) nor a folder of run folders "
                                  "(no subfolder holds one)")
            written = plot_sanding_comparison(run_dir, runs)
            written += plot_sanding_strength(run_dir, runs)
            if any(r.summary.get("kind") in ("biaxial", "ucs") for r in runs) or not written:
                # The sand production runs are drawn above: no "skipped" note for each.
                written += plot_comparison(run_dir, [r for r in runs if r.summary.get("kind") != "sand_production"]
                                           if written else runs)
            for p in written:
                print(p)
            return 0
        summary = load_summary(summary_path)
        kind = summary.get("kind")
        if kind is None:
            raise ReportError(f"{summary_path}: no \"kind\" key")
        if kind not in PLOTTERS:
            raise ReportError(f"{summary_path}: unknown kind {kind!r} (known: {', '.join(PLOTTERS)})")
        run = Run(run_dir, summary)
        written: list[Path] = []
        for plot in PLOTTERS[kind]:
            written += plot(run)
        if not written:
            note(f"{run_dir}: nothing to plot for kind {kind}")
        for p in written:
            print(p)
        return 0
    except ReportError as e:
        note(str(e))
        return 1
    except OSError as e:
        note(f"{e.filename or run_dir}: {e.strerror or e}")
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
