#pragma once
// The processes of one distributed run (the ranks of an MPI job: docs/distributed.md), behind
// a small interface so that one translation unit (studies/run/mpi_world.cpp, linked into the
// stewie binary only) includes mpi.h. studies/run/run.cpp splits a study over them.

#include <memory>
#include <string>
#include <vector>

namespace stewie::studies {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;  ///< 0 .. size() - 1; rank 0 writes the report
  virtual int size() const = 0;
  /// The processes of this job on this machine (they share its cores).
  virtual int local_size() const = 0;
  /// Blocking point-to-point messages of any length (sent in pieces below MPI's int count).
  /// Messages between two processes with one tag arrive in the order they were sent.
  virtual void send(int to, int tag, const std::string& bytes) = 0;
  virtual std::string receive(int from, int tag) = 0;
  /// Every process's `bytes`, in rank order, on every process. Collective: every process calls
  /// it, in the same order as every other collective call.
  virtual std::vector<std::string> all_gather(const std::string& bytes) = 0;
  /// Ends every process of the job with `code`: for an error after which the others would
  /// wait forever for this one.
  [[noreturn]] virtual void abort(int code) = 0;
};

/// True when a parallel launcher started this process: mpirun (OMPI_COMM_WORLD_SIZE), a PMIx
/// or PMI launcher (PMIX_RANK, PMI_RANK, PMI_SIZE), or a Slurm job step (srun: SLURM_STEP_ID
/// with SLURM_PROCID; a batch script alone is not a step).
bool launched_in_parallel();

/// Joins the MPI job (MPI_Init; MPI_Finalize when the returned object goes) when
/// launched_in_parallel(), else returns null and MPI is never initialised, so a normal run is
/// untouched. Throws std::runtime_error when the launcher started several tasks but MPI sees
/// only one (srun without a PMI plugin: each task would run the whole study).
///
/// Each message waits at most `rank_timeout_s` for its peer; past that the job ends (exit 3)
/// with a line naming the silent rank. It must exceed the longest time one rank may compute
/// while another waits for it (the imbalance of the split, not the whole run).
std::unique_ptr<Communicator> join_mpi_job(int* argc, char*** argv, double rank_timeout_s = 600.0);

}  // namespace stewie::studies
