#!/usr/bin/python3
"""tools/biaxial_seeds.py on synthetic biaxial runs whose paired differences
are chosen by hand, so every figure it prints can be checked against
arithmetic done here.

    biaxial_seeds_test.py PATH/TO/biaxial_seeds.py
"""
import csv
import json
import math
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

TOOL = None


def write_run(root, name, seed, confining_pa, bond_n, volumetric, peak_pa=1e5, kind="biaxial"):
    """A finished run folder with the files the tool reads. `volumetric` maps
    axial strain to volumetric strain (dilation negative)."""
    d = Path(root) / name
    d.mkdir()
    summary = {
        "kind": kind,
        "status": "ok",
        "confining_stress": confining_pa,
        "bond_tensile_strength": bond_n or None,
        "bond_model": "contact" if bond_n else None,
        "bond_shear_law": "constant" if bond_n else None,
        "peak_deviatoric_stress": peak_pa,
        "bonds_broken_tensile": 7 if bond_n else None,
        "bonds_broken_shear": 3 if bond_n else None,
    }
    (d / "summary.json").write_text(json.dumps(summary))
    (d / "case.yaml").write_text(f"name: {name}\nkind: {kind}\nseed: {seed}\n")
    with open(d / "stress_strain.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["axial_strain", "volumetric_strain", "deviatoric_stress"])
        for e, v in volumetric:
            w.writerow([e, v, 0])
    return str(d)


def curve(final, late_extra=0.0):
    """Volumetric strain against axial strain: contraction first, then
    dilation to `final` at 10 %; the rows at 8 % and 9 % are `final + late_extra`
    so that the large-strain mean differs from the last row."""
    return [(0.0, 0.0), (0.02, 0.004), (0.05, final / 2), (0.08, final + late_extra),
            (0.09, final + late_extra), (0.10, final)]


class BiaxialSeeds(unittest.TestCase):
    def run_tool(self, dirs, tmp):
        png, out_csv = Path(tmp) / "seeds.png", Path(tmp) / "seeds.csv"
        p = subprocess.run([sys.executable, TOOL, str(png), str(out_csv), *dirs],
                           capture_output=True, text=True)
        return p, png, out_csv

    def test_paired_differences_mean_sd_and_t(self):
        with tempfile.TemporaryDirectory() as tmp:
            dirs = []
            # Unbonded minus bonded at the last row: +1.0, +0.5, +2.0 % (seeds 1-3).
            for seed, (u, b) in {1: (-0.05, -0.06), 2: (-0.04, -0.045), 3: (-0.05, -0.07)}.items():
                dirs.append(write_run(tmp, f"s{seed}_U", seed, 5e4, 0, curve(u), peak_pa=1.0e5))
                dirs.append(write_run(tmp, f"s{seed}_B", seed, 5e4, 500, curve(b, late_extra=0.01),
                                      peak_pa=1.5e5 if seed != 2 else 0.9e5))
            p, png, out_csv = self.run_tool(dirs, tmp)
            self.assertEqual(p.returncode, 0, p.stderr)
            diffs = [1.0, 0.5, 2.0]
            mean = sum(diffs) / 3
            sd = math.sqrt(sum((x - mean) ** 2 for x in diffs) / 2)
            t = mean / (sd / math.sqrt(3))
            last = [l for l in p.stdout.splitlines() if "last row" in l]
            self.assertEqual(len(last), 1, p.stdout)
            self.assertIn(f"n 3, mean {mean:+.3f} %, sd {sd:.3f} %", last[0])
            self.assertIn(f"t {t:+.2f}, bonded more dilated in 3 of 3", last[0])
            # Over 8-10 % the bonded curve is 1 % less dilated on two of its three rows.
            late_diffs = [x - 2.0 / 3 for x in diffs]
            late_mean = sum(late_diffs) / 3
            late = [l for l in p.stdout.splitlines() if "axial strain >=" in l]
            self.assertIn(f"mean {late_mean:+.3f} %", late[0])
            self.assertIn("bonded more dilated in 2 of 3", late[0])
            self.assertIn("peak above the unbonded one's in 2 of 3", p.stdout)
            self.assertTrue(png.stat().st_size > 0)
            with open(out_csv) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), 6)
            b1 = next(r for r in rows if r["run"] == "s1_B")
            self.assertEqual(int(b1["bonds_broken"]), 10)
            self.assertAlmostEqual(float(b1["final_volumetric_strain"]), -0.06)

    def test_a_bonded_run_without_its_unbonded_partner_is_left_out(self):
        with tempfile.TemporaryDirectory() as tmp:
            dirs = [write_run(tmp, "s1_U", 1, 5e4, 0, curve(-0.05)),
                    write_run(tmp, "s1_B", 1, 5e4, 500, curve(-0.06)),
                    write_run(tmp, "s2_B", 2, 5e4, 500, curve(-0.06)),
                    # Same seed, other confinement: not a partner of s1_U.
                    write_run(tmp, "s1_B100", 1, 1e5, 500, curve(-0.06))]
            p, _, _ = self.run_tool(dirs, tmp)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("no unbonded run for seed 2 at 50 kPa; s2_B left out", p.stdout)
            self.assertIn("no unbonded run for seed 1 at 100 kPa; s1_B100 left out", p.stdout)
            self.assertIn("n 1, mean +1.000 %", p.stdout)

    def test_a_run_of_another_kind_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            dirs = [write_run(tmp, "ucs", 1, 0, 500, curve(-0.05), kind="ucs")]
            p, _, _ = self.run_tool(dirs, tmp)
            self.assertNotEqual(p.returncode, 0)
            self.assertIn("is not a finished biaxial run", p.stderr)


if __name__ == "__main__":
    TOOL = sys.argv.pop(1)
    unittest.main()
