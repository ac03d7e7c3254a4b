#pragma once
// The error of bad input files, apart from the HDF5 layer (io/h5.hpp) so that commands can
// throw and catch it without including HDF5.
#include <stdexcept>

namespace msfam::io {

/// Bad input: a file given on the command line that cannot be used as it is (missing,
/// not HDF5, wrong schema, inconsistent shapes, indices out of range, non-finite or
/// non-physical values), or an output path that must not be written. One line naming the
/// file, the dataset and the problem; exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace msfam::io
