// The data arrays of the VTK XML files the orchestrator writes (.vti, .vtp):
// binary, zlib-compressed, little endian, as VTK's own writer lays them out.
// As text a fluid field of the study's ring lattice (515,524 cells) took
// about 44 MB a snapshot, 20 MB so, and a sand production run writes up to
// a hundred.
#pragma once

#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

namespace bdl::orchestrator::vtk {

// The attributes a <VTKFile> element needs for the arrays below.
inline constexpr std::string_view kFileAttributes =
    "version=\"0.1\" byte_order=\"LittleEndian\" compressor=\"vtkZLibDataCompressor\"";

// Base64 (RFC 4648, with padding) of `bytes`.
std::string base64(std::span<const unsigned char> bytes);

// The text of a "binary" DataArray of a file that names the zlib compressor:
// the header (UInt32: block count, block size, size of a partial last block
// or 0, then each block's compressed size) and the compressed blocks, each
// base64-encoded on its own.
std::string compressed_base64(std::span<const unsigned char> raw);

// One <DataArray> element. `name` may be empty (the points of a .vtp).
void data_array(std::ostream& out, std::string_view name, int components, std::span<const double> values);
void data_array(std::ostream& out, std::string_view name, int components, std::span<const std::int64_t> values);
void data_array(std::ostream& out, std::string_view name, int components, std::span<const std::uint32_t> values);

}  // namespace bdl::orchestrator::vtk
