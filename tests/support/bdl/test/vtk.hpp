// Readers for the ASCII VTK files the orchestrator writes, for tests that
// check their contents.
#pragma once

#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace bdl::test {

// The numbers of the DataArray named `name` in the text of a .vti/.vtp file;
// empty when there is none.
inline std::vector<double> vtk_array(const std::string& text, const std::string& name) {
  const std::size_t tag = text.find("Name=\"" + name + "\"");
  if (tag == std::string::npos) return {};
  const std::size_t from = text.find('>', tag) + 1;
  std::istringstream in(text.substr(from, text.find('<', from) - from));
  std::vector<double> out;
  for (double v; in >> v;) out.push_back(v);
  return out;
}

// The files a .pvd collection lists, in order.
inline std::vector<std::string> pvd_files(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t at = text.find("file=\""); at != std::string::npos; at = text.find("file=\"", at)) {
    at += 6;
    out.push_back(text.substr(at, text.find('"', at) - at));
  }
  return out;
}

}  // namespace bdl::test
