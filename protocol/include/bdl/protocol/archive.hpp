// bdl::archive — binary state files for checkpoints (a solver's whole state,
// written at a stage boundary and read back to continue a run).
//
// A file is a tag naming what it holds, a format version, then the fields in
// the order the writer visited them; the reader visits them in the same
// order. Numbers are stored as they are in memory (this machine's byte order
// and doubles, bit for bit): a checkpoint continues a run on the machine
// type that wrote it, it is not an exchange format.
//
// Header-only and free of Protobuf, so that the physics libraries, which know
// nothing of the wire, can use it.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bdl::archive {

// A file that cannot be read as what was asked for (missing, another tag or
// version, cut short, trailing bytes). The message names the file.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Flushes a file or a folder (its entries, after renames) to the disk, so
// that a crash of the machine cannot leave a rename without the data it
// names. Best effort: a file system that cannot is not an error.
inline void sync(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

template <class T>
concept Plain = std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>;

// Writes to PATH.tmp; commit() renames it over PATH, so a run killed while
// writing leaves the previous file whole.
class Writer {
 public:
  Writer(std::filesystem::path path, std::string_view tag, std::uint32_t version)
      : path_(std::move(path)), tmp_(path_.string() + ".tmp"), out_(tmp_, std::ios::binary | std::ios::trunc) {
    if (!out_) throw Error("cannot write " + tmp_.string());
    (*this)(std::string(tag));
    (*this)(version);
  }

  template <Plain T>
  void operator()(const T& v) {
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <Plain T>
  void operator()(const std::vector<T>& v) {
    (*this)(static_cast<std::uint64_t>(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  // std::pair is not trivially copyable (its assignment is user-provided).
  template <Plain A, Plain B>
  void operator()(const std::vector<std::pair<A, B>>& v) {
    (*this)(static_cast<std::uint64_t>(v.size()));
    for (const auto& [a, b] : v) {
      (*this)(a);
      (*this)(b);
    }
  }
  void operator()(const std::string& s) {
    (*this)(static_cast<std::uint64_t>(s.size()));
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }

  void commit() {
    out_.flush();
    if (!out_) throw Error("cannot write " + tmp_.string());
    out_.close();
    sync(tmp_);
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw Error("cannot write " + path_.string() + ": " + ec.message());
    sync(path_.parent_path().empty() ? std::filesystem::path(".") : path_.parent_path());
  }

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
};

class Reader {
 public:
  Reader(std::filesystem::path path, std::string_view tag, std::uint32_t version)
      : path_(std::move(path)), in_(path_, std::ios::binary) {
    if (!in_) throw Error("cannot read " + path_.string());
    std::error_code ec;
    left_ = std::filesystem::file_size(path_, ec);
    if (ec) throw Error("cannot read " + path_.string() + ": " + ec.message());
    std::string t;
    (*this)(t);
    if (t != tag) throw Error(path_.string() + " holds '" + t + "', not a " + std::string(tag));
    std::uint32_t v = 0;
    (*this)(v);
    if (v != version)
      throw Error(path_.string() + " is format " + std::to_string(v) + " of " + std::string(tag) + "; this build reads " +
                  std::to_string(version));
  }

  template <Plain T>
  void operator()(T& v) {
    take(reinterpret_cast<char*>(&v), sizeof(T));
  }
  template <Plain T>
  void operator()(std::vector<T>& v) {
    v.resize(count(sizeof(T)));
    take(reinterpret_cast<char*>(v.data()), v.size() * sizeof(T));
  }
  template <Plain A, Plain B>
  void operator()(std::vector<std::pair<A, B>>& v) {
    v.resize(count(sizeof(A) + sizeof(B)));
    for (auto& [a, b] : v) {
      (*this)(a);
      (*this)(b);
    }
  }
  void operator()(std::string& s) {
    s.resize(count(1));
    take(s.data(), s.size());
  }

  // Every byte read: a longer file is not the state this build wrote.
  void finish() const {
    if (left_ != 0) throw Error(path_.string() + ": " + std::to_string(left_) + " bytes left over");
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  // A length read from the file, checked against what is left so that a
  // damaged file fails here instead of asking for a huge allocation.
  std::size_t count(std::size_t item) {
    std::uint64_t n = 0;
    (*this)(n);
    if (item > 0 && n > left_ / item) throw Error(path_.string() + " is damaged or cut short");
    return static_cast<std::size_t>(n);
  }
  void take(char* p, std::size_t n) {
    if (n > left_) throw Error(path_.string() + " is cut short");
    in_.read(p, static_cast<std::streamsize>(n));
    if (!in_) throw Error("cannot read " + path_.string());
    left_ -= n;
  }

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t left_ = 0;
};

}  // namespace bdl::archive
