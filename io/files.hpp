#pragma once
// What commands need of the file layer without including HDF5 (io/h5.hpp): the error of
// bad input files, the output guard (refused output paths, files rewritten in place),
// temporary text outputs renamed on commit, and whether an HDF5 write failed.
#include <stdexcept>
#include <string>

namespace msfam::io {

/// Bad input: a file given on the command line that cannot be used as it is (missing,
/// not HDF5, wrong schema, inconsistent shapes, indices out of range, non-finite or
/// non-physical values), or an output path that must not be written. One line naming the
/// file, the dataset and the problem; exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Throws InputError if `path` must not be written as an output: an existing directory,
/// device, FIFO or socket, or the same file (inode) as an input opened by an H5Reader of
/// this process (unless allow_rewrite(path) was called). H5Writer calls it; stages call it
/// early (cli::check_output_path) so that a bad -o does not cost the run.
void check_writable_output(const std::string& path);
/// Declare that this process reads `path` in order to rewrite it (resume, in-place
/// completion): H5Writer may then replace it (the path as given, existing or not yet).
void allow_rewrite(const std::string& path);

/// A temporary output file of a writer other than H5Writer (text exports): removed by the
/// destructor unless commit() renamed it onto the final path (after fsync and the output
/// guard), and on SIGINT/SIGTERM/SIGHUP like H5Writer's.
class TempOutput {
 public:
  explicit TempOutput(std::string final_path);
  ~TempOutput();
  TempOutput(const TempOutput&) = delete;
  TempOutput& operator=(const TempOutput&) = delete;
  [[nodiscard]] const std::string& path() const { return tmp_path_; }
  void commit();

 private:
  std::string final_path_, tmp_path_;
  int slot_ = -1;
  bool committed_ = false;
};

/// The root attribute `stage` of an HDF5 file ("" if it has none); InputError
/// "PATH is not an HDF5 file" if it cannot be opened as one.
std::string file_stage(const std::string& path);

/// True once an HDF5 write failed (disk full, I/O error). The HDF5 library may then hold
/// a file it cannot flush, and its atexit shutdown (H5_term_library) would touch it; main
/// ends such a run with std::_Exit after its one-line error (nothing else to clean up:
/// the temporary file is already removed).
bool hdf5_write_failed();

}  // namespace msfam::io
