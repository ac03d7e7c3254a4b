#pragma once
// msfam::mpi — one msfam command over the ranks of an MPI job (docs/methods.md §12).
//
// The only place that includes <mpi.h>. Built with MPI when CMake finds it (the macro
// MSFAM_HAVE_MPI); without it, or in a process not started by mpirun/srun, every call
// below is the one-process case (rank 0 of 1) and no MPI function is called, so a plain
// `msfam …` behaves exactly as a build without MPI.
//
// Failure protocol. A rank that fails must not leave the others waiting in a collective:
//  - work that can throw runs inside collective(f) (or is followed by check()): every
//    rank then learns, in the same collective, whether any rank failed, and all of them
//    throw RankFailure with the lowest failing rank's exit code and one-line message;
//  - an exception that escapes a command on one rank is reported by main through
//    finish(), whose check() is matched by the check the other ranks are waiting in
//    (every check is the same MPI_Allgather, so they match wherever they are called);
//  - data collectives (gather, broadcast) follow a check directly, with nothing between
//    that can throw, so a failing rank is never expected in one of them.
// A rank killed by a signal is handled by mpirun, which ends the job (non-zero exit).
#include <cstdint>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace msfam::mpi {

using Bytes = std::vector<unsigned char>;

/// MPI for the life of main: MPI_Init_thread (funneled: OpenMP threads never call MPI)
/// only in a process started by an MPI launcher (OpenMPI's mpirun sets
/// OMPI_COMM_WORLD_SIZE, Slurm's srun with PMIx sets PMIX_RANK); MPI_Finalize at the end.
class Session {
 public:
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// True if this binary was built with MPI.
bool built_with_mpi();
/// This process's rank and the job's size (0 and 1 outside an MPI job).
int rank();
int size();
inline bool root() { return rank() == 0; }
/// More than one rank: the work is split, only the root writes and prints.
inline bool distributed() { return size() > 1; }

/// The exit code (1 runtime failure, 2 usage error or bad input: msfam.cpp) and the
/// one-line message of a caught exception.
struct Status {
  int exit_code = 0;
  std::string message;
};
Status status_of(std::exception_ptr e);

/// A failure of some rank, thrown on every rank by check(): the failing rank's message,
/// prefixed "rank R of K: " in a distributed run, and its exit code.
struct RankFailure : std::runtime_error {
  RankFailure(int failing_rank, int exit_code, const std::string& message);
  int failing_rank;
  int exit_code;
};

/// Collective: every rank gives its status (exit_code 0: fine). If any rank failed,
/// throws RankFailure on every rank (the lowest failing rank's status).
void check(const Status& mine = {});

/// Runs f on this rank, then check()s with its status: collective.
/// Outside a distributed run it is just f() (exceptions unchanged). A RankFailure from a
/// collective inside f is rethrown as it is: every rank already threw it.
template <class F>
void collective(F&& f) {
  if (!distributed()) return static_cast<void>(f());
  Status mine;
  try {
    f();
  } catch (const RankFailure&) {
    throw;
  } catch (...) {
    mine = status_of(std::current_exception());
  }
  check(mine);
}

/// What main does with a command's status: in a distributed run, the ranks agree on it
/// (unless it came from a RankFailure, which they already agree on), so that every rank
/// exits with the same code and only the root prints. Returns the status to report
/// (message empty on ranks other than the root).
Status finish(Status mine, bool already_agreed);

/// A half-open index range [begin, end).
struct Range {
  std::int64_t begin = 0, end = 0;
  [[nodiscard]] std::int64_t count() const { return end - begin; }
};
/// Block partition: rank r of k gets the r-th of k contiguous blocks whose sizes differ
/// by at most one (the first count % k blocks are the longer); empty when count < k.
Range block(Range all, int r, int k);
/// Round-robin partition: the indices all.begin + r, all.begin + r + k, …
std::vector<std::int64_t> round_robin(Range all, int r, int k);

/// Collective: every rank's buffer at the root, in rank order (the root's own first);
/// empty on the other ranks. With a block partition, rank order is item order.
std::vector<Bytes> gather(const Bytes& mine);
/// Collective: the root's buffer on every rank.
Bytes broadcast(const Bytes& from_root);
/// Bytes this rank sent and received through the calls above (the communication volume;
/// bench/RESULTS.md "MPI runs").
struct Traffic {
  std::int64_t sent = 0, received = 0, messages = 0;
  double cpu_seconds = 0;  ///< this process's user + system CPU time (getrusage), at gather_traffic()
};
Traffic traffic();
/// Collective: every rank's traffic at the root (rank order), empty elsewhere.
std::vector<Traffic> gather_traffic();

}  // namespace msfam::mpi
