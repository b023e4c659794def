#include "bdl/orchestrator/vtk_xml.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <vector>

namespace bdl::orchestrator::vtk {

static_assert(std::endian::native == std::endian::little, "the files say byte_order=\"LittleEndian\"");

namespace {

// VTK's default block: a reader inflates one block at a time.
constexpr std::size_t kBlockBytes = 32768;

template <class T>
std::span<const unsigned char> bytes_of(std::span<const T> v) {
  return {reinterpret_cast<const unsigned char*>(v.data()), v.size_bytes()};
}

template <class T>
void element(std::ostream& out, std::string_view type, std::string_view name, int components, std::span<const T> v) {
  out << "        <DataArray type=\"" << type << '"';
  if (!name.empty()) out << " Name=\"" << name << '"';
  out << " NumberOfComponents=\"" << components << "\" format=\"binary\">\n          "
      << compressed_base64(bytes_of(v)) << "\n        </DataArray>\n";
}

}  // namespace

std::string base64(std::span<const unsigned char> in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= in.size(); i += 3) {
    const std::uint32_t w = (std::uint32_t{in[i]} << 16) | (std::uint32_t{in[i + 1]} << 8) | in[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(w >> s) & 63];
  }
  if (const std::size_t left = in.size() - i; left > 0) {
    const std::uint32_t w = (std::uint32_t{in[i]} << 16) | (left == 2 ? std::uint32_t{in[i + 1]} << 8 : 0);
    out += kAlphabet[(w >> 18) & 63];
    out += kAlphabet[(w >> 12) & 63];
    out += left == 2 ? kAlphabet[(w >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string compressed_base64(std::span<const unsigned char> raw) {
  const std::size_t blocks = (raw.size() + kBlockBytes - 1) / kBlockBytes;
  if (raw.size() > 0xffffffffu) throw std::runtime_error("a VTK array of 4 GiB or more needs 64-bit headers");
  std::vector<std::uint32_t> header{static_cast<std::uint32_t>(blocks), static_cast<std::uint32_t>(kBlockBytes),
                                    static_cast<std::uint32_t>(raw.size() % kBlockBytes)};
  std::vector<unsigned char> packed;
  std::vector<unsigned char> scratch(compressBound(kBlockBytes));
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t from = b * kBlockBytes, size = std::min(kBlockBytes, raw.size() - from);
    uLongf out_size = static_cast<uLongf>(scratch.size());
    // Level 1: the fields compress about as well at 6, in a fraction of the time.
    if (compress2(scratch.data(), &out_size, raw.data() + from, static_cast<uLong>(size), 1) != Z_OK)
      throw std::runtime_error("zlib could not compress a VTK array");
    header.push_back(static_cast<std::uint32_t>(out_size));
    packed.insert(packed.end(), scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(out_size));
  }
  return base64(bytes_of(std::span<const std::uint32_t>(header))) + base64(packed);
}

void data_array(std::ostream& out, std::string_view name, int components, std::span<const double> v) {
  element(out, "Float64", name, components, v);
}
void data_array(std::ostream& out, std::string_view name, int components, std::span<const std::int64_t> v) {
  element(out, "Int64", name, components, v);
}
void data_array(std::ostream& out, std::string_view name, int components, std::span<const std::uint32_t> v) {
  element(out, "UInt32", name, components, v);
}

}  // namespace bdl::orchestrator::vtk
