// The pieces of a distributed run (docs/distributed.md) that need no MPI: the outcome archive
// round trip for every kind of case, and an envelope split into shares that run at once (as
// ranks would, here on threads) against the envelope run whole. The 2-rank run itself is the
// ctest distributed_two_ranks (tests/studies/distributed_compare.py).
#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <thread>
#include <zlib.h>

#include "loads/statics/envelope.h"
#include "loads/outcome_archive.h"
#include "loads/statics/quasi_static.h"
#include "studies/cases/case_kind.h"
#include "studies/run/run.h"

namespace stewie::studies {
namespace {

// A case of every kind, each with results away from their defaults (tests/studies/distributed/).
const std::string kStudy = std::string(STEWIE_SOURCE_DIR) + "/tests/studies/distributed/study.yaml";

const StudyReport& study_report() {
  static const StudyReport report = run_study(kStudy, nullptr);
  return report;
}

// Everything a kind renders of one outcome: report.json's fields, its sections, its summary
// (as the only case of its kind), its files.
std::string rendered(const CaseKind& kind, const loads::Outcome& o) {
  const doc::Block section = kind.section(o), summary = kind.summary({&o});
  std::string s = kind.to_json(o).dump(1) + "\n--md\n" + doc::to_markdown(section) + "\n--html\n" + doc::to_html(section) +
                  "\n--summary\n" + doc::to_markdown(summary) + "\n--html summary\n" + doc::to_html(summary);
  ReportFiles files;
  kind.files(o, files);
  for (const auto& [name, content] : files.files()) s += "\n--file " + name + "\n" + content;
  for (const auto& [name, source] : files.copies()) {
    std::ifstream in(source, std::ios::binary);
    s += "\n--copied file " + name + "\n" + std::string(std::istreambuf_iterator<char>(in), {});
  }
  return s;
}

// Loads the archive of `o` into a blank outcome of its case, as rank 0 does with another rank's.
std::unique_ptr<loads::Outcome> shipped(const loads::Analysis& a, const loads::RunContext& context, const loads::Outcome& o) {
  std::unique_ptr<loads::Outcome> blank = a.blank_outcome(context);
  if (!blank) return nullptr;
  loads::load_outcome(loads::save_outcome(o), *blank);
  // An envelope's rows stay in the sender's file (a distributed envelope ships its shares
  // instead): point the copy at the same file.
  if (const auto* e = dynamic_cast<const loads::EnvelopeOutcome*>(&o)) {
    auto& copy = dynamic_cast<loads::EnvelopeOutcome&>(*blank);
    copy.results_path = e->results_path, copy.temporary_file = e->temporary_file;
  }
  return blank;
}

TEST(OutcomeArchive, EveryKindRendersTheSameAfterARoundTrip) {
  const StudyReport& report = study_report();
  const loads::RunContext context(*report.plant, nullptr);
  std::set<std::string> kinds;
  for (std::size_t i = 0; i < report.cases.size(); ++i) {
    const loads::Outcome& o = *report.cases[i];
    const CaseKind* kind = find_case_kind(o.type);
    ASSERT_NE(kind, nullptr) << o.type;
    const std::unique_ptr<loads::Outcome> copy = shipped(*report.study.cases[i], context, o);
    ASSERT_NE(copy, nullptr) << o.type << ": no blank_outcome()";
    EXPECT_TRUE(o.ok()) << o.name << ": " << o.error;
    EXPECT_EQ(rendered(*kind, o), rendered(*kind, *copy))
        << o.name << " (" << o.type << "): a field not in loads/outcome_archive.cpp?";
    kinds.insert(o.type);
  }
  // The study must hold a case of every kind, or a new kind would go untested.
  for (const CaseKind* k : case_kinds()) EXPECT_EQ(kinds.count(k->type()), 1u) << "no " << k->type() << " case in " << kStudy;
}

TEST(OutcomeArchive, TheComparisonSeesAChangedResult) {
  // The round-trip test finds a forgotten field only if a changed value changes what is
  // rendered: change one and look.
  const StudyReport& report = study_report();
  const loads::RunContext context(*report.plant, nullptr);
  for (std::size_t i = 0; i < report.cases.size(); ++i) {
    const loads::Outcome& o = *report.cases[i];
    auto copy = shipped(*report.study.cases[i], context, o);
    if (auto* q = dynamic_cast<loads::QuasiStaticOutcome*>(copy.get())) {
      q->servos.at(1).torque_Nm *= 1.0 + 1e-9;
      EXPECT_NE(rendered(*find_case_kind(o.type), o), rendered(*find_case_kind(o.type), *copy));
      return;
    }
  }
  FAIL() << "no quasi-static case";
}

TEST(OutcomeArchive, RefusesAnotherTypeAndShortBytes) {
  const StudyReport& report = study_report();
  const loads::RunContext context(*report.plant, nullptr);
  const std::string qs = loads::save_outcome(*report.cases.at(0));  // pad-1g, quasi-static
  const auto* transient = report.study.cases.at(5).get();           // settle-6g
  ASSERT_STREQ(transient->type(), "transient");
  auto blank = transient->blank_outcome(context);
  try {
    loads::load_outcome(qs, *blank);
    FAIL() << "loaded a quasi-static outcome into a transient one";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("type 'quasi_static' loaded into one of type 'transient'"), std::string::npos)
        << e.what();
  }
  auto same = report.study.cases.at(0)->blank_outcome(context);
  EXPECT_THROW(loads::load_outcome(qs.substr(0, qs.size() / 2), *same), std::runtime_error);
}

std::string gunzip(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  std::string out;
  char buf[1 << 16];
  for (int n; f && (n = gzread(f, buf, sizeof buf)) > 0;) out.append(buf, n);
  if (f) gzclose(f);
  return out;
}

// What every process would do at once, on threads: the incumbent exchange of the link search
// is a collective, so the shares must run together.
class Rendezvous {
 public:
  explicit Rendezvous(int n) : n_(n) {}
  loads::EnvelopeBest best_of_all(const loads::EnvelopeBest& mine) {
    std::unique_lock<std::mutex> lock(m_);
    const int round = round_;
    if (arrived_ == 0) best_ = loads::EnvelopeBest{};
    if (mine.value > best_.value || (mine.value == best_.value && mine.index < best_.index)) best_ = mine;
    if (++arrived_ == n_) {
      arrived_ = 0, ++round_, result_ = best_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return round_ != round; });
    }
    return result_;
  }

 private:
  const int n_;
  std::mutex m_;
  std::condition_variable cv_;
  int arrived_ = 0, round_ = 0;
  loads::EnvelopeBest best_, result_;
};

TEST(EnvelopeShares, ThreeSharesMergeToTheWholeEnvelope) {
  const StudyReport& report = study_report();
  const auto* analysis = dynamic_cast<const loads::EnvelopeAnalysis*>(report.study.cases.at(4).get());
  ASSERT_NE(analysis, nullptr);
  const loads::EnvelopeCase& c = analysis->spec();
  const auto& whole = dynamic_cast<const loads::EnvelopeOutcome&>(*report.cases.at(4));

  // Three shares (uneven: 75 poses), each on its own thread and file, the first with the header.
  constexpr int kShares = 3;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stewie-envelope-shares";
  std::filesystem::create_directories(dir);
  loads::EnvelopeOutcome merged = loads::start_envelope(*report.plant, c);
  Rendezvous rendezvous(kShares);
  std::vector<loads::EnvelopePartial> parts(kShares);
  std::vector<std::string> paths(kShares);
  std::vector<std::thread> threads;
  for (int r = 0; r < kShares; ++r) {
    paths[r] = r == 0 ? merged.results_path : (dir / ("share" + std::to_string(r) + ".csv.gz")).string();
    threads.emplace_back([&, r] {
      loads::EnvelopeShare share;
      share.first_pose = c.pose_count() * r / kShares, share.end_pose = c.pose_count() * (r + 1) / kShares;
      share.threads = 1, share.csv_header = r == 0, share.csv_path = paths[r];
      share.best_of_all = [&](const loads::EnvelopeBest& b) { return rendezvous.best_of_all(b); };
      // Through the archive, as between ranks.
      parts[r] = loads::load_envelope_partial(loads::save_envelope_partial(loads::run_envelope_share(*report.plant, c, share)));
    });
  }
  for (auto& t : threads) t.join();
  {
    std::ofstream out(merged.results_path, std::ios::binary | std::ios::app);
    for (int r = 1; r < kShares; ++r) out << std::ifstream(paths[r], std::ios::binary).rdbuf();
  }
  loads::finish_envelope(*report.plant, c, parts, whole.seconds, 1, nullptr, merged);

  const CaseKind& kind = *find_case_kind("envelope");
  nlohmann::json a = kind.to_json(whole), b = kind.to_json(merged);
  for (auto* j : {&a, &b}) j->erase("timing"), (*j)["self_check"].erase("seconds");
  EXPECT_EQ(a.dump(1), b.dump(1));
  EXPECT_EQ(whole.link->evaluations, merged.link->evaluations) << "the shares pruned against another incumbent";
  EXPECT_EQ(gunzip(whole.results_path), gunzip(merged.results_path));
  EXPECT_EQ(whole.pose_margin_worst_direction.size(), merged.pose_margin_worst_direction.size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stewie::studies
