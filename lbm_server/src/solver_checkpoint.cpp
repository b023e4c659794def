// Solver::save and Solver::load (solver.hpp, "Checkpoints"). Apart from
// solver.cpp for the reason solver_impl.hpp gives.
#include <string>
#include <utility>
#include <vector>

#include "solver_impl.hpp"

namespace bdl::lbm {

namespace {
constexpr const char* kSolverTag = "bdl::lbm::Solver";
// 2: with the largest registered radius (format 1 files are still read).
constexpr std::uint32_t kSolverFormat = 2;
}  // namespace

void Solver::save(archive::Writer& out) const {
  const Impl& I = *impl_;
  out(std::string(kSolverTag));
  out(kSolverFormat);
  out(I.nx);
  out(I.ny);
  out(I.steps);
  out(I.last);
  // The mapping's strips are sized by the largest shape ever registered; a
  // resumed run registers only the grains left, whose largest may be smaller,
  // and other strips would sum the cells' coverage in another order.
  out(I.max_radius_cells);
  out(static_cast<std::uint64_t>(I.pressure.size()));
  for (const auto& r : I.pressure) {
    out(r.name);
    out(r.rho_lu);
  }
  out(I.a_is_current ? I.fa : I.fb);
}

void Solver::load(archive::Reader& in) {
  Impl& I = *impl_;
  const auto bad = [&](const std::string& what) {
    throw archive::Error(in.path().string() + ": " + what);
  };
  std::string tag;
  std::uint32_t format = 0;
  in(tag);
  in(format);
  if (tag != kSolverTag || format < 1 || format > kSolverFormat)
    bad("not a lattice checkpoint of this build ('" + tag + "', format " + std::to_string(format) + ")");
  int nx = 0, ny = 0;
  in(nx);
  in(ny);
  if (nx != I.nx || ny != I.ny)
    bad("a " + std::to_string(nx) + " x " + std::to_string(ny) + " lattice, configured " + std::to_string(I.nx) +
        " x " + std::to_string(I.ny));
  std::uint64_t steps = 0, regions = 0;
  Sums last;
  in(steps);
  in(last);
  double max_radius = I.max_radius_cells;  // format 1: as registered
  if (format >= 2) in(max_radius);
  in(regions);
  if (regions != I.pressure.size()) bad("another set of pressure regions");
  std::vector<double> rho(I.pressure.size());
  for (std::size_t k = 0; k < I.pressure.size(); ++k) {
    std::string name;
    in(name);
    in(rho[k]);
    if (name != I.pressure[k].name) bad("pressure region '" + name + "' where '" + I.pressure[k].name + "' is configured");
  }
  std::vector<double> f;
  in(f);
  if (f.size() != I.fa.size()) bad("populations of another lattice");
  in.finish();
  // Nothing is changed before the whole file has been read and checked.
  I.fa = std::move(f);
  I.fb = I.fa;
  I.a_is_current = true;
  I.steps = steps;
  I.last = last;
  I.max_radius_cells = max_radius;
  for (std::size_t k = 0; k < I.pressure.size(); ++k) I.pressure[k].rho_lu = rho[k];
  if (I.mapped) I.clear_particles();
}

}  // namespace bdl::lbm
