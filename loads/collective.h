#pragma once
// The processes of a distributed run, as a case that splits itself over them sees them
// (Analysis::run_split: the envelope sweeps a share of its grid on each). The MPI world
// implements it (studies/run/mpi_world.cpp); loads/ never sees MPI.
//
// Message tags: below kFirstCaseTag are the runner's (studies/run/run.cpp); a case that splits
// itself uses kFirstCaseTag and up. Messages between two processes with one tag arrive in the
// order they were sent.

#include <string>
#include <vector>

namespace stewie::loads {

inline constexpr int kFirstCaseTag = 100;

class Collective {
 public:
  virtual ~Collective() = default;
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

}  // namespace stewie::loads
