#pragma once
// The MPI world: the processes of one distributed run (the ranks of an MPI job:
// docs/distributed.md) as a loads::Collective, so that one translation unit
// (studies/run/mpi_world.cpp, linked into the stewie binary only) includes mpi.h.
// studies/run/run.cpp splits a study over them.

#include <memory>
#include <string>
#include <vector>

#include "loads/collective.h"

namespace stewie::studies {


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
std::unique_ptr<loads::Collective> join_mpi_job(int* argc, char*** argv, double rank_timeout_s = 600.0);

}  // namespace stewie::studies
