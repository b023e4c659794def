#include "bdl/orchestrator/recording.hpp"

#include "bdl/orchestrator/vtk_xml.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <span>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace bdl::orchestrator {

namespace fs = std::filesystem;

namespace {

// Called right after a failed write or flush, when errno names the cause
// (ENOSPC, EIO); callers clear errno before writing.
std::runtime_error write_error(const std::string& path) {
  const int err = errno;
  return std::runtime_error("cannot write " + path + (err != 0 ? std::string(": ") + std::strerror(err) : ""));
}

// A file written in one go, checked once its last byte has left the buffer:
// a failure that only shows at the final flush is not lost.
void write_whole(const std::string& path, const std::string& text) {
  errno = 0;
  std::ofstream f(path, std::ios::trunc);
  if (!f) throw write_error(path);
  f << text;
  f.flush();
  if (!f) throw write_error(path);
}

}  // namespace

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> c{
      "cycle",      "time",       "confining_stress",     "pressure_difference", "produced",
      "mean_stress", "sxx",       "syy",                  "sxy",                 "bonds_intact",
      "bonds_broken_tensile", "bonds_broken_shear", "r_tensile", "r_shear",      "max_mach",
      "kinetic_energy", "fluid_mass"};  // fluid_mass (kg): an extension after the design's columns
  return c;
}

const std::vector<std::string>& events_columns() {
  static const std::vector<std::string> c{"cycle", "event", "particle", "x", "y", "detail"};
  return c;
}

std::string format_number(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

RunFolder::RunFolder(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) {
    throw std::runtime_error("cannot create the output folder " + dir_ + ": " +
                             (ec ? ec.message() : std::string("not a folder")));
  }
}

std::string RunFolder::path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

RunFolder::Lock& RunFolder::Lock::operator=(Lock&& o) noexcept {
  if (this != &o) {
    if (fd >= 0) ::close(fd);
    fd = o.fd;
    o.fd = -1;
  }
  return *this;
}

RunFolder::Lock::~Lock() {
  if (fd >= 0) ::close(fd);  // releases the flock
}

void RunFolder::claim() {
  if (lock_.fd >= 0) return;
  const std::string file = path(".run.lock");
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + file + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    std::string who = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("?");
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    throw std::runtime_error("another orchestrator run (pid " + who + ") is using the output folder " + dir_);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd, pid.data(), pid.size(), 0);
  }
  lock_.fd = fd;
}

void RunFolder::remove_previous_outputs() const {
  static const char* names[] = {"case.yaml",    "summary.json",  "timeseries.csv", "events.csv",
                                "profile.csv",  "trajectory.csv", "stress_strain.csv",
                                "lbm_server.log", "dem_adapter.log", "lbm.sock", "dem.sock",
                                "liggghts.log",   kLiggghtsScriptCopy};
  std::error_code ec;
  for (const char* n : names) fs::remove(path(n), ec);
  // A checkpoint of another run must not be resumed into this one.
  for (const char* n : {"checkpoint", "checkpoint.new", "checkpoint.old"}) fs::remove_all(path(n), ec);
  // vtk/: only the ParaView files a run writes, then the folder if it is empty.
  const fs::path vtk = path("vtk");
  if (fs::is_directory(vtk, ec)) {
    for (const auto& e : fs::directory_iterator(vtk, ec)) {
      const auto ext = e.path().extension();
      if (e.is_regular_file() && (ext == ".vti" || ext == ".vtp" || ext == ".vtu" || ext == ".pvd")) {
        fs::remove(e.path(), ec);
      }
    }
    fs::remove(vtk, ec);  // fails harmlessly when something else is in it
  }
}

void RunFolder::keep_previous_log(const std::string& stem) const {
  const fs::path log = path(stem + ".log");
  std::error_code ec;
  if (!fs::exists(log, ec)) return;
  for (int k = 1; k < 10000; ++k) {
    const fs::path kept = path(stem + "." + std::to_string(k) + ".log");
    if (fs::exists(kept, ec)) continue;
    fs::rename(log, kept, ec);
    return;
  }
}

void RunFolder::write_file(const std::string& name, const std::string& text) const {
  const std::string final_path = path(name);
  const std::string tmp = final_path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, final_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + final_path + ": " + ec.message());
  }
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), out_(path, std::ios::trunc), columns_(columns.size()) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  row_text(columns);
}

CsvWriter CsvWriter::continuing(const std::string& path, const std::vector<std::string>& columns,
                                std::uint64_t bytes) {
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
  header += '\n';
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec || size < bytes || bytes < header.size())
    throw std::runtime_error(path + " is shorter than it was at the checkpoint (" + std::to_string(bytes) + " bytes)");
  {
    std::ifstream in(path, std::ios::binary);
    std::string first(header.size(), '\0');
    in.read(first.data(), static_cast<std::streamsize>(first.size()));
    if (!in || first != header) throw std::runtime_error(path + " does not start with the expected columns");
  }
  fs::resize_file(path, bytes, ec);
  if (ec) throw std::runtime_error("cannot cut " + path + " back to the checkpoint: " + ec.message());
  CsvWriter w;
  w.path_ = path;
  w.out_.open(path, std::ios::app);
  if (!w.out_) throw std::runtime_error("cannot write " + path);
  w.columns_ = columns.size();
  return w;
}

std::uint64_t CsvWriter::bytes() {
  // The file's size on disk, which is what a resume cuts the file back to.
  out_.flush();
  std::error_code ec;
  const auto size = fs::file_size(path_, ec);
  if (ec || !out_) throw std::runtime_error("cannot write " + path_);
  return static_cast<std::uint64_t>(size);
}

void CsvWriter::row_text(const std::vector<std::string>& cells) {
  errno = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) out_ << ',';
    out_ << cells[i];
  }
  out_ << '\n';
  out_.flush();
  // A full disk or a vanished mount must end the run: a row lost here would
  // otherwise leave exit status 0 on a short file.
  if (!out_) throw write_error(path_);
}

void CsvWriter::row(const std::vector<std::optional<double>>& values) {
  std::vector<std::string> cells(columns_);
  for (std::size_t i = 0; i < values.size() && i < columns_; ++i) {
    if (values[i]) cells[i] = format_number(*values[i]);
  }
  row_text(cells);
}

TimeseriesRow& TimeseriesRow::set(const std::string& column, double value) {
  const auto& c = timeseries_columns();
  const auto it = std::find(c.begin(), c.end(), column);
  if (it == c.end()) throw std::logic_error("no time-series column '" + column + "'");
  values_[static_cast<std::size_t>(it - c.begin())] = value;
  return *this;
}

std::vector<std::optional<double>> TimeseriesRow::values() const { return values_; }

TimeseriesRow dem_status_row(const bdl::v1::DemStatus& st) {
  TimeseriesRow row;
  row.set("cycle", static_cast<double>(st.cycle()))
      .set("time", st.time_s())
      .set("mean_stress", st.mean_stress_pa())
      .set("sxx", st.sxx_pa())
      .set("syy", st.syy_pa())
      .set("sxy", st.sxy_pa())
      .set("bonds_intact", st.bonds_intact())
      .set("bonds_broken_tensile", st.bonds_broken_tensile())
      .set("bonds_broken_shear", st.bonds_broken_shear())
      .set("kinetic_energy", st.kinetic_energy_j());
  return row;
}

namespace {

// A scalar array as it lies in the message (contiguous: no copy).
std::span<const double> values_of(const google::protobuf::RepeatedField<double>& a) {
  return {a.data(), static_cast<std::size_t>(a.size())};
}

// A vector array of (a, b, 0) per entry, as VTK wants three components.
std::vector<double> vectors_of(const google::protobuf::RepeatedField<double>& a,
                               const google::protobuf::RepeatedField<double>& b) {
  std::vector<double> v;
  v.reserve(3 * static_cast<std::size_t>(a.size()));
  for (int i = 0; i < a.size(); ++i) v.insert(v.end(), {a.Get(i), i < b.size() ? b.Get(i) : 0.0, 0.0});
  return v;
}

}  // namespace

void write_fluid_vti(const std::string& path, const bdl::v1::FieldReply& f) {
  const double h = f.spacing_m();
  const double ox = f.origin_m().x() + 0.5 * h;
  const double oy = f.origin_m().y() + 0.5 * h;
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"ImageData\" " << vtk::kFileAttributes << ">\n"
      << "  <ImageData WholeExtent=\"0 " << (f.nx() ? f.nx() - 1 : 0) << " 0 " << (f.ny() ? f.ny() - 1 : 0)
      << " 0 0\" Origin=\"" << format_number(ox) << ' ' << format_number(oy) << " 0\" Spacing=\""
      << format_number(h) << ' ' << format_number(h) << ' ' << format_number(h) << "\">\n"
      << "    <Piece Extent=\"0 " << (f.nx() ? f.nx() - 1 : 0) << " 0 " << (f.ny() ? f.ny() - 1 : 0)
      << " 0 0\">\n"
      << "      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n";
  vtk::data_array(out, "density", 1, values_of(f.density_kg_m3()));
  vtk::data_array(out, "pressure", 1, values_of(f.pressure_pa()));
  vtk::data_array(out, "velocity", 3, vectors_of(f.ux_m_s(), f.uy_m_s()));
  if (f.solid_fraction_size() > 0) vtk::data_array(out, "solid_fraction", 1, values_of(f.solid_fraction()));
  out << "      </PointData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  write_whole(path, out.str());
}

void write_particles_vtp(const std::string& path, const bdl::v1::DemState& st) {
  const int n = st.id_size();
  if (st.outline_offset_size() != n + 1 || st.radius_size() != n)
    throw std::runtime_error("write_particles_vtp: the state has no outlines (ask for them)");
  constexpr int kDiscSides = 24;  // a disc is drawn as a 24-gon
  std::vector<double> pts;
  std::vector<std::int64_t> conn, offs;
  const auto point = [&](double x, double y) {
    conn.push_back(static_cast<std::int64_t>(pts.size() / 3));
    pts.insert(pts.end(), {x, y, 0.0});
  };
  for (int k = 0; k < n; ++k) {
    const auto a = st.outline_offset(k), b = st.outline_offset(k + 1);
    if (b > a) {
      for (auto q = a; q < b; ++q) point(st.outline_x(static_cast<int>(q)), st.outline_y(static_cast<int>(q)));
    } else {
      const double r = st.radius(k);
      for (int j = 0; j < kDiscSides; ++j) {
        const double t = st.angle(k) + 2 * 3.14159265358979323846 * j / kDiscSides;
        point(st.x(k) + r * std::cos(t), st.y(k) + r * std::sin(t));
      }
    }
    offs.push_back(static_cast<std::int64_t>(conn.size()));
  }
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" " << vtk::kFileAttributes << ">\n  <PolyData>\n"
      << "    <Piece NumberOfPoints=\"" << conn.size() << "\" NumberOfPolys=\"" << n << "\">\n"
      << "      <Points>\n";
  vtk::data_array(out, "", 3, pts);
  out << "      </Points>\n      <Polys>\n";
  vtk::data_array(out, "connectivity", 1, conn);
  vtk::data_array(out, "offsets", 1, offs);
  out << "      </Polys>\n"
      << "      <CellData Scalars=\"broken_bond_fraction\" Vectors=\"velocity\">\n";
  vtk::data_array(out, "id", 1, std::span<const std::uint32_t>(st.id().data(), static_cast<std::size_t>(n)));
  vtk::data_array(out, "velocity", 3, vectors_of(st.vx(), st.vy()));
  vtk::data_array(out, "angular_velocity", 1, values_of(st.omega()));
  vtk::data_array(out, "broken_bond_fraction", 1, values_of(st.broken_bond_fraction()));
  out << "      </CellData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  write_whole(path, out.str());
}

SnapshotSeries::SnapshotSeries(const RunFolder& folder, const std::string& collection, std::int64_t every)
    : dir_(folder.path("vtk")), every_(static_cast<std::uint64_t>(std::max<std::int64_t>(0, every))) {
  if (every_ > 0) {
    fs::create_directories(dir_);
    pvd_ = std::make_unique<PvdCollection>((fs::path(dir_) / collection).string());
  }
}

std::string SnapshotSeries::path_of(const std::string& file) const { return (fs::path(dir_) / file).string(); }

void SnapshotSeries::listed(const std::string& file, double time_s, std::uint64_t cycle) {
  pvd_->add(time_s, file);
  next_ = cycle + every_;
  last_ = cycle;
}

void FluidSnapshots::write(const bdl::v1::FieldReply& field, std::uint64_t cycle) {
  if (!enabled()) return;
  char name[48];
  std::snprintf(name, sizeof name, "fluid_%010llu.vti", static_cast<unsigned long long>(cycle));
  write_fluid_vti(path_of(name), field);
  listed(name, field.time_s(), cycle);
}

void ParticleSnapshots::write(const bdl::v1::DemState& state) {
  if (!enabled()) return;
  char name[48];
  std::snprintf(name, sizeof name, "particles_%010llu.vtp", static_cast<unsigned long long>(state.cycle()));
  write_particles_vtp(path_of(name), state);
  listed(name, state.time_s(), state.cycle());
}

void PvdCollection::add(double time_s, const std::string& relative_file) {
  entries_.emplace_back(time_s, relative_file);
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [t, file] : entries_) {
    out << "    <DataSet timestep=\"" << format_number(t) << "\" part=\"0\" file=\"" << file << "\"/>\n";
  }
  out << "  </Collection>\n</VTKFile>\n";
  write_whole(path_, out.str());
}

}  // namespace bdl::orchestrator
