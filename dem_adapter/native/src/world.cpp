#include "bdl/dem/world.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bdl/dem/contact.hpp"
#include "world_impl.hpp"

namespace bdl::dem {

World::World(const WorldParams& params) : impl_(std::make_unique<Impl>(params)) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const WorldParams& World::params() const { return impl_->params; }

void World::set_threads(int threads) {
  if (threads < 1) throw std::invalid_argument("dem: threads must be >= 1");
  impl_->params.threads = threads;
  impl_->scratch.resize(static_cast<std::size_t>(threads));
}

void World::set_material(const MaterialParams& material) {
  check_material(material);
  impl_->params.material = material;
  impl_->set_masses();
}

std::uint32_t World::add_grain(const Shape& shape, const Pose& pose, Vec2 velocity, double omega,
                              std::optional<std::uint64_t> order) {
  Impl& m = *impl_;
  if (shape.area() <= 0) throw std::invalid_argument("dem add_grain: empty shape");
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.angle))
    throw std::invalid_argument("dem add_grain: pose not finite");
  if (m.next_id == kNone) throw std::length_error("dem add_grain: ids exhausted");
  const std::uint32_t gid = m.next_id++;
  m.id.push_back(gid);
  m.x.push_back(pose.x);
  m.y.push_back(pose.y);
  m.angle.push_back(pose.angle);
  m.rot_c.push_back(0.0);
  m.rot_s.push_back(0.0);
  m.set_rotation(m.x.size() - 1);
  m.vx.push_back(velocity.x);
  m.vy.push_back(velocity.y);
  m.omega.push_back(omega);
  const double rho = m.params.material.density * m.params.depth;
  m.mass.push_back(shape.area() * rho);
  m.inertia.push_back(shape.polar_moment() * rho);
  m.bound.push_back(shape.bounding_radius());
  m.ext2.push_back(0.0);
  for (auto* v : {&m.fx_ext, &m.fy_ext, &m.t_ext, &m.fx_c, &m.fy_c, &m.t_c}) v->push_back(0.0);
  m.driven.push_back(0);
  m.order_key.push_back(order.value_or(gid));
  m.rank_appended();
  m.vert_offset.push_back(m.wv.size());
  m.wv.resize(m.wv.size() + shape.vertices().size());
  m.shapes.push_back(shape);
  m.update_vertices(m.x.size() - 1);
  m.dirty = true;
  return gid;
}

void World::remove(std::uint32_t gid) { impl_->remove_index(impl_->index_of(gid)); }
std::size_t World::size() const { return impl_->id.size(); }
std::uint32_t World::next_id() const { return impl_->next_id; }
std::span<const std::uint32_t> World::rank_order() const { return impl_->by_rank; }
bool World::contains(std::uint32_t gid) const { return std::binary_search(impl_->id.begin(), impl_->id.end(), gid); }
std::size_t World::index_of(std::uint32_t gid) const { return impl_->index_of(gid); }

std::span<const std::uint32_t> World::ids() const { return impl_->id; }
std::span<const double> World::x() const { return impl_->x; }
std::span<const double> World::y() const { return impl_->y; }
std::span<const double> World::angle() const { return impl_->angle; }
std::span<const double> World::vx() const { return impl_->vx; }
std::span<const double> World::vy() const { return impl_->vy; }
std::span<const double> World::omega() const { return impl_->omega; }
std::span<const double> World::mass() const { return impl_->mass; }
std::span<const double> World::inertia() const { return impl_->inertia; }
std::span<double> World::fx_ext() { return impl_->fx_ext; }
std::span<double> World::fy_ext() { return impl_->fy_ext; }
std::span<double> World::torque_ext() { return impl_->t_ext; }
std::span<const double> World::fx_ext() const { return impl_->fx_ext; }
std::span<const double> World::fy_ext() const { return impl_->fy_ext; }
std::span<const double> World::torque_ext() const { return impl_->t_ext; }
std::span<const double> World::fx_contact() const { return impl_->fx_c; }
std::span<const double> World::fy_contact() const { return impl_->fy_c; }
std::span<const double> World::torque_contact() const { return impl_->t_c; }
const Shape& World::shape(std::size_t index) const { return impl_->shapes.at(index); }
std::span<const Vec2> World::world_vertices(std::size_t index) const { return impl_->verts(index); }

void World::set_pose(std::uint32_t gid, const Pose& pose) {
  const std::size_t i = impl_->index_of(gid);
  impl_->x[i] = pose.x;
  impl_->y[i] = pose.y;
  impl_->angle[i] = pose.angle;
  impl_->set_rotation(i);
  impl_->update_vertices(i);
  impl_->dirty = true;
}

void World::set_velocity(std::uint32_t gid, Vec2 velocity, double omega) {
  const std::size_t i = impl_->index_of(gid);
  impl_->vx[i] = velocity.x;
  impl_->vy[i] = velocity.y;
  impl_->omega[i] = omega;
}

void World::set_driven(std::uint32_t gid, bool d) { impl_->driven[impl_->index_of(gid)] = d ? 1 : 0; }
bool World::driven(std::size_t index) const { return impl_->driven.at(index) != 0; }

std::size_t World::add_wall(const Wall& wall) {
  Wall w = wall;
  const double l = norm(w.normal);
  if (!(l > 0) || !std::isfinite(l)) throw std::invalid_argument("dem wall: normal must be non-zero");
  w.normal = (1.0 / l) * w.normal;
  if (!(w.length > 0)) throw std::invalid_argument("dem wall: length must be > 0");
  if (!(w.servo_gain > 0 && w.servo_gain <= 1)) throw std::invalid_argument("dem wall: servo_gain must lie in (0, 1]");
  if (!(w.max_speed >= 0)) throw std::invalid_argument("dem wall: max_speed must be >= 0");
  impl_->walls.push_back(w);
  impl_->wall_fn.push_back(0);
  impl_->wall_f.push_back({});
  impl_->wall_nc.push_back(0);
  return impl_->walls.size() - 1;
}
std::size_t World::wall_count() const { return impl_->walls.size(); }
Wall& World::wall(std::size_t index) { return impl_->walls.at(index); }
const Wall& World::wall(std::size_t index) const { return impl_->walls.at(index); }
double World::wall_normal_force(std::size_t index) const { return impl_->wall_fn.at(index); }
double World::wall_stress(std::size_t index) const {
  return impl_->wall_fn.at(index) / (impl_->walls.at(index).length * impl_->params.depth);
}
Vec2 World::wall_force(std::size_t index) const { return impl_->wall_f.at(index); }

double World::stable_time_step(double safety) const {
  if (impl_->mass.empty()) return 0;
  const double m_min = *std::min_element(impl_->mass.begin(), impl_->mass.end());
  const auto& mat = impl_->params.material;
  return safety * std::sqrt(m_min / std::max(mat.normal_stiffness, mat.shear_stiffness));
}

void World::step(double dt) { impl_->step(dt); }
std::uint64_t World::cycle() const { return impl_->cycle; }
double World::time() const { return impl_->time; }

std::span<const Contact> World::contacts() const { return impl_->contacts; }
std::span<const WallContact> World::wall_contacts() const { return impl_->wcontacts; }
std::size_t World::bond_all_contacts(const BondParams& bond) { return impl_->bond_all(bond); }
std::size_t World::bonds_intact() const {
  std::size_t n = 0;
  for (const auto& h : impl_->hist) n += h.bonded ? 1 : 0;
  return n;
}
std::size_t World::bonds_broken(BreakType type) const {
  return type == BreakType::tensile ? impl_->broken_tensile : impl_->broken_shear;
}
std::span<const BondBreak> World::events() const { return impl_->events; }

Stress World::stress(double area) const {
  if (!(area > 0)) throw std::invalid_argument("dem stress: area must be > 0");
  Stress s;
  for (const std::uint32_t k : impl_->contacts_by_rank()) {
    const Contact& c = impl_->contacts[k];
    const Vec2 f = c.normal_force * c.normal + c.shear_force * perp(c.normal);
    s.xx += f.x * c.branch.x;
    s.xy += f.x * c.branch.y;
    s.yx += f.y * c.branch.x;
    s.yy += f.y * c.branch.y;
  }
  const double v = area * impl_->params.depth;
  s.xx /= v;
  s.xy /= v;
  s.yx /= v;
  s.yy /= v;
  return s;
}

double World::kinetic_energy() const {
  const Impl& m = *impl_;
  double e = 0;
  for (const std::uint32_t i : m.by_rank)
    e += 0.5 * m.mass[i] * (m.vx[i] * m.vx[i] + m.vy[i] * m.vy[i]) + 0.5 * m.inertia[i] * m.omega[i] * m.omega[i];
  return e;
}

double World::coordination_number() const {
  if (impl_->id.empty()) return 0;
  return 2.0 * static_cast<double>(impl_->contacts.size()) / static_cast<double>(impl_->id.size());
}

double World::unbalanced_force_ratio() const {
  const Impl& m = *impl_;
  double res = 0;
  std::size_t n = 0;
  for (const std::uint32_t i : m.by_rank) {
    if (m.driven[i]) continue;
    res += std::hypot(m.fx_c[i] + m.fx_ext[i] + m.mass[i] * m.params.gravity.x,
                      m.fy_c[i] + m.fy_ext[i] + m.mass[i] * m.params.gravity.y);
    ++n;
  }
  double cf = 0;
  std::size_t nc = 0;
  for (const std::uint32_t k : m.contacts_by_rank()) {
    cf += std::hypot(m.contacts[k].normal_force, m.contacts[k].shear_force);
    ++nc;
  }
  for (const auto& c : m.wcontacts) {
    cf += std::hypot(c.normal_force, c.shear_force);
    ++nc;
  }
  if (n == 0) return 0;
  if (nc == 0 || !(cf > 0)) return 1;
  return (res / static_cast<double>(n)) / (cf / static_cast<double>(nc));
}

std::uint64_t World::neighbour_list_builds() const { return impl_->builds; }
double World::verlet_skin() const { return impl_->skin; }

}  // namespace bdl::dem
