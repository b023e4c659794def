// The native backend: bdl::dem::World and the specimen preparation of
// specimen.hpp behind the Backend interface.
#pragma once

#include <memory>

#include "bdl/dem_adapter/backend.hpp"

namespace bdl::dem_adapter {

class NativeBackend final : public Backend {
 public:
  NativeBackend();
  ~NativeBackend() override;
  const char* name() const override { return "native"; }

  Configured configure(const Config& config) override;
  Prepared prepare(const PrepareSpec& spec) override;
  void run(std::uint64_t cycles, const Load& load, double time_step) override;
  void state(State& out) const override;
  void outlines(std::vector<std::uint32_t>& offset, std::vector<Point>& points,
                std::vector<double>& radius) const override;
  void remove(const std::vector<std::uint32_t>& ids) override;
  Status status() override;
  void shapes(std::vector<GrainShape>& out) const override;
  void set_hydro(std::span<const double> fx, std::span<const double> fy, std::span<const double> torque) override;
  // Bit for bit: the World (bdl/dem/world.hpp), the ring boundary as last
  // detected, the held boundary and fluid loads and the bond bookkeeping.
  void save(archive::Writer& out) const override;
  Prepared load(archive::Reader& in) override;

  struct Impl;  // defined in native_backend.cpp only

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bdl::dem_adapter
