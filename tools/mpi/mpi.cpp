#include "mpi/mpi.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>

#include <sys/resource.h>
#include <limits>
#include <new>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/files.hpp"

#ifdef MSFAM_HAVE_MPI
#include <mpi.h>
#endif

namespace msfam::mpi {
namespace {

bool initialized = false;  // MPI_Init was called by Session
int my_rank = 0, world_size = 1;
Traffic my_traffic;

/// Started by an MPI launcher: OpenMPI's mpirun (OMPI_COMM_WORLD_SIZE) or a PMIx/PMI
/// launcher such as Slurm's srun (PMIX_RANK, PMI_RANK).
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef MSFAM_HAVE_MPI
/// An MPI call that failed: MPI's default handler (MPI_ERRORS_ARE_FATAL) aborts the job
/// before this is reached; kept for a communicator with MPI_ERRORS_RETURN.
void mpi_ok(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI call failed: ") + what);
}
/// Waits for a non-blocking collective without spinning: MPI_Test, then a 200 µs sleep.
/// A blocking collective busy-polls, so a rank that waits (idle, or for the root's
/// assembly) would burn a core another rank or another user needs (bench/RESULTS.md "MPI runs").
void wait_idle(MPI_Request& request, const char* what) {
  for (;;) {
    int done = 0;
    mpi_ok(MPI_Test(&request, &done, MPI_STATUS_IGNORE), what);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}
/// Counts above 2^31 − 1 bytes would need derived datatypes; no message of msfam is near.
int message_size(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(fmt::format("MPI message of {} bytes exceeds 2 GiB", bytes));
  return static_cast<int>(bytes);
}
#endif

}  // namespace

Session::Session(int* argc, char*** argv) {
#ifdef MSFAM_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  initialized = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &my_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world_size);
#else
  (void)argc;
  (void)argv;
  (void)launched_by_mpi;
#endif
}

Session::~Session() {
#ifdef MSFAM_HAVE_MPI
  if (initialized) MPI_Finalize();
#endif
}

bool built_with_mpi() {
#ifdef MSFAM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

int rank() { return my_rank; }
int size() { return world_size; }

Status status_of(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const RankFailure& f) {
    return {f.exit_code, f.what()};
  } catch (const cli::UsageError& x) {
    return {2, x.what()};
  } catch (const io::InputError& x) {
    return {2, x.what()};
  } catch (const std::bad_alloc&) {
    return {1, "out of memory (the run needs more memory than is available: fewer trials, disks or states)"};
  } catch (const std::exception& x) {
    return {1, x.what()};
  } catch (...) {
    return {1, "unknown failure"};
  }
}

RankFailure::RankFailure(int failing, int code, const std::string& message)
    : std::runtime_error(distributed() ? fmt::format("rank {} of {}: {}", failing, size(), message) : message),
      failing_rank(failing),
      exit_code(code) {}

void check(const Status& mine) {
  if (!distributed()) {
    if (mine.exit_code != 0) throw RankFailure(0, mine.exit_code, mine.message);
    return;
  }
#ifdef MSFAM_HAVE_MPI
  // Round 1: every rank's exit code; round 2 (only on failure): the failing rank's message.
  std::vector<int> codes(static_cast<std::size_t>(world_size));
  int code = mine.exit_code;
  MPI_Request request;
  mpi_ok(MPI_Iallgather(&code, 1, MPI_INT, codes.data(), 1, MPI_INT, MPI_COMM_WORLD, &request), "MPI_Iallgather");
  wait_idle(request, "MPI_Iallgather");
  my_traffic.sent += static_cast<std::int64_t>(sizeof(int));
  my_traffic.received += static_cast<std::int64_t>(sizeof(int) * codes.size());
  ++my_traffic.messages;
  const auto failed = std::find_if(codes.begin(), codes.end(), [](int c) { return c != 0; });
  if (failed == codes.end()) return;
  const int failing = static_cast<int>(failed - codes.begin());
  Bytes text(mine.message.begin(), mine.message.end());
  int length = message_size(text.size());
  mpi_ok(MPI_Ibcast(&length, 1, MPI_INT, failing, MPI_COMM_WORLD, &request), "MPI_Ibcast");
  wait_idle(request, "MPI_Ibcast");
  text.resize(static_cast<std::size_t>(length));
  mpi_ok(MPI_Ibcast(text.data(), length, MPI_BYTE, failing, MPI_COMM_WORLD, &request), "MPI_Ibcast");
  wait_idle(request, "MPI_Ibcast");
  throw RankFailure(failing, *failed, std::string(text.begin(), text.end()));
#endif
}

Status finish(Status mine, bool already_agreed) {
  if (distributed() && !already_agreed) {
    try {
      check(mine);
    } catch (const RankFailure& f) {
      mine = {f.exit_code, f.what()};
    }
  }
  if (!root()) mine.message.clear();
  return mine;
}

Range block(Range all, int r, int k) {
  const std::int64_t n = std::max<std::int64_t>(0, all.count()), q = n / k, extra = n % k;
  const std::int64_t begin = all.begin + r * q + std::min<std::int64_t>(r, extra);
  return {begin, begin + q + (r < extra ? 1 : 0)};
}

std::vector<std::int64_t> round_robin(Range all, int r, int k) {
  std::vector<std::int64_t> mine;
  for (std::int64_t i = all.begin + r; i < all.end; i += k) mine.push_back(i);
  return mine;
}

std::vector<Bytes> gather(const Bytes& mine) {
  if (!distributed()) return {mine};
  std::vector<Bytes> all;
#ifdef MSFAM_HAVE_MPI
  const int n = message_size(mine.size());
  std::vector<int> sizes(root() ? static_cast<std::size_t>(world_size) : 0), offsets;
  MPI_Request request;
  mpi_ok(MPI_Igather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD, &request), "MPI_Igather");
  wait_idle(request, "MPI_Igather");
  Bytes flat;
  if (root()) {
    std::size_t total = 0;
    for (const int s : sizes) {
      offsets.push_back(message_size(total));
      total += static_cast<std::size_t>(s);
    }
    (void)message_size(total);
    flat.resize(total);
  }
  mpi_ok(MPI_Igatherv(mine.data(), n, MPI_BYTE, flat.data(), sizes.data(), offsets.data(), MPI_BYTE, 0, MPI_COMM_WORLD,
                      &request),
         "MPI_Igatherv");
  wait_idle(request, "MPI_Igatherv");
  ++my_traffic.messages;
  if (!root()) {
    my_traffic.sent += n;
    return all;
  }
  for (int r = 0; r < world_size; ++r) {
    const auto b = flat.begin() + offsets[static_cast<std::size_t>(r)];
    all.emplace_back(b, b + sizes[static_cast<std::size_t>(r)]);
    if (r != 0) my_traffic.received += sizes[static_cast<std::size_t>(r)];
  }
#endif
  return all;
}

Bytes broadcast(const Bytes& from_root) {
  if (!distributed()) return from_root;
  Bytes b = root() ? from_root : Bytes{};
#ifdef MSFAM_HAVE_MPI
  std::uint64_t n = b.size();
  MPI_Request request;
  mpi_ok(MPI_Ibcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD, &request), "MPI_Ibcast");
  wait_idle(request, "MPI_Ibcast");
  b.resize(n);
  mpi_ok(MPI_Ibcast(b.data(), message_size(n), MPI_BYTE, 0, MPI_COMM_WORLD, &request), "MPI_Ibcast");
  wait_idle(request, "MPI_Ibcast");
  ++my_traffic.messages;
  // The root sends its buffer to every other rank (counted once per receiver).
  if (root())
    my_traffic.sent += static_cast<std::int64_t>(n) * (world_size - 1);
  else
    my_traffic.received += static_cast<std::int64_t>(n);
#endif
  return b;
}

Traffic traffic() { return my_traffic; }

std::vector<Traffic> gather_traffic() {
  Traffic t = my_traffic;  // before this call's own bytes
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  t.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                  1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  Bytes mine(sizeof(Traffic));
  std::copy_n(reinterpret_cast<const unsigned char*>(&t), sizeof(Traffic), mine.begin());
  std::vector<Traffic> all;
  for (const Bytes& b : gather(mine)) {
    Traffic x;
    std::copy_n(b.begin(), sizeof(Traffic), reinterpret_cast<unsigned char*>(&x));
    all.push_back(x);
  }
  return all;
}

}  // namespace msfam::mpi
