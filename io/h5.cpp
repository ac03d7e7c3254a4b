#include "io/h5.hpp"

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <limits>
#include <memory>
#include <stdexcept>

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/stat.h>
#include <unistd.h>

namespace msfam::io {
namespace {

// HDF5 prints an error stack to stderr on every failed call; we report our own
// one-line errors instead, so silence the library's automatic printing once.
struct SilenceHdf5 {
  SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const SilenceHdf5 silence_hdf5;

std::atomic<bool> write_failed{false};

/// A write-side failure (I/O, disk full): exit code 1.
/// errno is set to 0 before each HDF5 write call, so a system error (ENOSPC, EIO) seen
/// here is that call's.
[[noreturn]] void fail(const std::string& what) {
  write_failed = true;
  const int err = errno;
  throw std::runtime_error(err ? what + ": " + std::strerror(err) : what);
}
/// A read-side failure (missing, unreadable or malformed input): exit code 2.
[[noreturn]] void bad_input(const std::string& what) { throw InputError(what); }

/// Elements of an array of these dimensions; 0 if the product overflows std::size_t.
std::size_t product(const Dims& d) {
  std::size_t p = 1;
  for (auto x : d) {
    if (x != 0 && p > std::numeric_limits<std::size_t>::max() / x) return 0;
    p *= static_cast<std::size_t>(x);
  }
  return p;
}
/// Datasets larger than this many elements are refused (a corrupt header would otherwise
/// ask for terabytes): 2^31, far above any file the pipeline writes.
constexpr std::size_t kMaxElements = std::size_t{1} << 31;

// --- Inputs of this process, for the same-inode guard of outputs ------------------------
struct FileId {
  dev_t dev;
  ino_t ino;
  std::string path;
};
std::mutex files_mutex;
std::vector<FileId>& inputs() {
  static std::vector<FileId> v;
  return v;
}
std::vector<std::string>& rewritable() {
  static std::vector<std::string> v;
  return v;
}
bool same(const FileId& a, const struct stat& st) { return a.dev == st.st_dev && a.ino == st.st_ino; }

// --- Temporary files removed on SIGINT/SIGTERM/SIGHUP -----------------------------------
// The handler may only call async-signal-safe functions: it walks a fixed table of
// NUL-terminated paths (slots claimed with an atomic flag) and unlinks them, then re-raises
// the signal with its default action so the exit status still says "killed by SIGxxx".
struct TempSlot {
  std::atomic<bool> used{false};
  std::array<char, 4096> path{};
};
std::array<TempSlot, 32> temp_slots;

extern "C" void remove_temporaries_and_reraise(int sig) {
  for (auto& slot : temp_slots)
    if (slot.used.load()) ::unlink(slot.path.data());
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_signal_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      ::sigaction(sig, nullptr, &old);
      if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
      struct sigaction sa {};
      sa.sa_handler = remove_temporaries_and_reraise;
      sigemptyset(&sa.sa_mask);
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

int claim_temp_slot(const std::string& path) {
  if (path.size() >= temp_slots[0].path.size()) return -1;
  for (std::size_t i = 0; i < temp_slots.size(); ++i) {
    bool expected = false;
    if (temp_slots[i].used.load()) continue;
    std::memcpy(temp_slots[i].path.data(), path.c_str(), path.size() + 1);
    if (temp_slots[i].used.compare_exchange_strong(expected, true)) return static_cast<int>(i);
  }
  return -1;  // more than 32 open writers: the file is still removed on every error path
}
void release_temp_slot(int slot) {
  if (slot >= 0) temp_slots[static_cast<std::size_t>(slot)].used = false;
}

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) return;
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // EINVAL: the file system does not support fsync (e.g. some FUSE mounts): nothing to do.
  if (rc != 0 && err != EINVAL) fail("cannot sync " + path + ": " + std::strerror(err));
}

}  // namespace

bool hdf5_write_failed() { return write_failed.load(); }

namespace {
/// False if a contiguous or compact dataset stores fewer bytes than its shape needs: a
/// corrupt header (flipped bytes) for which H5Dread of libhdf5 1.10 copies past the end
/// of its buffer and segfaults (found by tests/fuzz). Chunked data (possibly compressed,
/// possibly with unwritten chunks read as the fill value) is not checked here; the
/// pipeline writes contiguous datasets only.
bool storage_holds(hid_t ds, std::size_t bytes) {
  const hid_t dcpl = H5Dget_create_plist(ds);
  if (dcpl < 0) return false;
  const H5D_layout_t layout = H5Pget_layout(dcpl);
  H5Pclose(dcpl);
  if (layout == H5D_CHUNKED || layout == H5D_VIRTUAL) return true;
  if (layout != H5D_CONTIGUOUS && layout != H5D_COMPACT) return false;
  return bytes == 0 || H5Dget_storage_size(ds) >= bytes;
}
}  // namespace

void check_writable_output(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;  // a new file
  if (S_ISDIR(st.st_mode)) bad_input("output " + path + " is a directory");
  if (!S_ISREG(st.st_mode))
    bad_input("output " + path + " is a device, FIFO or socket, not a regular file; refusing to replace it");
  const std::lock_guard<std::mutex> lock(files_mutex);
  for (const auto& r : rewritable())
    if (r == path) return;
  for (const auto& in : inputs())
    if (same(in, st))
      bad_input("output " + path + " is the input file " + in.path + "; refusing to overwrite an input (choose another -o)");
}

void allow_rewrite(const std::string& path) {
  const std::lock_guard<std::mutex> lock(files_mutex);
  rewritable().push_back(path);
}

H5Writer::H5Writer(std::string final_path) : final_path_(std::move(final_path)) {
  temp_.emplace(final_path_);
  tmp_path_ = temp_->path();
  file_ = H5Fcreate(tmp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error("cannot create output file " + final_path_);
}

namespace {
/// File access through the core (memory) driver, without a backing file.
hid_t core_access(std::size_t increment) {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, increment, 0);
  return fapl;
}
/// A name no other open in-memory file of this process has (HDF5 refuses to open one
/// name twice).
std::string unique_memory_name(const std::string& name) {
  static std::atomic<std::uint64_t> counter{0};
  return "memory:" + std::to_string(counter++) + ":" + name;
}
}  // namespace

H5Writer::H5Writer(InMemory, std::string name) : final_path_(std::move(name)) {
  tmp_path_ = unique_memory_name(final_path_);
  const hid_t fapl = core_access(1 << 20);
  file_ = H5Fcreate(tmp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file_ < 0) throw std::runtime_error("cannot create the in-memory file " + final_path_);
}

FileImage H5Writer::image() {
  if (temp_ || file_ < 0) throw std::logic_error("H5Writer::image: not an open in-memory file");
  FileImage bytes;
  const ssize_t size = H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0 ? -1 : H5Fget_file_image(file_, nullptr, 0);
  if (size >= 0) {
    bytes.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(file_, bytes.data(), bytes.size()) != size) bytes.clear();
  }
  H5Fclose(file_);
  file_ = -1;
  committed_ = true;
  if (size < 0 || bytes.size() != static_cast<std::size_t>(size))
    throw std::runtime_error("cannot take the image of the in-memory file " + final_path_);
  return bytes;
}

H5Writer::~H5Writer() {
  if (file_ >= 0 && H5Fclose(file_) < 0) write_failed = true;
  // temp_ (destroyed after this body) removes the temporary file unless committed.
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
  errno = 0;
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
  errno = 0;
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
  errno = 0;
  if (H5Fclose(file_) < 0) {
    file_ = -1;
    fail("cannot finish writing " + final_path_);
  }
  file_ = -1;
  if (temp_) temp_->commit();
  committed_ = true;
}

TempOutput::TempOutput(std::string final_path) : final_path_(std::move(final_path)) {
  check_writable_output(final_path_);
  install_signal_cleanup();
  tmp_path_ = final_path_ + ".tmp." + std::to_string(::getpid());
  slot_ = claim_temp_slot(tmp_path_);
}

TempOutput::~TempOutput() {
  if (!committed_) std::remove(tmp_path_.c_str());
  release_temp_slot(slot_);
}

void TempOutput::commit() {
  errno = 0;
  fsync_path(tmp_path_, O_RDONLY);
  check_writable_output(final_path_);  // again: an input may have been opened since
  std::error_code ec;
  std::filesystem::rename(tmp_path_, final_path_, ec);
  if (ec) fail("cannot rename temporary file onto " + final_path_ + ": " + ec.message());
  committed_ = true;
  const std::filesystem::path dir = std::filesystem::path(final_path_).parent_path();
  fsync_path(dir.empty() ? std::string(".") : dir.string(), O_RDONLY | O_DIRECTORY);
}

// ---------------------------------------------------------------------------------------

H5Reader::H5Reader(const std::string& path) : path_(path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) bad_input("input file " + path + " does not exist");
  if (!S_ISREG(st.st_mode)) bad_input("input " + path + " is not a regular file");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) bad_input("cannot open HDF5 file " + path);
  const std::lock_guard<std::mutex> lock(files_mutex);
  inputs().push_back({st.st_dev, st.st_ino, path});
}

H5Reader::H5Reader(InMemory, const FileImage& image, std::string name) : path_(std::move(name)) {
  const hid_t fapl = core_access(1 << 16);
  // H5Pset_file_image copies the buffer: the reader owns its copy.
  if (image.empty() || H5Pset_file_image(fapl, const_cast<unsigned char*>(image.data()), image.size()) < 0) {
    H5Pclose(fapl);
    bad_input(path_ + ": empty or unusable in-memory file");
  }
  file_ = H5Fopen(unique_memory_name(path_).c_str(), H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  if (file_ < 0) bad_input("cannot open the in-memory HDF5 file " + path_);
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

std::string file_stage(const std::string& path) {
  std::unique_ptr<H5Reader> in;
  try {
    in = std::make_unique<H5Reader>(path);
  } catch (const std::exception&) {
    throw InputError(path + " is not an HDF5 file");
  }
  return in->has_attr("/", "stage") ? in->attr_string("/", "stage") : "";
}

std::vector<std::pair<std::string, std::string>> H5Reader::datasets() const {
  std::vector<std::pair<std::string, std::string>> out;
  auto visit = [](hid_t obj, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type != H5O_TYPE_DATASET) return 0;
    auto& list = *static_cast<std::vector<std::pair<std::string, std::string>>*>(data);
    const hid_t ds = H5Dopen2(obj, name, H5P_DEFAULT);
    const hid_t type = H5Dget_type(ds);
    const H5T_class_t cls = H5Tget_class(type);
    const std::size_t size = H5Tget_size(type);
    std::string word = "other";
    if (cls == H5T_FLOAT && size == 8) word = "double";
    if (cls == H5T_INTEGER && size == 8 && H5Tget_sign(type) == H5T_SGN_2) word = "int64";
    if (cls == H5T_INTEGER && size == 1 && H5Tget_sign(type) == H5T_SGN_NONE) word = "uint8";
    if (cls == H5T_STRING) word = "string";
    H5Tclose(type);
    H5Dclose(ds);
    std::string full = "/";
    full += name;
    list.emplace_back(std::move(full), std::move(word));
    return 0;
  };
  if (H5Ovisit2(file_, H5_INDEX_NAME, H5_ITER_INC, visit, &out, H5O_INFO_BASIC) < 0)
    bad_input(path_ + ": cannot list its datasets");
  return out;
}

template <class T>
Array<T> H5Reader::read_numeric(const std::string& path, hid_t mem_type) const {
  if (!exists(path)) bad_input(path_ + ": missing dataset " + path);
  hid_t ds = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
  if (ds < 0) bad_input(path_ + ": cannot open dataset " + path);
  std::size_t stored_element_size = 0;
  {
    // Floating-point data must be stored as floats, integers as integers: HDF5 would
    // convert silently (φ_J stored as integers, NaN cast to an index).
    const hid_t ftype = H5Dget_type(ds);
    const H5T_class_t stored = H5Tget_class(ftype), wanted = H5Tget_class(mem_type);
    stored_element_size = H5Tget_size(ftype);
    H5Tclose(ftype);
    if (stored != wanted) {
      H5Dclose(ds);
      bad_input(path_ + ": " + path + ": stored as " + (stored == H5T_FLOAT ? "floating point" : stored == H5T_INTEGER ? "integers" : "non-numbers") +
                ", expected " + (wanted == H5T_FLOAT ? "floating point" : "integers"));
    }
  }
  hid_t space = H5Dget_space(ds);
  int rank = H5Sget_simple_extent_ndims(space);
  Array<T> out;
  out.dims.resize(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, out.dims.data(), nullptr);
  const std::size_t elements = rank > 0 ? product(out.dims) : 1;
  if (rank < 0 || elements > kMaxElements || (elements == 0 && rank > 0 && [&] {
        for (auto d : out.dims)
          if (d == 0) return false;
        return true;
      }())) {
    H5Sclose(space);
    H5Dclose(ds);
    bad_input(path_ + ": " + path + ": shape " + dims_string(out.dims) + " is too large");
  }
  if (!storage_holds(ds, elements * stored_element_size)) {
    H5Sclose(space);
    H5Dclose(ds);
    bad_input(path_ + ": " + path + ": stored data is shorter than its shape " + dims_string(out.dims) + " (corrupt file)");
  }
  out.data.resize(elements);
  herr_t st = out.data.empty() ? 0
                               : H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                         out.data.data());
  H5Sclose(space);
  H5Dclose(ds);
  if (st < 0) bad_input(path_ + ": cannot read dataset " + path + " as numbers");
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
  if (!exists(path)) bad_input(path_ + ": missing dataset " + path);
  hid_t ds = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
  if (ds < 0) bad_input(path_ + ": cannot open dataset " + path);
  hid_t space = H5Dget_space(ds);
  hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0 || static_cast<std::size_t>(n) > kMaxElements) {
    H5Sclose(space);
    H5Dclose(ds);
    bad_input(path_ + ": " + path + " is too large");
  }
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
  if (st < 0) bad_input(path_ + ": cannot read strings " + path);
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
  if (a < 0) bad_input(file_path + ": missing attribute " + name + " on " + object);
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
  if (st < 0) bad_input(path_ + ": attribute " + name + " is not a number");
  return v;
}

std::int64_t H5Reader::attr_int(const std::string& object, const std::string& name) const {
  hid_t a = open_attr(file_, path_, object, name);
  std::int64_t v = 0;
  herr_t st = H5Aread(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  if (st < 0) bad_input(path_ + ": attribute " + name + " is not an integer");
  return v;
}

// --- Validation ---------------------------------------------------------------------------

void H5Reader::reject(const std::string& object, const std::string& what) const {
  bad_input(path_ + ": " + object + ": " + what);
}

std::string H5Reader::dims_string(const Dims& d) {
  std::string s = "(";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
  return s + ")";
}

void H5Reader::expect_finite(const std::string& dataset, const std::vector<double>& v, bool positive) const {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || (positive && !(v[i] > 0)))
      reject(dataset, fmt::format("entry {} = {} {}", i, v[i], positive ? "is not finite and > 0" : "is not finite"));
}

void H5Reader::expect_open_interval(const std::string& dataset, const std::vector<double>& v, double lo,
                                    double hi) const {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] > lo && v[i] < hi))
      reject(dataset, fmt::format("entry {} = {} is not in ({}, {})", i, v[i], lo, hi));
}

void H5Reader::expect_index(const std::string& dataset, const std::vector<std::int64_t>& v, std::int64_t lo,
                            std::int64_t hi) const {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] < lo || v[i] >= hi)
      reject(dataset, "entry " + std::to_string(i) + " = " + std::to_string(v[i]) + " is out of range [" +
                          std::to_string(lo) + ", " + std::to_string(hi) + ")");
}

void H5Reader::expect_offsets(const std::string& dataset, const std::vector<std::int64_t>& v, std::size_t rows,
                              std::size_t total) const {
  if (v.size() != rows + 1)
    reject(dataset, "has " + std::to_string(v.size()) + " entries, expected " + std::to_string(rows + 1));
  if (v.front() != 0) reject(dataset, "first offset is " + std::to_string(v.front()) + ", expected 0");
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] < v[i - 1])
      reject(dataset, "offsets decrease at entry " + std::to_string(i) + " (" + std::to_string(v[i - 1]) +
                          " -> " + std::to_string(v[i]) + ")");
  if (static_cast<std::size_t>(v.back()) != total)
    reject(dataset, "last offset is " + std::to_string(v.back()) + ", expected " + std::to_string(total));
}

std::int64_t H5Reader::attr_int_in(const std::string& object, const std::string& name, std::int64_t lo,
                                   std::int64_t hi) const {
  const std::int64_t v = attr_int(object, name);
  if (v < lo || v > hi)
    reject("attribute " + name, std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "]");
  return v;
}

double H5Reader::attr_finite(const std::string& object, const std::string& name) const {
  const double v = attr_double(object, name);
  if (!std::isfinite(v)) reject("attribute " + name, "is not finite");
  return v;
}

}  // namespace msfam::io
