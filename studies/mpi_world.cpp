// The only translation unit that includes mpi.h (studies/communicator.h says why).
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fmt/format.h>
#include <stdexcept>

#include "studies/communicator.h"

namespace stewie::studies {
namespace {

// MPI counts are ints: long messages go in pieces of this many bytes.
constexpr std::int64_t kPiece = 1 << 30;

class MpiWorld final : public Communicator {
 public:
  MpiWorld(int* argc, char*** argv) {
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

  void send(int to, int tag, const std::string& bytes) override {
    std::int64_t n = static_cast<std::int64_t>(bytes.size());
    MPI_Send(&n, 1, MPI_INT64_T, to, tag, MPI_COMM_WORLD);
    for (std::int64_t at = 0; at < n; at += kPiece) {
      const int count = static_cast<int>(std::min(kPiece, n - at));
      MPI_Send(bytes.data() + at, count, MPI_BYTE, to, tag, MPI_COMM_WORLD);
    }
  }
  std::string receive(int from, int tag) override {
    std::int64_t n = 0;
    MPI_Recv(&n, 1, MPI_INT64_T, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::string bytes(static_cast<std::size_t>(n), '\0');
    for (std::int64_t at = 0; at < n; at += kPiece) {
      const int count = static_cast<int>(std::min(kPiece, n - at));
      MPI_Recv(bytes.data() + at, count, MPI_BYTE, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
    return bytes;
  }
  // Small messages only (agreements, incumbents): one gather of the lengths, one of the bytes.
  std::vector<std::string> all_gather(const std::string& bytes) override {
    int n = static_cast<int>(bytes.size());
    std::vector<int> counts(size_), offsets(size_);
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < size_; ++r) offsets[r] = total, total += counts[r];
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(bytes.data(), n, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (int r = 0; r < size_; ++r) out.push_back(all.substr(offsets[r], counts[r]));
    return out;
  }
  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);  // MPI_Abort does not return; this is for the compiler
  }

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1;
};

bool set(const char* name) { return std::getenv(name) != nullptr; }

}  // namespace

bool launched_in_parallel() {
  return set("OMPI_COMM_WORLD_SIZE") || set("PMIX_RANK") || set("PMI_RANK") || set("PMI_SIZE") ||
         (set("SLURM_STEP_ID") && set("SLURM_PROCID"));
}

std::unique_ptr<Communicator> join_mpi_job(int* argc, char*** argv) {
  if (!launched_in_parallel()) return nullptr;
  auto world = std::make_unique<MpiWorld>(argc, argv);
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
