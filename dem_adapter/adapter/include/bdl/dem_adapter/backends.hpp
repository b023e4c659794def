// The backends a dem_adapter can serve, by the name on its command line.
#pragma once

#include <memory>
#include <string>

#include "bdl/dem_adapter/backend.hpp"

namespace bdl::dem_adapter {

// "native", or "liggghts" where libliggghts was found at build time. Throws
// std::invalid_argument with a one-line reason otherwise.
std::unique_ptr<Backend> make_backend(const std::string& name);

// Whether this build has the liggghts backend.
bool has_liggghts_backend();

}  // namespace bdl::dem_adapter
