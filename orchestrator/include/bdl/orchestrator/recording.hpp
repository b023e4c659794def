// Writing a run folder (DESIGN.md section 6): case.yaml, summary.json,
// timeseries.csv, events.csv, vtk/. Files are replaced whole (written to a
// temporary name, then renamed), CSV rows are flushed as written.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bdl/v1/bdl.pb.h"

namespace bdl::orchestrator {

// The time-series columns of DESIGN.md section 6, in order.
const std::vector<std::string>& timeseries_columns();
// The events.csv columns.
const std::vector<std::string>& events_columns();

// A run on the LIGGGHTS backend keeps the script it read under this name in
// its folder: case.yaml names the script by path only.
inline constexpr const char* kLiggghtsScriptCopy = "liggghts.in";

class RunFolder {
 public:
  // Creates the folder (and parents). Throws std::runtime_error when it cannot.
  explicit RunFolder(std::string dir);

  const std::string& dir() const { return dir_; }
  std::string path(const std::string& name) const;

  // Removes the outputs a previous run may have left (the files of section 6,
  // profile.csv, lbm_server.log, the socket, vtk/), so that nothing stale is
  // mistaken for a result of this run.
  void remove_previous_outputs() const;

  // Keeps `stem`.log of an earlier session as `stem`.K.log (the first free K
  // from 1), so that a resumed run does not overwrite it.
  void keep_previous_log(const std::string& stem) const;

  // Writes `name` whole: to a temporary file first, then renamed over it.
  void write_file(const std::string& name, const std::string& text) const;

  // Takes the folder for this process (an exclusive lock on DIR/.run.lock,
  // held until the RunFolder is destroyed). Throws std::runtime_error naming
  // the holder's pid when another run has it: two runs in one folder would
  // remove each other's sockets and outputs.
  void claim();

 private:
  struct Lock {
    int fd = -1;
    Lock() = default;
    Lock(const Lock&) = delete;
    Lock& operator=(const Lock&) = delete;
    Lock(Lock&& o) noexcept : fd(o.fd) { o.fd = -1; }
    Lock& operator=(Lock&& o) noexcept;
    ~Lock();
  };
  std::string dir_;
  Lock lock_;
};

// A CSV file whose rows are flushed as written. Empty optionals are empty cells.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  // Goes on with a file written before (a resumed run): cut back to its first
  // `bytes` (what it held at the checkpoint), then appended to. Throws
  // std::runtime_error when the file is shorter or does not start with the
  // header of `columns`.
  static CsvWriter continuing(const std::string& path, const std::vector<std::string>& columns, std::uint64_t bytes);
  void row(const std::vector<std::optional<double>>& values);
  void row_text(const std::vector<std::string>& cells);
  std::size_t columns() const { return columns_; }
  std::uint64_t bytes();  // written so far (header included)

 private:
  CsvWriter() = default;
  std::string path_;
  std::ofstream out_;
  std::size_t columns_ = 0;
};

// A row of timeseries.csv by column name; unset columns stay empty.
class TimeseriesRow {
 public:
  TimeseriesRow& set(const std::string& column, double value);
  std::vector<std::optional<double>> values() const;

 private:
  std::vector<std::optional<double>> values_ = std::vector<std::optional<double>>(timeseries_columns().size());
};

// The columns every DEM kind takes from the adapter's status as they are:
// cycle, time, mean_stress, sxx, syy, sxy, the three bond counts and
// kinetic_energy. The caller adds what its kind knows (the confining stress,
// the zone radii, the fluid columns).
TimeseriesRow dem_status_row(const bdl::v1::DemStatus& status);

// Number formatting shared by the CSV and JSON outputs: shortest round-trip.
std::string format_number(double v);

// ParaView image data (.vti, zlib-compressed binary) of a fluid field, cell data as points at
// the cell centres: density, pressure, velocity, solid_fraction.
void write_fluid_vti(const std::string& path, const bdl::v1::FieldReply& field);

// ParaView polygon data (.vtp, zlib-compressed binary) of the grains of a DemState asked
// with outlines: one polygon per grain (a disc as a 24-gon), cell data id,
// velocity, angular_velocity, broken_bond_fraction.
void write_particles_vtp(const std::string& path, const bdl::v1::DemState& state);

// A .pvd collection: one entry per snapshot, rewritten whole at every add.
class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  void add(double time_s, const std::string& relative_file);
  using Entries = std::vector<std::pair<double, std::string>>;
  const Entries& entries() const { return entries_; }
  // A resumed run's collection: the entries it had at the checkpoint (the
  // file is rewritten at the next add).
  void restore(Entries entries) { entries_ = std::move(entries); }

 private:
  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;
};

// A series of VTK snapshots every `every` cycles (0 = none) in vtk/, listed in
// one .pvd collection there. The caller asks its server for the data when
// due() says so.
class SnapshotSeries {
 public:
  bool enabled() const { return every_ > 0; }
  // A snapshot is due at `cycle` when `every` cycles have passed since the
  // last one, or, with `last` (the run's final state, or the state it failed
  // in), when none was written at `cycle` yet.
  bool due(std::uint64_t cycle, bool last = false) const {
    return every_ > 0 && (cycle >= next_ || (last && last_ != cycle));
  }
  // For checkpoints: the next cycle due and the collection's entries.
  std::uint64_t next_due() const { return next_; }
  PvdCollection::Entries entries() const { return pvd_ ? pvd_->entries() : PvdCollection::Entries{}; }
  void restore(std::uint64_t next_due, PvdCollection::Entries entries) {
    next_ = next_due;
    if (pvd_) pvd_->restore(std::move(entries));
  }

 protected:
  SnapshotSeries(const RunFolder& folder, const std::string& collection, std::int64_t every);
  std::string path_of(const std::string& file) const;
  // After `file` (in vtk/) was written: listed at `time_s`, the next one due
  // `every` cycles after `cycle`.
  void listed(const std::string& file, double time_s, std::uint64_t cycle);

 private:
  std::string dir_;
  std::uint64_t every_, next_ = 0;
  std::optional<std::uint64_t> last_;
  std::unique_ptr<PvdCollection> pvd_;
};

// vtk/fluid_<cycle, ten digits>.vti in vtk/fluid.pvd, the names of every
// kind's fluid snapshots. `cycle` is the DEM cycle, or the LBM step in a kind
// without DEM cycles (poiseuille, permeability).
class FluidSnapshots : public SnapshotSeries {
 public:
  FluidSnapshots(const RunFolder& folder, std::int64_t every) : SnapshotSeries(folder, "fluid.pvd", every) {}
  void write(const bdl::v1::FieldReply& field, std::uint64_t cycle);
};

// vtk/particles_<cycle>.vtp in vtk/particles.pvd, from a DemState asked with
// outlines.
class ParticleSnapshots : public SnapshotSeries {
 public:
  ParticleSnapshots(const RunFolder& folder, std::int64_t every) : SnapshotSeries(folder, "particles.pvd", every) {}
  void write(const bdl::v1::DemState& state);
};

}  // namespace bdl::orchestrator
