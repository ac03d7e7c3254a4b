#pragma once
// Thin RAII layer over the HDF5 C API: just what the pipeline stages need.
//
// Every stage writes its output through H5Writer, which creates `PATH.tmp.<pid>` in the
// same directory and renames it onto PATH only in commit(), after fsync: a killed or
// failed run never leaves a half-written file under the final name (POSIX rename is
// atomic on one filesystem). The temporary file is removed on every error path and on
// SIGINT/SIGTERM/SIGHUP. H5Writer is also the one output guard of every stage: it refuses a
// path that is a directory, a device or a FIFO, or that is (same inode) a file an
// H5Reader of this process opened as input, unless the stage declared it its own output
// to continue (allow_rewrite, for --resume / in-place completion).
//
// Readers validate what they read with the H5Reader::expect_* checks: a failure throws
// InputError "FILE: DATASET: what is wrong" (exit code 2).
// Datasets are row-major arrays of double / int64 / uint8 (h5py reads them as numpy
// arrays); intermediate groups are created on demand, so "/packings/phi_j" just works.
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <hdf5.h>

#include "io/files.hpp"

namespace msfam::io {


using Dims = std::vector<hsize_t>;

/// The bytes of a whole HDF5 file held in memory (the core driver without backing store):
/// how MPI ranks send each other results in the files' own layout (tools/mpi/).
using FileImage = std::vector<unsigned char>;
/// Tag of the in-memory H5Writer / H5Reader constructors.
struct InMemory {};

/// Read-side array: flat row-major data plus its shape.
template <class T>
struct Array {
  std::vector<T> data;
  Dims dims;
  [[nodiscard]] std::size_t size() const { return data.size(); }
};

class H5Writer {
 public:
  /// Opens a temporary file beside `final_path`; throws std::runtime_error naming the
  /// path if it cannot be created (e.g. the directory does not exist or is read-only).
  explicit H5Writer(std::string final_path);
  /// An in-memory file named `name` (for messages only): nothing touches the disk; take
  /// its bytes with image() instead of commit().
  H5Writer(InMemory, std::string name);
  ~H5Writer();  // not committed -> temporary file removed
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  void write(const std::string& path, const std::vector<double>& v, Dims dims = {});
  void write(const std::string& path, const std::vector<std::int64_t>& v, Dims dims = {});
  void write(const std::string& path, const std::vector<std::uint8_t>& v, Dims dims = {});
  void write_strings(const std::string& path, const std::vector<std::string>& v);

  /// Attributes on an object (group or dataset; "/" is the root), created if missing.
  void attr(const std::string& object, const std::string& name, const std::string& value);
  void attr(const std::string& object, const std::string& name, double value);
  void attr(const std::string& object, const std::string& name, std::int64_t value);

  /// Flush, close and atomically rename onto the final path.
  void commit();
  /// In-memory writers: close the file and return its bytes.
  FileImage image();
  [[nodiscard]] const std::string& final_path() const { return final_path_; }

 private:
  hid_t ensure_object(const std::string& object);
  void write_raw(const std::string& path, hid_t mem_type, const void* data, Dims dims,
                 std::size_t count);
  std::string final_path_;
  std::optional<TempOutput> temp_;  ///< the temporary file (output guard, signal cleanup, fsync + rename); none in memory
  std::string tmp_path_;
  hid_t file_ = -1;
  bool committed_ = false;
};

class H5Reader {
 public:
  /// Throws std::runtime_error("cannot open HDF5 file PATH") on failure.
  explicit H5Reader(const std::string& path);
  /// Opens a copy of an image of H5Writer::image(); `name` stands for the path in messages.
  H5Reader(InMemory, const FileImage& image, std::string name);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  [[nodiscard]] bool exists(const std::string& path) const;
  /// Every dataset of the file with its stored type, in name order: "/a/b" and one of
  /// "double", "int64", "uint8", "string" or "other" (the type words of data/schema/*.md).
  [[nodiscard]] std::vector<std::pair<std::string, std::string>> datasets() const;
  [[nodiscard]] Array<double> read_double(const std::string& path) const;
  [[nodiscard]] Array<std::int64_t> read_int(const std::string& path) const;
  [[nodiscard]] Array<std::uint8_t> read_uint8(const std::string& path) const;
  [[nodiscard]] std::vector<std::string> read_strings(const std::string& path) const;

  [[nodiscard]] bool has_attr(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::string attr_string(const std::string& object, const std::string& name) const;
  [[nodiscard]] double attr_double(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::int64_t attr_int(const std::string& object, const std::string& name) const;

  [[nodiscard]] const std::string& path() const { return path_; }

  // --- Validation (each throws InputError "FILE: OBJECT: what") -------------------------
  [[noreturn]] void reject(const std::string& object, const std::string& what) const;
  /// The array has exactly these dimensions.
  template <class T>
  void expect_dims(const std::string& dataset, const Array<T>& a, const Dims& want) const {
    if (a.dims != want) reject(dataset, "shape " + dims_string(a.dims) + ", expected " + dims_string(want));
  }
  /// Every value is finite (and, with positive, > 0).
  void expect_finite(const std::string& dataset, const std::vector<double>& v, bool positive = false) const;
  /// Every value is in the open interval (lo, hi) (NaN fails).
  void expect_open_interval(const std::string& dataset, const std::vector<double>& v, double lo, double hi) const;
  /// Every index is in [lo, hi).
  void expect_index(const std::string& dataset, const std::vector<std::int64_t>& v, std::int64_t lo,
                    std::int64_t hi) const;
  /// Offsets of a CSR-style table: length rows + 1, first 0, non-decreasing, last = total.
  void expect_offsets(const std::string& dataset, const std::vector<std::int64_t>& v, std::size_t rows,
                      std::size_t total) const;
  /// Integer attribute in [lo, hi].
  std::int64_t attr_int_in(const std::string& object, const std::string& name, std::int64_t lo,
                           std::int64_t hi) const;
  /// Finite double attribute.
  double attr_finite(const std::string& object, const std::string& name) const;
  static std::string dims_string(const Dims& d);

 private:
  template <class T>
  Array<T> read_numeric(const std::string& path, hid_t mem_type) const;
  std::string path_;
  hid_t file_ = -1;
};

}  // namespace msfam::io
