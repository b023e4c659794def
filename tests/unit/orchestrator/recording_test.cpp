// The particle snapshot writer: a DemState with outlines becomes a VTK
// PolyData file whose polygons have the grains' areas (a square given by its
// corners; a disc drawn as a 24-gon, area 12 r^2 sin(pi / 12)), one cell per
// grain with its id, and a state without outlines is refused. A CSV file
// continued after a checkpoint: cut back to its size then, appended to, its
// size counted right before its first new row. A write that fails (a full
// disk) is an error with its cause. The snapshots' binary arrays: base64 as
// RFC 4648's examples have it, and zlib blocks that give back every byte
// across a block's end, read by the tests' own reader.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bdl/orchestrator/recording.hpp"
#include "bdl/orchestrator/vtk_xml.hpp"
#include "bdl/test/files.hpp"
#include "bdl/test/vtk.hpp"

namespace bdl::orchestrator {
namespace {

using test::vtk_array;

// Grain 4: the unit square; grain 9: a disc of radius 0.5.
v1::DemState square_and_disc() {
  v1::DemState s;
  s.add_id(4);
  s.add_id(9);
  for (int k = 0; k < 2; ++k) {
    s.add_vx(0.1 * k);
    s.add_vy(0.0);
    s.add_omega(0.0);
    s.add_angle(0.3);
    s.add_broken_bond_fraction(0.5 * k);
  }
  s.add_x(0.5);
  s.add_y(0.5);
  s.add_x(3.0);
  s.add_y(1.0);
  for (auto [x, y] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}) {
    s.add_outline_x(x);
    s.add_outline_y(y);
  }
  s.add_outline_offset(0);
  s.add_outline_offset(4);
  s.add_outline_offset(4);
  s.add_radius(0.0);
  s.add_radius(0.5);
  return s;
}

TEST(Recording, ParticleSnapshotsHaveTheGrainsAreas) {
  test::TempDir tmp("bdl-vtp");
  v1::DemState s = square_and_disc();
  const std::string path = (tmp.path() / "p.vtp").string();
  write_particles_vtp(path, s);
  const std::string text = test::slurp(path);
  EXPECT_NE(text.find("NumberOfPolys=\"2\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfPoints=\"28\""), std::string::npos);
  const std::vector<double> p = test::vtk_points(text);
  ASSERT_EQ(p.size(), 28u * 3);
  const auto offsets = vtk_array(text, "offsets");
  ASSERT_EQ(offsets, (std::vector<double>{4, 28}));
  const auto area = [&](std::size_t a, std::size_t b) {
    double s2 = 0;
    for (std::size_t i = a; i < b; ++i) {
      const std::size_t j = i + 1 < b ? i + 1 : a;
      s2 += p[3 * i] * p[3 * j + 1] - p[3 * j] * p[3 * i + 1];
    }
    return 0.5 * s2;
  };
  EXPECT_NEAR(area(0, 4), 1.0, 1e-12);
  EXPECT_NEAR(area(4, 28), 12 * 0.25 * std::sin(std::numbers::pi / 12), 1e-9);
  EXPECT_EQ(vtk_array(text, "id"), (std::vector<double>{4, 9}));
  EXPECT_EQ(vtk_array(text, "broken_bond_fraction"), (std::vector<double>{0, 0.5}));
  s.clear_outline_offset();
  EXPECT_THROW(write_particles_vtp(path, s), std::runtime_error);
}

TEST(Recording, ACsvFileContinuedFromACheckpointIsCutBackAndAppendedTo) {
  test::TempDir tmp("bdl-csv");
  const std::string path = (tmp.path() / "t.csv").string();
  const std::vector<std::string> columns{"cycle", "produced"};
  std::uint64_t at_checkpoint = 0;
  {
    CsvWriter w(path, columns);
    w.row({1.0, 0.0});
    at_checkpoint = w.bytes();
    w.row({2.0, 3.0});  // written after the checkpoint: dropped on resume
  }
  EXPECT_EQ(at_checkpoint, std::string("cycle,produced\n1,0\n").size());
  {
    CsvWriter w = CsvWriter::continuing(path, columns, at_checkpoint);
    EXPECT_EQ(w.bytes(), at_checkpoint) << "before any new row";
    w.row({2.0, 4.0});
    EXPECT_EQ(w.bytes(), at_checkpoint + 4);
  }
  EXPECT_EQ(test::slurp(path), "cycle,produced\n1,0\n2,4\n");
  EXPECT_THROW(CsvWriter::continuing(path, columns, 1000), std::runtime_error);  // longer than the file
  EXPECT_THROW(CsvWriter::continuing(path, {"cycle", "time"}, at_checkpoint), std::runtime_error);
}

// DESIGN.md §5: exit status 0 only when every output is written. /dev/full
// takes the open and fails every write with ENOSPC, as a full disk does; a
// small file fails only at its last flush, which is what must not be missed.
TEST(Recording, AWriteToAFullDiskIsAnErrorNotALostFile) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  const auto fails_with_its_cause = [](const std::function<void()>& write) {
    try {
      write();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("cannot write /dev/full: No space left on device"), std::string::npos)
          << e.what();
      return true;
    }
    return false;
  };
  EXPECT_TRUE(fails_with_its_cause([] { CsvWriter w("/dev/full", {"cycle", "produced"}); })) << "the header row";
  EXPECT_TRUE(fails_with_its_cause([] { write_particles_vtp("/dev/full", square_and_disc()); })) << "a snapshot";
  EXPECT_TRUE(fails_with_its_cause([] { PvdCollection("/dev/full").add(0.5, "particles_0000000001.vtp"); }))
      << "a collection";
}

TEST(Recording, Base64IsRfc4648s) {
  const auto b64 = [](const std::string& s) {
    return vtk::base64({reinterpret_cast<const unsigned char*>(s.data()), s.size()});
  };
  // RFC 4648, section 10.
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  const unsigned char high[] = {0xfb, 0xff, 0xbf};
  EXPECT_EQ(vtk::base64(high), "+/+/");
}

// Sizes on both sides of the 32 KiB block (4096 doubles), none at all, and
// three blocks and a part: each array comes back bit for bit.
TEST(Recording, CompressedArraysComeBackWhole) {
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{4095}, std::size_t{4096},
                              std::size_t{4097}, std::size_t{3 * 4096 + 17}}) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = std::sin(0.37 * static_cast<double>(i)) * 1e3 + 
                                                (i % 7 == 0 ? 0 : 1e-9 * static_cast<double>(i));
    std::ostringstream out;
    out << "<VTKFile " << vtk::kFileAttributes << ">\n";
    vtk::data_array(out, "v", 1, v);
    const auto back = vtk_array(out.str(), "v");
    ASSERT_EQ(back.size(), n) << n;
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(back[i], v[i]) << "entry " << i << " of " << n;
  }
  std::vector<std::int64_t> ids{-3, 0, 7, std::int64_t{1} << 40};
  std::ostringstream out;
  out << "<VTKFile " << vtk::kFileAttributes << ">\n";
  vtk::data_array(out, "ids", 1, ids);
  EXPECT_EQ(vtk_array(out.str(), "ids"), (std::vector<double>{-3, 0, 7, 1099511627776.0}));
}

}  // namespace
}  // namespace bdl::orchestrator
