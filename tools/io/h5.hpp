#pragma once
// Thin RAII layer over the HDF5 C API: just what the pipeline stages need.
//
// Every stage writes its output through H5Writer, which creates `PATH.tmp.<pid>` and
// renames it onto PATH only in commit(): a killed or failed run never leaves a
// half-written file under the final name (POSIX rename is atomic on one filesystem).
// Datasets are row-major arrays of double / int64 / uint8 (h5py reads them as numpy
// arrays); intermediate groups are created on demand, so "/packings/phi_j" just works.
#include <cstdint>
#include <string>
#include <vector>

#include <hdf5.h>

namespace msfam::io {

using Dims = std::vector<hsize_t>;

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
  [[nodiscard]] const std::string& final_path() const { return final_path_; }

 private:
  hid_t ensure_object(const std::string& object);
  void write_raw(const std::string& path, hid_t mem_type, const void* data, Dims dims,
                 std::size_t count);
  std::string final_path_;
  std::string tmp_path_;
  hid_t file_ = -1;
  bool committed_ = false;
};

class H5Reader {
 public:
  /// Throws std::runtime_error("cannot open HDF5 file PATH") on failure.
  explicit H5Reader(const std::string& path);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  [[nodiscard]] bool exists(const std::string& path) const;
  [[nodiscard]] Array<double> read_double(const std::string& path) const;
  [[nodiscard]] Array<std::int64_t> read_int(const std::string& path) const;
  [[nodiscard]] Array<std::uint8_t> read_uint8(const std::string& path) const;
  [[nodiscard]] std::vector<std::string> read_strings(const std::string& path) const;

  [[nodiscard]] bool has_attr(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::string attr_string(const std::string& object, const std::string& name) const;
  [[nodiscard]] double attr_double(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::int64_t attr_int(const std::string& object, const std::string& name) const;

  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  template <class T>
  Array<T> read_numeric(const std::string& path, hid_t mem_type) const;
  std::string path_;
  hid_t file_ = -1;
};

}  // namespace msfam::io
