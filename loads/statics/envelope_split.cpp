// One envelope over the processes of a distributed run (docs/distributed.md): rank r sweeps the
// r-th contiguous run of the poses (the outer loops of the grid), rank 0 merges the shares and
// appends their rows to its file in rank order, which is the grid order.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <thread>

#include "loads/archive.h"
#include "loads/collective.h"
#include "loads/statics/envelope.h"

namespace stewie::loads {
namespace {

// Message tags of the split (loads/collective.h): one stream each.
constexpr int kTagEnvelopeShare = kFirstCaseTag, kTagEnvelopeRows = kFirstCaseTag + 1;
// The rows of a share go to rank 0 in pieces of this size (memory stays flat).
constexpr std::size_t kRowsPiece = 16 << 20;

// TBB threads for an envelope share: the machine's cores split among the ranks on it (each
// rank's arena would otherwise take every core, and N ranks would run N x cores threads). But
// at least 2 when the rows are written: the sweep's writer blocks on the file, and with one
// thread nothing computes meanwhile (measured, docs/distributed.md: 2 ranks of 1 thread took
// 15.7 s on the example envelope where 2 ranks of 2 took 12.6 s, on 2 cores).
int share_threads(const EnvelopeCase& c, const Collective& processes) {
  if (c.threads > 0) return c.threads;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int share = std::max(1, cores / std::max(1, processes.local_size()));
  return c.write_csv ? std::max(2, share) : share;
}

// Returns the outcome on rank 0, null elsewhere.
std::unique_ptr<Outcome> run_envelope_everywhere(const EnvelopeCase& spec, const RunContext& context, Collective& processes) {
  Progress* progress = &context.progress();
  const auto t0 = std::chrono::steady_clock::now();
  const int rank = processes.rank(), size = processes.size();
  EnvelopeCase c = spec;
  if (rank != 0) c.csv_path.clear();  // the other ranks' rows go to a temporary file of their own
  EnvelopeOutcome out = start_envelope(context.plant(), c);
  if (!out.error.empty()) return rank == 0 ? std::make_unique<EnvelopeOutcome>(std::move(out)) : nullptr;

  const long long poses = c.pose_count();
  EnvelopeShare share;
  share.first_pose = static_cast<int>(poses * rank / size);
  share.end_pose = static_cast<int>(poses * (rank + 1) / size);
  share.threads = share_threads(c, processes);
  share.csv_header = rank == 0;
  share.csv_path = out.results_path;
  share.best_of_all = [&](const EnvelopeBest& mine) {
    std::string bytes(sizeof mine, '\0');
    std::memcpy(bytes.data(), &mine, sizeof mine);
    EnvelopeBest best;
    for (const std::string& b : processes.all_gather(bytes)) {
      EnvelopeBest theirs;
      std::memcpy(&theirs, b.data(), sizeof theirs);
      if (theirs.value > best.value || (theirs.value == best.value && theirs.index < best.index)) best = theirs;
    }
    return best;
  };
  const EnvelopePartial part = run_envelope_share(context.plant(), c, share, rank == 0 ? progress : nullptr);

  if (rank != 0) {
    processes.send(0, kTagEnvelopeShare, save_envelope_partial(part));
    // The rows, in pieces; an empty piece ends them.
    if (part.error.empty() && !share.csv_path.empty()) {
      std::ifstream in(share.csv_path, std::ios::binary);
      std::string piece(kRowsPiece, '\0');
      while (in.read(piece.data(), static_cast<std::streamsize>(piece.size())) || in.gcount() > 0) {
        processes.send(0, kTagEnvelopeRows, piece.substr(0, static_cast<std::size_t>(in.gcount())));
      }
    }
    processes.send(0, kTagEnvelopeRows, std::string());
    return nullptr;
  }
  std::vector<EnvelopePartial> shares{part};
  std::FILE* rows = out.results_path.empty() ? nullptr : std::fopen(out.results_path.c_str(), "ab");
  bool rows_failed = !out.results_path.empty() && !rows;
  for (int r = 1; r < size; ++r) {
    shares.push_back(load_envelope_partial(processes.receive(r, kTagEnvelopeShare)));
    for (std::string piece = processes.receive(r, kTagEnvelopeRows); !piece.empty();
         piece = processes.receive(r, kTagEnvelopeRows)) {
      if (rows && std::fwrite(piece.data(), 1, piece.size(), rows) != piece.size()) rows_failed = true;
    }
  }
  if (rows && std::fclose(rows) != 0) rows_failed = true;
  if (rows_failed && shares[0].error.empty()) shares[0].error = fmt::format("cannot write the results file {}", out.results_path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  finish_envelope(context.plant(), c, shares, seconds, share.threads, progress, out);
  return std::make_unique<EnvelopeOutcome>(std::move(out));
}

}  // namespace

// One share of a distributed envelope, between processes.
std::string save_envelope_partial(const EnvelopePartial& p) {
  ArchiveWriter w;
  io(w, const_cast<EnvelopePartial&>(p));
  return std::move(w.out);
}

EnvelopePartial load_envelope_partial(std::string_view bytes) {
  ArchiveReader r(bytes);
  EnvelopePartial p;
  io(r, p);
  if (!r.done()) throw std::runtime_error("envelope share archive: bytes left over after its fields");
  return p;
}


std::unique_ptr<Outcome> EnvelopeAnalysis::run_split(const RunContext& context, Collective& processes) const {
  return run_envelope_everywhere(case_, context, processes);
}

}  // namespace stewie::loads
