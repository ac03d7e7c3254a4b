// The one-process side of msfam::mpi (tools/mpi/mpi.hpp) and the in-memory HDF5 files the
// ranks exchange: partitions cover an index range exactly once, collectives outside an MPI
// job are the identity, and a file image read back gives the bits written.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "mpi/mpi.hpp"

namespace msfam::mpi {
namespace {

TEST(MpiPartition, BlocksCoverTheRangeInOrderWithSizesWithinOne) {
  for (const Range all : {Range{0, 10}, Range{5, 8}, Range{3, 3}, Range{0, 1}, Range{7, 107}})
    for (int k = 1; k <= 7; ++k) {
      std::int64_t next = all.begin, smallest = all.count(), largest = 0;
      for (int r = 0; r < k; ++r) {
        const Range b = block(all, r, k);
        EXPECT_EQ(b.begin, next) << "rank " << r << " of " << k;
        EXPECT_GE(b.count(), 0);
        smallest = std::min(smallest, b.count());
        largest = std::max(largest, b.count());
        next = b.end;
      }
      EXPECT_EQ(next, all.end) << k << " ranks";
      EXPECT_LE(largest - smallest, 1) << k << " ranks";
    }
  EXPECT_EQ(block({0, 2}, 2, 3).count(), 0);  // more ranks than items: an idle rank
}

TEST(MpiPartition, RoundRobinDealsEveryIndexOnce) {
  for (int k = 1; k <= 5; ++k) {
    std::vector<int> seen(23, 0);
    for (int r = 0; r < k; ++r) {
      std::int64_t previous = -1;
      for (const std::int64_t i : round_robin({0, 23}, r, k)) {
        EXPECT_EQ(i % k, r);
        EXPECT_GT(i, previous);  // ascending
        previous = i;
        ++seen[static_cast<std::size_t>(i)];
      }
    }
    for (const int s : seen) EXPECT_EQ(s, 1) << k << " ranks";
  }
}

TEST(MpiOneProcess, CollectivesAreTheIdentityAndErrorsPassUnchanged) {
  ASSERT_FALSE(distributed());  // the test is not started by mpirun
  EXPECT_EQ(rank(), 0);
  EXPECT_EQ(size(), 1);
  const Bytes b{1, 2, 3};
  EXPECT_EQ(broadcast(b), b);
  ASSERT_EQ(gather(b).size(), 1U);
  EXPECT_EQ(gather(b).front(), b);
  EXPECT_NO_THROW(check());
  // Outside an MPI job collective() is f() itself: the serial messages stay as they are.
  try {
    collective([] { throw cli::UsageError("--n must be even"); });
    FAIL() << "no exception";
  } catch (const cli::UsageError& e) {
    EXPECT_STREQ(e.what(), "--n must be even");
  }
  EXPECT_EQ(status_of(std::make_exception_ptr(cli::UsageError("x"))).exit_code, 2);
  EXPECT_EQ(status_of(std::make_exception_ptr(io::InputError("x"))).exit_code, 2);
  EXPECT_EQ(status_of(std::make_exception_ptr(std::runtime_error("disk full"))).exit_code, 1);
  EXPECT_EQ(status_of(std::make_exception_ptr(std::runtime_error("disk full"))).message, "disk full");
  const Status agreed = finish({2, "bad"}, false);
  EXPECT_EQ(agreed.exit_code, 2);
  EXPECT_EQ(agreed.message, "bad");
}

TEST(InMemoryHdf5, ImageReadBackGivesTheBitsWritten) {
  const std::vector<double> x{0.1, -2.5e-300, 1e308, 3.0};
  const std::vector<std::int64_t> k{-1, 0, 1LL << 40};
  io::FileImage image;
  {
    io::H5Writer out(io::InMemory{}, "test image");
    out.write("/a/x", x, {2, 2});
    out.write("/a/k", k);
    out.attr("/", "n", std::int64_t{7});
    out.attr("/", "label", std::string("slice"));
    image = out.image();
  }
  ASSERT_FALSE(image.empty());
  // Two readers of the same bytes at once (each opens its own copy under its own name).
  const io::H5Reader in(io::InMemory{}, image, "test image");
  const io::H5Reader again(io::InMemory{}, image, "test image");
  const auto rx = in.read_double("/a/x");
  EXPECT_EQ(rx.dims, (io::Dims{2, 2}));
  EXPECT_EQ(rx.data, x);
  EXPECT_EQ(again.read_int("/a/k").data, k);
  EXPECT_EQ(in.attr_int("/", "n"), 7);
  EXPECT_EQ(in.attr_string("/", "label"), "slice");
  // Damaged bytes are bad input, named after the image.
  io::FileImage broken(image.begin(), image.begin() + 100);
  EXPECT_THROW(io::H5Reader(io::InMemory{}, broken, "broken"), io::InputError);
  EXPECT_THROW(io::H5Reader(io::InMemory{}, io::FileImage{}, "empty"), io::InputError);
}

}  // namespace
}  // namespace msfam::mpi
