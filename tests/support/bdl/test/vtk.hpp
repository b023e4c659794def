// A reader for the VTK XML files the orchestrator writes (.vti, .vtp), for
// tests that check their contents: "binary" data arrays, zlib-compressed
// when the file names vtkZLibDataCompressor, or ASCII. Written from VTK's
// description of the format, apart from the writer it checks.
#pragma once

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace bdl::test {

namespace vtk_detail {

inline std::string attribute(const std::string& tag, const std::string& name) {
  const std::size_t at = tag.find(" " + name + "=\"");
  if (at == std::string::npos) return {};
  const std::size_t from = at + name.size() + 3;
  return tag.substr(from, tag.find('"', from) - from);
}

// Decodes base64 text (whitespace skipped) up to and including its first
// padded group, or to the end; `at` is left after what was read.
inline std::vector<unsigned char> unbase64(const std::string& text, std::size_t& at, std::size_t max_bytes) {
  std::vector<unsigned char> out;
  unsigned int quad[4];
  int n = 0, pad = 0;
  for (; at < text.size() && out.size() < max_bytes; ++at) {
    const char c = text[at];
    if (c == ' ' || c == '\n' || c == '\t' || c == '\r') continue;
    unsigned int v = 0;
    if (c >= 'A' && c <= 'Z') v = static_cast<unsigned>(c - 'A');
    else if (c >= 'a' && c <= 'z') v = static_cast<unsigned>(c - 'a' + 26);
    else if (c >= '0' && c <= '9') v = static_cast<unsigned>(c - '0' + 52);
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else if (c == '=') ++pad;
    else throw std::runtime_error(std::string("not base64: '") + c + "'");
    quad[n++] = v;
    if (n == 4) {
      const unsigned int w = (quad[0] << 18) | (quad[1] << 12) | (quad[2] << 6) | quad[3];
      out.push_back(static_cast<unsigned char>(w >> 16));
      if (pad < 2) out.push_back(static_cast<unsigned char>(w >> 8));
      if (pad < 1) out.push_back(static_cast<unsigned char>(w));
      n = 0;
      if (pad > 0) {
        ++at;
        break;
      }
    }
  }
  if (n != 0) throw std::runtime_error("base64 text cut short");
  return out;
}

inline std::uint32_t u32(const std::vector<unsigned char>& b, std::size_t k) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + 4 * k, 4);
  return v;
}

// The raw bytes of a binary array: the header and the data are base64 each on its own.
inline std::vector<unsigned char> binary_bytes(const std::string& body, bool compressed) {
  std::size_t at = 0;
  if (!compressed) {
    const auto head = unbase64(body, at, 4);
    auto data = unbase64(body, at, u32(head, 0));
    data.resize(u32(head, 0));
    return data;
  }
  auto head = unbase64(body, at, 12);
  const std::size_t blocks = u32(head, 0), block = u32(head, 1), last = u32(head, 2);
  if (head.size() < 12 + 4 * blocks) {  // the compressed sizes, in the same base64 group
    std::size_t again = 0;
    head = unbase64(body, again, 12 + 4 * blocks);
    at = again;
  }
  const auto packed = unbase64(body, at, std::string::npos);
  std::vector<unsigned char> out;
  std::size_t from = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t size = u32(head, 3 + b);
    uLongf raw = static_cast<uLongf>(b + 1 == blocks && last != 0 ? last : block);
    const std::size_t start = out.size();
    out.resize(start + raw);
    if (uncompress(out.data() + start, &raw, packed.data() + from, static_cast<uLong>(size)) != Z_OK)
      throw std::runtime_error("a VTK block does not inflate");
    from += size;
  }
  return out;
}

inline std::vector<double> values(const std::string& text, std::size_t tag_at) {
  const std::size_t close = text.find('>', tag_at);
  const std::string tag = text.substr(tag_at, close - tag_at);
  const std::size_t from = close + 1;
  const std::string body = text.substr(from, text.find('<', from) - from);
  std::vector<double> out;
  if (attribute(tag, "format") == "ascii") {
    std::istringstream in(body);
    for (double v; in >> v;) out.push_back(v);
    return out;
  }
  const bool compressed = text.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos;
  const auto bytes = binary_bytes(body, compressed);
  const std::string type = attribute(tag, "type");
  const auto take = [&](auto zero) {
    for (std::size_t k = 0; k + sizeof zero <= bytes.size(); k += sizeof zero) {
      std::memcpy(&zero, bytes.data() + k, sizeof zero);
      out.push_back(static_cast<double>(zero));
    }
  };
  if (type == "Float64") take(double{});
  else if (type == "Int64") take(std::int64_t{});
  else if (type == "UInt32") take(std::uint32_t{});
  else throw std::runtime_error("no reader for VTK type " + type);
  return out;
}

}  // namespace vtk_detail

// The numbers of the DataArray named `name` in the text of a .vti/.vtp file;
// empty when there is none.
inline std::vector<double> vtk_array(const std::string& text, const std::string& name) {
  const std::size_t tag = text.find("Name=\"" + name + "\"");
  if (tag == std::string::npos) return {};
  return vtk_detail::values(text, text.rfind("<DataArray", tag));
}

// The points of a .vtp file, x, y, z each.
inline std::vector<double> vtk_points(const std::string& text) {
  const std::size_t points = text.find("<Points>");
  if (points == std::string::npos) return {};
  return vtk_detail::values(text, text.find("<DataArray", points));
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
