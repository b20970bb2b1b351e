// The only translation unit that includes mpi.h (studies/run/mpi_world.h says why).
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <stdexcept>
#include <thread>

#include "studies/run/mpi_world.h"

namespace stewie::studies {
namespace {

// MPI counts are ints: long messages go in pieces of this many bytes.
constexpr std::int64_t kPiece = 1 << 30;
// all_gather's own messages: a tag no caller uses (theirs are small numbers).
constexpr int kGatherTag = 30000;
// Exit code of a job ended because a rank stopped answering.
constexpr int kExitRankSilent = 3;

class MpiWorld final : public loads::Collective {
 public:
  MpiWorld(int* argc, char*** argv, double timeout_s) : timeout_s_(timeout_s) {
    MPI_Init(argc, argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    // The processes that share this machine's memory (and so its cores).
    MPI_Comm local;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &local_size_);
    MPI_Comm_free(&local);
  }
  ~MpiWorld() override { MPI_Finalize(); }
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int local_size() const override { return local_size_; }

  // Every message waits at most timeout_s_ for its peer (--rank-timeout): a rank that has
  // crashed, hung or lost its machine ends the job with its number, rather than hanging it.
  void send(int to, int tag, const std::string& bytes) override {
    std::int64_t n = static_cast<std::int64_t>(bytes.size());
    MPI_Request r;
    MPI_Isend(&n, 1, MPI_INT64_T, to, tag, MPI_COMM_WORLD, &r);
    wait(r, to, "take");
    for (std::int64_t at = 0; at < n; at += kPiece) {
      const int count = static_cast<int>(std::min(kPiece, n - at));
      MPI_Isend(bytes.data() + at, count, MPI_BYTE, to, tag, MPI_COMM_WORLD, &r);
      wait(r, to, "take");
    }
  }
  std::string receive(int from, int tag) override {
    std::int64_t n = 0;
    MPI_Request r;
    MPI_Irecv(&n, 1, MPI_INT64_T, from, tag, MPI_COMM_WORLD, &r);
    wait(r, from, "send");
    std::string bytes(static_cast<std::size_t>(n), '\0');
    for (std::int64_t at = 0; at < n; at += kPiece) {
      const int count = static_cast<int>(std::min(kPiece, n - at));
      MPI_Irecv(bytes.data() + at, count, MPI_BYTE, from, tag, MPI_COMM_WORLD, &r);
      wait(r, from, "send");
    }
    return bytes;
  }
  // Small messages only (agreements, incumbents): gathered on rank 0, which knows which rank is
  // silent, then sent back to each.
  std::vector<std::string> all_gather(const std::string& bytes) override {
    std::vector<std::string> out(size_);
    if (rank_ == 0) {
      out[0] = bytes;
      for (int r = 1; r < size_; ++r) out[r] = receive(r, kGatherTag);
      std::string all;
      for (const auto& b : out) {
        const std::int64_t n = static_cast<std::int64_t>(b.size());
        all.append(reinterpret_cast<const char*>(&n), sizeof n);
        all += b;
      }
      for (int r = 1; r < size_; ++r) send(r, kGatherTag, all);
      return out;
    }
    send(0, kGatherTag, bytes);
    const std::string all = receive(0, kGatherTag);
    std::size_t at = 0;
    for (int r = 0; r < size_; ++r) {
      std::int64_t n = 0;
      if (all.size() - at < sizeof n) throw std::runtime_error("distributed run: a truncated gather");
      std::memcpy(&n, all.data() + at, sizeof n);
      at += sizeof n;
      out[r] = all.substr(at, static_cast<std::size_t>(n));
      at += static_cast<std::size_t>(n);
    }
    return out;
  }
  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);  // MPI_Abort does not return; this is for the compiler
  }

 private:
  // Polls the request until it completes, or ends the job once `peer` has been silent for the
  // timeout. The poll sleeps 1 ms: a message's latency, never a core spun.
  void wait(MPI_Request& request, int peer, const char* what) {
    const auto start = std::chrono::steady_clock::now();
    for (int done = 0;;) {
      MPI_Test(&request, &done, MPI_STATUS_IGNORE);
      if (done) return;
      const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (waited > timeout_s_) {
        std::fprintf(stderr,
                     "stewie (rank %d): rank %d did not %s a message for %.0f s (--rank-timeout %g): it has stopped "
                     "answering; ending the job\n",
                     rank_, peer, what, waited, timeout_s_);
        std::fflush(stderr);
        MPI_Abort(MPI_COMM_WORLD, kExitRankSilent);
        std::exit(kExitRankSilent);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  double timeout_s_;
  int rank_ = 0, size_ = 1, local_size_ = 1;
};

bool set(const char* name) { return std::getenv(name) != nullptr; }

}  // namespace

bool launched_in_parallel() {
  return set("OMPI_COMM_WORLD_SIZE") || set("PMIX_RANK") || set("PMI_RANK") || set("PMI_SIZE") ||
         (set("SLURM_STEP_ID") && set("SLURM_PROCID"));
}

std::unique_ptr<loads::Collective> join_mpi_job(int* argc, char*** argv, double rank_timeout_s) {
  if (!launched_in_parallel()) return nullptr;
  auto world = std::make_unique<MpiWorld>(argc, argv, rank_timeout_s);
  const char* tasks = std::getenv("SLURM_STEP_NUM_TASKS");
  if (world->size() == 1 && tasks && std::atoi(tasks) > 1) {
    throw std::runtime_error(fmt::format(
        "srun started {} tasks but MPI sees 1: each would run the whole study. Start them with an MPI plugin "
        "(srun --mpi=pmix; `srun --mpi=list` shows the ones installed)",
        tasks));
  }
  return world;
}

}  // namespace stewie::studies
