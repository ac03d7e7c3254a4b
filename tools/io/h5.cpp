#include "io/h5.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace msfam::io {
namespace {

// HDF5 prints an error stack to stderr on every failed call; we report our own
// one-line errors instead, so silence the library's automatic printing once.
struct SilenceHdf5 {
  SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const SilenceHdf5 silence_hdf5;

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what); }

std::size_t product(const Dims& d) {
  std::size_t p = 1;
  for (auto x : d) p *= x;
  return p;
}

}  // namespace

H5Writer::H5Writer(std::string final_path) : final_path_(std::move(final_path)) {
  tmp_path_ = final_path_ + ".tmp." + std::to_string(::getpid());
  file_ = H5Fcreate(tmp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) fail("cannot create output file " + final_path_);
}

H5Writer::~H5Writer() {
  if (file_ >= 0) H5Fclose(file_);
  if (!committed_) std::remove(tmp_path_.c_str());
}

hid_t H5Writer::ensure_object(const std::string& object) {
  if (object == "/" || object.empty()) return H5Oopen(file_, "/", H5P_DEFAULT);
  if (H5Lexists(file_, object.c_str(), H5P_DEFAULT) > 0)
    return H5Oopen(file_, object.c_str(), H5P_DEFAULT);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t g = H5Gcreate2(file_, object.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  if (g < 0) fail("cannot create group " + object + " in " + final_path_);
  return g;
}

void H5Writer::write_raw(const std::string& path, hid_t mem_type, const void* data, Dims dims,
                         std::size_t count) {
  if (dims.empty()) dims = {static_cast<hsize_t>(count)};
  if (product(dims) != count) fail("dataset " + path + ": shape does not match data size");
  hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t ds = H5Dcreate2(file_, path.c_str(), mem_type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  if (ds < 0) {
    H5Sclose(space);
    fail("cannot create dataset " + path + " in " + final_path_);
  }
  herr_t st = count ? H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
  H5Dclose(ds);
  H5Sclose(space);
  if (st < 0) fail("cannot write dataset " + path + " in " + final_path_);
}

void H5Writer::write(const std::string& path, const std::vector<double>& v, Dims dims) {
  write_raw(path, H5T_NATIVE_DOUBLE, v.data(), std::move(dims), v.size());
}
void H5Writer::write(const std::string& path, const std::vector<std::int64_t>& v, Dims dims) {
  write_raw(path, H5T_NATIVE_INT64, v.data(), std::move(dims), v.size());
}
void H5Writer::write(const std::string& path, const std::vector<std::uint8_t>& v, Dims dims) {
  write_raw(path, H5T_NATIVE_UINT8, v.data(), std::move(dims), v.size());
}

void H5Writer::write_strings(const std::string& path, const std::vector<std::string>& v) {
  std::vector<const char*> ptrs;
  ptrs.reserve(v.size());
  for (const auto& s : v) ptrs.push_back(s.c_str());
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  write_raw(path, type, ptrs.data(), {}, ptrs.size());
  H5Tclose(type);
}

namespace {
void write_attr(hid_t obj, const std::string& name, hid_t type, const void* value,
                const std::string& where) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = a >= 0 ? H5Awrite(a, type, value) : -1;
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  if (st < 0) fail("cannot write attribute " + name + " in " + where);
}
}  // namespace

void H5Writer::attr(const std::string& object, const std::string& name, const std::string& value) {
  hid_t obj = ensure_object(object);
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const char* p = value.c_str();
  write_attr(obj, name, type, &p, final_path_);
  H5Tclose(type);
  H5Oclose(obj);
}
void H5Writer::attr(const std::string& object, const std::string& name, double value) {
  hid_t obj = ensure_object(object);
  write_attr(obj, name, H5T_NATIVE_DOUBLE, &value, final_path_);
  H5Oclose(obj);
}
void H5Writer::attr(const std::string& object, const std::string& name, std::int64_t value) {
  hid_t obj = ensure_object(object);
  write_attr(obj, name, H5T_NATIVE_INT64, &value, final_path_);
  H5Oclose(obj);
}

void H5Writer::commit() {
  if (committed_) return;
  if (H5Fclose(file_) < 0) {
    file_ = -1;
    fail("cannot finish writing " + final_path_);
  }
  file_ = -1;
  std::error_code ec;
  std::filesystem::rename(tmp_path_, final_path_, ec);
  if (ec) fail("cannot rename temporary file onto " + final_path_ + ": " + ec.message());
  committed_ = true;
}

// ---------------------------------------------------------------------------------------

H5Reader::H5Reader(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) fail("input file " + path + " does not exist");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) fail("cannot open HDF5 file " + path);
}

H5Reader::~H5Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool H5Reader::exists(const std::string& path) const {
  // H5Lexists needs every intermediate link to exist; walk the path.
  std::string partial;
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = path.find('/', pos + 1);
    partial = path.substr(0, pos);
    if (partial.empty() || partial == "/") continue;
    if (H5Lexists(file_, partial.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

template <class T>
Array<T> H5Reader::read_numeric(const std::string& path, hid_t mem_type) const {
  if (!exists(path)) fail(path_ + ": missing dataset " + path);
  hid_t ds = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
  if (ds < 0) fail(path_ + ": cannot open dataset " + path);
  hid_t space = H5Dget_space(ds);
  int rank = H5Sget_simple_extent_ndims(space);
  Array<T> out;
  out.dims.resize(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, out.dims.data(), nullptr);
  out.data.resize(rank > 0 ? product(out.dims) : 1);
  herr_t st = out.data.empty() ? 0
                               : H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                         out.data.data());
  H5Sclose(space);
  H5Dclose(ds);
  if (st < 0) fail(path_ + ": cannot read dataset " + path);
  return out;
}

Array<double> H5Reader::read_double(const std::string& path) const {
  return read_numeric<double>(path, H5T_NATIVE_DOUBLE);
}
Array<std::int64_t> H5Reader::read_int(const std::string& path) const {
  return read_numeric<std::int64_t>(path, H5T_NATIVE_INT64);
}
Array<std::uint8_t> H5Reader::read_uint8(const std::string& path) const {
  return read_numeric<std::uint8_t>(path, H5T_NATIVE_UINT8);
}

std::vector<std::string> H5Reader::read_strings(const std::string& path) const {
  if (!exists(path)) fail(path_ + ": missing dataset " + path);
  hid_t ds = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
  hid_t space = H5Dget_space(ds);
  hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<char*> raw(static_cast<std::size_t>(n), nullptr);
  hid_t ftype = H5Dget_type(ds);
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5Tget_cset(ftype));
  H5Tclose(ftype);
  herr_t st = n ? H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) : 0;
  std::vector<std::string> out;
  for (char* p : raw) out.emplace_back(p ? p : "");
  if (n && st >= 0) H5Dvlen_reclaim(type, space, H5P_DEFAULT, raw.data());
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(ds);
  if (st < 0) fail(path_ + ": cannot read strings " + path);
  return out;
}

bool H5Reader::has_attr(const std::string& object, const std::string& name) const {
  if (object != "/" && !exists(object)) return false;
  return H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

namespace {
hid_t open_attr(hid_t file, const std::string& file_path, const std::string& object,
                const std::string& name) {
  hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) fail(file_path + ": missing attribute " + name + " on " + object);
  return a;
}
}  // namespace

std::string H5Reader::attr_string(const std::string& object, const std::string& name) const {
  hid_t a = open_attr(file_, path_, object, name);
  hid_t ftype = H5Aget_type(a);
  std::string out;
  if (H5Tis_variable_str(ftype) > 0) {
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5Tget_cset(ftype));  // HDF5 will not convert UTF-8 to ASCII
    char* p = nullptr;
    if (H5Aread(a, type, &p) >= 0 && p) {
      out = p;
      H5free_memory(p);
    }
    H5Tclose(type);
  } else {
    std::vector<char> buf(H5Tget_size(ftype) + 1, '\0');
    H5Aread(a, ftype, buf.data());
    out = buf.data();
  }
  H5Tclose(ftype);
  H5Aclose(a);
  return out;
}

double H5Reader::attr_double(const std::string& object, const std::string& name) const {
  hid_t a = open_attr(file_, path_, object, name);
  double v = 0;
  herr_t st = H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  if (st < 0) fail(path_ + ": attribute " + name + " is not a number");
  return v;
}

std::int64_t H5Reader::attr_int(const std::string& object, const std::string& name) const {
  hid_t a = open_attr(file_, path_, object, name);
  std::int64_t v = 0;
  herr_t st = H5Aread(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  if (st < 0) fail(path_ + ": attribute " + name + " is not an integer");
  return v;
}

}  // namespace msfam::io
