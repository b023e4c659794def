#!/usr/bin/python3
"""tools/plot_report.py's reader of the orchestrator's VTK snapshots.

The reference files in data/ were written by the orchestrator of the commit
that added them (zlib-compressed binary arrays), running cases/ci/sedimentation.yaml at
its first exchange (cycle 968, t = 1.0667 ms): a 100 x 300 lattice of 0.2 mm
and one disc of 2.5 mm drawn as a 24-gon. VTK 9.1's own XML readers read
them without error and give the same values bit for bit (checked by hand;
VTK is not a dependency). What the test checks has an exact answer:

* the solid fraction is the exact covered area, so it sums to pi r^2 / h^2
  (hydraulic_radius_multiplier 1.0) to rounding;
* the fluid was set at 1000 kg/m3 and the lattice conserves mass, so the
  density sums to 3e7 to rounding;
* the 24 corners lie 1.25 mm from the disc's centre in the case's
  trajectory.csv at that time, and the grain's velocity is the one there.

    plot_report_vtk_test.py PATH/TO/plot_report.py
"""
import base64
import importlib.util
import math
import sys
import unittest
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data"
report = None


def load(path):
    spec = importlib.util.spec_from_file_location("plot_report", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["plot_report"] = module  # its dataclasses look themselves up there
    spec.loader.exec_module(module)
    return module


class Snapshots(unittest.TestCase):
    def test_the_fluid_covers_the_disc_and_keeps_its_mass(self):
        text = (DATA / "sedimentation_fluid_0000000968.vti").read_text()
        a = report._vtk_arrays(text)
        for name, size in (("density", 30000), ("pressure", 30000), ("velocity", 90000), ("solid_fraction", 30000)):
            self.assertEqual(a[name].size, size, name)
        covered = math.pi * 1.25e-3 ** 2 / 2e-4 ** 2
        self.assertAlmostEqual(a["solid_fraction"].sum() / covered, 1.0, delta=1e-12)
        self.assertTrue(((a["solid_fraction"] >= 0) & (a["solid_fraction"] <= 1)).all())
        self.assertAlmostEqual(a["density"].sum() / 3e7, 1.0, delta=1e-12)
        self.assertEqual(float(abs(a["velocity"][2::3]).max()), 0.0)  # z

    def test_the_disc_is_a_24_gon_of_its_radius_where_the_trajectory_puts_it(self):
        a = report._vtk_arrays((DATA / "sedimentation_particles_0000000968.vtp").read_text())
        points = a["_points"]
        self.assertEqual(points.shape, (24, 3))
        x, y = 0.01, 0.039999343838888354  # trajectory.csv, t = 1.0667 ms
        for px, py, pz in points:
            self.assertAlmostEqual(math.hypot(px - x, py - y), 1.25e-3, delta=1e-15)
            self.assertEqual(pz, 0.0)
        self.assertEqual(list(a["connectivity"]), list(range(24)))
        self.assertEqual(list(a["offsets"]), [24])
        self.assertEqual(list(a["id"]), [0])
        self.assertEqual(a["velocity"][1], -0.001102758042630533)

    def test_the_other_layouts_of_the_format(self):
        # ASCII, as runs before the binary files wrote them.
        ascii_text = '<DataArray type="Float64" Name="p" NumberOfComponents="1" format="ascii">\n1 2.5 -3\n</DataArray>'
        self.assertEqual(list(report._vtk_arrays(ascii_text)["p"]), [1, 2.5, -3])
        # Uncompressed binary: a UInt32 byte count and the data, each base64 on its own.
        raw = b"".join(v.to_bytes(8, "little", signed=True) for v in (-2, 0, 1 << 40))
        body = base64.b64encode(len(raw).to_bytes(4, "little")).decode() + base64.b64encode(raw).decode()
        plain = f'<DataArray type="Int64" Name="k" NumberOfComponents="1" format="binary">{body}</DataArray>'
        self.assertEqual(list(report._vtk_arrays(plain)["k"]), [-2, 0, 1 << 40])
        # Compressed, no data at all: a header of three words and nothing after it.
        head = base64.b64encode(b"".join(w.to_bytes(4, "little") for w in (0, 32768, 0))).decode()
        empty = ('<VTKFile compressor="vtkZLibDataCompressor"><DataArray type="Float64" Name="e" '
                 f'NumberOfComponents="1" format="binary">{head}</DataArray></VTKFile>')
        self.assertEqual(report._vtk_arrays(empty)["e"].size, 0)


if __name__ == "__main__":
    report = load(sys.argv.pop(1))
    unittest.main()
