#include "bdl/dem_adapter/backends.hpp"

#include <stdexcept>

#include "bdl/dem_adapter/native_backend.hpp"
#if BDL_HAVE_LIGGGHTS
#include "bdl/dem_adapter/liggghts_backend.hpp"
#endif

namespace bdl::dem_adapter {

bool has_liggghts_backend() { return BDL_HAVE_LIGGGHTS != 0; }

std::unique_ptr<Backend> make_backend(const std::string& name) {
  if (name == "native") return std::make_unique<NativeBackend>();
  if (name == "liggghts") {
#if BDL_HAVE_LIGGGHTS
    return std::make_unique<LiggghtsBackend>();
#else
    throw std::invalid_argument("the liggghts backend is not built here (libliggghts-dev was not found at build time)");
#endif
  }
  throw std::invalid_argument("unknown backend '" + name + "' (native | liggghts)");
}

}  // namespace bdl::dem_adapter
