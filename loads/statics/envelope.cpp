#include "loads/statics/envelope.h"
#include "loads/statics/envelope_kernel.h"
#include "loads/statics/envelope_stream.h"
#include "loads/archive.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/parallel_reduce.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <mutex>
#include <random>

#include "dynamics/reactions.h"
#include "geometry/units.h"
#include "loads/statics/quasi_static.h"

namespace stewie::loads {
namespace {
using namespace envelope_internal;  // the kernel and the stream (envelope_kernel.h, envelope_stream.h)

// A block (one pipeline token) is at least one pose, and about this many cases.
constexpr long long kCasesPerBlock = 32768;

// ---- The sweep -------------------------------------------------------------------------

struct Block {
  int first_pose = 0, last_pose = 0;  // [first, last)
  Reducer worst;
  std::string gz;
};

// Sweeps one share of the grid (all of it in one process): poses [first_, end_).
class EnvelopeRunner {
 public:
  EnvelopeRunner(const dynamics::Plant& plant, const EnvelopeCase& c, const EnvelopeShare& share, Progress* progress,
                 EnvelopePartial* out)
      : s_(plant, c), c_(c), share_(share), first_(share.first_pose), end_(share.end_pose), progress_(progress),
        out_(*out) {}

  // Errors in the run itself (the CSV) come back as a message; empty when it went well. A
  // share whose file cannot be written sweeps nothing but still takes its part in
  // best_of_all, so that the other shares do not wait for it.
  std::string run() {
    out_.first_pose = first_, out_.end_pose = end_;
    out_.pose_margin.assign(end_ - first_, std::numeric_limits<double>::quiet_NaN());
    seeds_.assign(static_cast<std::size_t>(end_ - first_) * s_.P, LinkSeed{});
    if (!share_.csv_path.empty()) {
      csv_ = std::fopen(share_.csv_path.c_str(), "wb");
      if (!csv_) {
        write_failed_ = true;
        write_errno_ = errno;
        end_ = first_;
      } else {
        if (share_.csv_header) {
          GzipMember header;
          std::string h = "case,roll_rad,pitch_rad,heave_m,load_factor_x_g,load_factor_y_g,load_factor_z_g,payload_kg";
          for (const auto& leg : s_.robot.legs) h += "," + leg.name + "_torque_Nm";
          header.append(h + ",max_joint_force_N,max_joint\n");
          write(header.finish());
        }
        format_tables();
      }
    }
    const int threads = share_.threads > 0 ? share_.threads : c_.threads;
    tbb::task_arena arena(arena_threads(threads));
    out_.threads = arena.max_concurrency();
    arena.execute([&] { first_pass(); });
    if (s_.links) arena.execute([&] { link_pass(); });
    if (csv_ && std::fclose(csv_) != 0 && !write_failed_) write_failed_ = true, write_errno_ = errno;
    csv_ = nullptr;
    // The reason as the system gives it: "No space left on device" when the disk is full.
    if (write_failed_) return fmt::format("cannot write the results file {}: {}", share_.csv_path, std::strerror(write_errno_));
    return {};
  }

  const Reducer& worst() const { return worst_; }
  const Sweep& sweep() const { return s_; }

 private:
  void format_tables() {
    char buf[kMaxRow];
    for (int d = 0; d < s_.D; ++d) {
      for (int m = 0; m < s_.M; ++m) {
        const Vector3d n = c_.directions[d] * s_.mags_g[m];
        char* p = buf;
        for (int k = 0; k < 3; ++k) p = put(put(p, n[k], 7), ',');
        load_text_.emplace_back(buf, p);
      }
    }
    for (double m : c_.payloads_kg) {
      char* p = put(put(buf, m, 10), ',');
      payload_text_.emplace_back(buf, p);
    }
  }

  void write(const std::string& bytes) {
    if (bytes.empty() || write_failed_) return;
    if (std::fwrite(bytes.data(), 1, bytes.size(), csv_) != bytes.size()) write_failed_ = true, write_errno_ = errno;
  }

  // Pass 1, every case: servo torques, joint forces, the rows, and the link stress seeds.
  void first_pass() {
    const int poses = end_;
    const int per_block = static_cast<int>(std::max<long long>(1, kCasesPerBlock / std::max<long long>(1, c_.cases_per_pose())));
    int next = first_;
    tbb::parallel_pipeline(
        static_cast<std::size_t>(2 * out_.threads + 1),
        tbb::make_filter<void, std::shared_ptr<Block>>(tbb::filter_mode::serial_in_order,
                                                       [&](tbb::flow_control& fc) -> std::shared_ptr<Block> {
                                                         if (next >= poses) {
                                                           fc.stop();
                                                           return nullptr;
                                                         }
                                                         auto b = std::make_shared<Block>();
                                                         b->first_pose = next;
                                                         b->last_pose = next = std::min(poses, next + per_block);
                                                         return b;
                                                       }) &
            tbb::make_filter<std::shared_ptr<Block>, std::shared_ptr<Block>>(
                tbb::filter_mode::parallel, [&](std::shared_ptr<Block> b) { return compute(std::move(b)); }) &
            tbb::make_filter<std::shared_ptr<Block>, void>(tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Block> b) {
              // In pose order: the file's rows are in case order, whatever the thread count.
              write(b->gz);
              worst_.merge(b->worst);
              report_progress(0.9 * (b->last_pose - first_) / std::max(1, end_ - first_));
            }));
  }

  std::shared_ptr<Block> compute(std::shared_ptr<Block> b) {
    std::optional<GzipMember> gz;
    if (csv_) gz.emplace();
    Reducer& w = b->worst;
    // The allowable the quasi-static case takes its margins against (stall, or the datasheet's,
    // times the holding fraction).
    const double allowable = s_.robot.servo.allowable_torque_Nm();
    for (int pose = b->first_pose; pose < b->last_pose; ++pose) {
      const PoseState ps = s_.solve_pose(pose);
      switch (ps.status) {
        case PoseStatus::kBeyondTravel: ++w.beyond_travel; continue;
        case PoseStatus::kUnreachable: ++w.unreachable; continue;
        case PoseStatus::kSingular: ++w.singular; continue;
        case PoseStatus::kOk: break;
      }
      ++w.poses;
      std::string pose_text;
      if (gz) {
        char buf[kMaxRow];
        char* p = buf;
        for (double v : {s_.roll(pose), s_.pitch(pose), s_.heave(pose)}) p = put(put(p, v, 10), ',');
        pose_text.assign(buf, p);
      }
      double pose_max_torque = 0.0;
      for (int pl = 0; pl < s_.P; ++pl) {
        const UnitResponses& u = ps.unit[pl];
        const long long base = s_.index(pose, pl, 0, 0);
        for (int dm = 0; dm < s_.D * s_.M; ++dm) {
          const long long idx = base + dm;
          const Vector3d& g = s_.gravity[dm];
          const Vector3d tau = u.torque * g;
          const Eigen::Matrix<double, 3 * kNumJoints, 1> f = u.force * g;
          // Within a block the index only grows, so "larger" alone keeps the first of equals.
          for (int i = 0; i < kNumLegs; ++i) {
            const double a = std::abs(tau[i]);
            if (a > w.servo[i].value) w.servo[i].value = a, w.servo[i].index = idx, w.servo[i].signed_value = tau[i];
            pose_max_torque = std::max(pose_max_torque, a);
          }
          double f2_max = -1.0;
          int j_max = 0;
          for (int j = 0; j < kNumJoints; ++j) {
            const double f2 = f.segment<3>(3 * j).squaredNorm();
            if (f2 > w.joint[j].value) w.joint[j].value = f2, w.joint[j].index = idx;
            if (f2 > f2_max) f2_max = f2, j_max = j;
          }
          if (gz) {
            char* p = put(put(gz->row(), idx), ',');
            p = put(p, pose_text);
            p = put(p, load_text_[dm]);
            p = put(p, payload_text_[pl]);
            for (int i = 0; i < kNumLegs; ++i) p = put(put(p, tau[i], 7), ',');
            p = put(put(p, std::sqrt(f2_max), 7), ',');
            p = put(p, dynamics::joint_name(j_max));
            *p++ = '\n';
            gz->end_row(p);
          }
        }
        w.cases += static_cast<long long>(s_.D) * s_.M;
        if (s_.links) seed_links(ps, pose, pl, w);
      }
      out_.pose_margin[pose - first_] = margin_of_safety(allowable, c_.factor_of_safety, pose_max_torque);
    }
    if (gz) b->gz = gz->finish();
    return b;
  }

  // The link stress bound of every direction at this pose and payload, and the exact value of
  // the direction with the largest bound: a good first incumbent for the branch and bound.
  void seed_links(const PoseState& ps, int pose, int pl, Reducer& w) {
    LinkSeed& seed = seeds_[static_cast<std::size_t>(pose - first_) * s_.P + pl];
    for (int k = 0; k < 3; ++k) seed.unit_utilisation[k] = Sweep::utilisation(s_.link_summary(ps, pl, Vector3d::Unit(k)));
    for (int d = 0; d < s_.D; ++d) {
      const double ub = link_bound(seed, s_.gravity[d * s_.M + s_.m_max]);
      if (ub > seed.max_bound) seed.max_bound = ub, seed.seed_direction = d;
    }
    const int d = seed.seed_direction;
    w.link.consider(Sweep::utilisation(s_.link_summary(ps, pl, s_.gravity[d * s_.M + s_.m_max])),
                    s_.index(pose, pl, d, s_.m_max));
    evaluations_ += 4;
  }

  // Pass 2: every (pose, payload, direction) whose bound reaches the incumbent is evaluated,
  // largest bound first. The incumbent is the best seed, the same whatever the thread count,
  // so the evaluations (not only the answer) are the same on any number of threads. Only the
  // largest magnitude is evaluated: the utilisation is homogeneous of degree 1 in g, so it is
  // the largest there (the link result is exact, not sampled).
  void link_pass() {
    const Best incumbent = share_.best_of_all ? Best(share_.best_of_all(worst_.link)) : worst_.link;
    const int poses = std::max(1, end_ - first_);
    std::atomic<int> done{0};
    const Reducer found = tbb::parallel_reduce(
        tbb::blocked_range<int>(first_, std::max(first_, end_)), Reducer{},
        [&](const tbb::blocked_range<int>& r, Reducer w) {
          for (int pose = r.begin(); pose != r.end(); ++pose) {
            bool any = false;
            for (int pl = 0; pl < s_.P && !any; ++pl) {
              const LinkSeed& seed = seeds_[static_cast<std::size_t>(pose - first_) * s_.P + pl];
              any = seed.seed_direction >= 0 && seed.max_bound >= incumbent.value;
            }
            if (any) refine(pose, incumbent, w);
            const int n = ++done;
            report_progress(0.9 + 0.1 * n / poses);
          }
          return w;
        },
        [](Reducer a, const Reducer& b) {
          a.merge(b);
          return a;
        });
    worst_.link.merge(found.link);
  }

  void refine(int pose, const Best& incumbent, Reducer& w) {
    const PoseState ps = s_.solve_pose(pose);
    if (ps.status != PoseStatus::kOk) return;
    std::vector<std::pair<double, int>> order(s_.D);
    for (int pl = 0; pl < s_.P; ++pl) {
      const LinkSeed& seed = seeds_[static_cast<std::size_t>(pose - first_) * s_.P + pl];
      if (seed.seed_direction < 0 || seed.max_bound < incumbent.value) continue;
      for (int d = 0; d < s_.D; ++d) order[d] = {-link_bound(seed, s_.gravity[d * s_.M + s_.m_max]), d};
      std::sort(order.begin(), order.end());
      double bar = incumbent.value;
      for (const auto& [neg_ub, d] : order) {
        if (-neg_ub < bar) break;  // nothing from here on can reach the best so far
        if (d == seed.seed_direction) continue;
        const double u = Sweep::utilisation(s_.link_summary(ps, pl, s_.gravity[d * s_.M + s_.m_max]));
        ++evaluations_;
        w.link.consider(u, s_.index(pose, pl, d, s_.m_max));
        bar = std::max(bar, u);
      }
    }
  }

  // From any thread; a Progress need not be thread-safe, so one caller at a time, and only
  // forward (a busy thread skips its update rather than wait).
  void report_progress(double fraction) {
    if (!progress_) return;
    std::unique_lock<std::mutex> lock(progress_mutex_, std::try_to_lock);
    if (!lock.owns_lock() || fraction <= progress_reported_) return;
    progress_reported_ = fraction;
    progress_->update(fraction);
  }

 public:
  long long evaluations() const { return evaluations_; }

 private:
  Sweep s_;
  const EnvelopeCase& c_;
  const EnvelopeShare& share_;
  int first_, end_;
  Progress* progress_;
  EnvelopePartial& out_;
  Reducer worst_;
  std::vector<LinkSeed> seeds_;
  std::atomic<long long> evaluations_{0};
  std::FILE* csv_ = nullptr;
  bool write_failed_ = false;
  int write_errno_ = 0;
  std::vector<std::string> load_text_, payload_text_;
  std::mutex progress_mutex_;
  double progress_reported_ = -1.0;
};

// The kernel's answer for one case, for the self-check and the heat maps.
struct KernelCase {
  Vector3d torque_Nm;
  std::array<Vector3d, kNumJoints> force_N;
};
KernelCase kernel_case(const PoseState& ps, int payload, const Vector3d& g) {
  KernelCase k;
  k.torque_Nm = ps.unit[payload].torque * g;
  for (int j = 0; j < kNumJoints; ++j) k.force_N[j] = ps.unit[payload].force.block<3, 3>(3 * j, 0) * g;
  return k;
}

void self_check(const dynamics::Plant& plant, const Sweep& s, const EnvelopeCase& c, EnvelopeOutcome& out) {
  std::vector<int> evaluated;
  for (int p = 0; p < static_cast<int>(out.pose_margin.size()); ++p)
    if (!std::isnan(out.pose_margin[p])) evaluated.push_back(p);
  if (evaluated.empty() || c.self_check_samples <= 0) return;
  std::mt19937_64 rng(c.seed);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); };
  EnvelopeSelfCheck& sc = out.self_check;
  for (int n = 0; n < c.self_check_samples; ++n) {
    const int pose = evaluated[pick(static_cast<int>(evaluated.size()))];
    const int pl = pick(s.P), d = pick(s.D), m = pick(s.M);
    const EnvelopePoint pt = envelope_point(c, s.index(pose, pl, d, m));
    const PoseState ps = s.solve_pose(pose);
    const Vector3d g = s.gravity[d * s.M + m];  // the sweep's own numbers
    const KernelCase k = kernel_case(ps, pl, g);

    QuasiStaticCase q;
    q.name = fmt::format("{}#{}", c.name, pt.index);
    q.gravity_B_mps2 = g;
    q.payload = c.payload(pt.payload);
    q.pose.roll_rad = pt.roll_rad, q.pose.pitch_rad = pt.pitch_rad, q.pose.heave_m = pt.heave_m;
    q.factor_of_safety = c.factor_of_safety;
    const QuasiStaticOutcome ref = evaluate(plant, q);
    ++sc.sampled;
    if (!ref.ok()) {
      sc.worst_relative_difference = std::numeric_limits<double>::infinity();
      sc.error = ref.error;
      continue;
    }
    double tau_scale = 1e-6, dtau = 0.0, f_scale = 1e-3, df = 0.0;
    for (int i = 0; i < kNumLegs; ++i) {
      tau_scale = std::max(tau_scale, std::abs(ref.servos[i].torque_Nm));
      dtau = std::max(dtau, std::abs(ref.servos[i].torque_Nm - k.torque_Nm[i]));
    }
    for (const auto& j : ref.joints) {
      f_scale = std::max(f_scale, j.force_B_N.norm());
      df = std::max(df, (j.force_B_N - k.force_N[j.id]).norm());
    }
    sc.worst_relative_difference = std::max({sc.worst_relative_difference, dtau / tau_scale, df / f_scale});

    if (s.links) {
      const LinkStressSummary mine = s.link_summary(ps, pl, g);
      const LinkStressSummary theirs = link_stress_summary(s.robot, ref.config, ref.joints, g, c.strength);
      const double scale = std::max(theirs.max_von_mises_Pa, 1.0);
      sc.link_stress_relative_difference =
          std::max(sc.link_stress_relative_difference, std::abs(mine.max_von_mises_Pa - theirs.max_von_mises_Pa) / scale);
      LinkSeed seed;
      for (int a = 0; a < 3; ++a) seed.unit_utilisation[a] = Sweep::utilisation(s.link_summary(ps, pl, Vector3d::Unit(a)));
      if (Sweep::utilisation(mine) > link_bound(seed, g)) ++sc.link_bound_violations;
    }
  }
}

}  // namespace

std::vector<Eigen::Vector3d> fibonacci_sphere(int count) {
  std::vector<Vector3d> out;
  const double golden_angle = units::kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    out.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return out;
}

dynamics::Payload EnvelopeCase::payload(int i) const { return scaled_payload(payload_body, payloads_kg.at(i)); }

Eigen::Vector3d EnvelopePoint::gravity_B_mps2() const { return load_factor_g * units::kStandardGravity_mps2; }

EnvelopePoint envelope_point(const EnvelopeCase& c, long long index) {
  EnvelopePoint p;
  p.index = index;
  const long long M = c.magnitude_g.steps, D = static_cast<long long>(c.directions.size()),
                  P = static_cast<long long>(c.payloads_kg.size());
  p.magnitude = static_cast<int>(index % M);
  index /= M;
  p.direction = static_cast<int>(index % D);
  index /= D;
  p.payload = static_cast<int>(index % P);
  p.pose = static_cast<int>(index / P);
  const int nh = c.heave_m.steps, np = c.pitch_rad.steps;
  p.roll_rad = c.roll_rad.at(p.pose / (nh * np));
  p.pitch_rad = c.pitch_rad.at((p.pose / nh) % np);
  p.heave_m = c.heave_m.at(p.pose % nh);
  p.load_factor_g = c.directions[p.direction] * c.magnitude_g.at(p.magnitude);
  p.payload_kg = c.payloads_kg[p.payload];
  return p;
}

SizeEstimate estimate_envelope(const dynamics::Plant& plant, const EnvelopeCase& c, int threads) {
  const dynamics::Robot& robot = plant.robot();
  // In double: a grid at every key's limit has 1.6e15 cases, past a 32-bit count.
  const double poses = static_cast<double>(c.roll_rad.steps) * c.pitch_rad.steps * c.heave_m.steps;
  const double P = static_cast<double>(c.payloads_kg.size()), D = static_cast<double>(c.directions.size());
  const double M = c.magnitude_g.steps;
  const bool links = c.link_stress && (robot.structure.crank.has_value() || robot.structure.rod.has_value());
  SizeEstimate e;
  e.cases = poses * P * D * M;
  e.grid = fmt::format("{:.0f} poses x {:.0f} payloads x {:.0f} directions x {:.0f} magnitudes", poses, P, D, M);
  const double per_core = c.write_csv ? 650e3 : 3.8e6;  // docs/envelope.md, "Speed"
  e.rate = fmt::format("{:.3g} cases/s a core{}, docs/envelope.md", per_core, c.write_csv ? " with the rows" : "");
  e.seconds = e.cases / (per_core * std::max(1, threads));
  // What the sweep holds: two margins per pose (the maps), link seeds per pose and payload, the
  // gravity table and, with rows, their formatted load texts per direction and magnitude.
  e.memory_bytes = poses * 2 * sizeof(double) + (links ? poses * P * sizeof(LinkSeed) : 0.0) +
                   D * M * (sizeof(Vector3d) + (c.write_csv ? 96.0 : 0.0)) + P * 64.0;
  e.disk_bytes = c.write_csv ? e.cases * 41.0 : 0.0;  // 41 bytes a case compressed (docs/envelope.md)
  return e;
}

EnvelopeOutcome start_envelope(const dynamics::Plant& plant, const EnvelopeCase& c) {
  EnvelopeOutcome out;
  out.name = c.name;
  out.type = EnvelopeAnalysis::kType;
  out.input = c;
  out.allowable_torque_Nm = plant.robot().servo.allowable_torque_Nm();
  out.poses_total = c.pose_count();
  out.cases_total = c.case_count();
  if (c.directions.empty() || c.payloads_kg.empty() || c.magnitude_g.steps < 1 || c.pose_count() < 1) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': the envelope is empty: it needs at least one pose, direction, magnitude and payload",
                            c.name);
    out.headline = out.error;
    return out;
  }
  if (c.write_csv) {
    out.results_csv = "results.csv.gz";
    if (c.csv_path.empty()) {
      out.results_path = temporary_csv_path(c.name);
      out.temporary_file = std::shared_ptr<const std::string>(new std::string(out.results_path), [](const std::string* p) {
        std::error_code ec;
        std::filesystem::remove(*p, ec);
        delete p;
      });
    } else {
      out.results_path = c.csv_path;
    }
  }
  return out;
}

EnvelopePartial run_envelope_share(const dynamics::Plant& plant, const EnvelopeCase& c, const EnvelopeShare& share,
                                   Progress* progress) {
  EnvelopePartial part;
  EnvelopeRunner runner(plant, c, share, progress, &part);
  part.error = runner.run();
  const Reducer& w = runner.worst();
  for (int i = 0; i < kNumLegs; ++i) part.servo[i] = w.servo[i];
  for (int j = 0; j < kNumJoints; ++j) part.joint[j] = w.joint[j];
  part.link = w.link;
  part.cases = w.cases;
  part.poses = w.poses, part.beyond_travel = w.beyond_travel, part.unreachable = w.unreachable, part.singular = w.singular;
  part.link_evaluations = runner.evaluations();
  return part;
}

EnvelopeOutcome run_envelope(const dynamics::Plant& plant, const EnvelopeCase& c, Progress* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  EnvelopeOutcome out = start_envelope(plant, c);
  if (!out.error.empty()) return out;
  EnvelopeShare whole;
  whole.first_pose = 0, whole.end_pose = c.pose_count();
  whole.csv_path = out.results_path;
  std::vector<EnvelopePartial> shares;
  shares.push_back(run_envelope_share(plant, c, whole, progress));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  finish_envelope(plant, c, shares, seconds, c.threads, progress, out);
  return out;
}

void finish_envelope(const dynamics::Plant& plant, const EnvelopeCase& c, const std::vector<EnvelopePartial>& shares,
                     double sweep_seconds, int threads, Progress* progress, EnvelopeOutcome& out) {
  auto error = [&](const std::string& why) {
    out.verdict = Verdict::kError;
    out.error = fmt::format("case '{}': {}", c.name, why);
    out.headline = out.error;
  };
  // The shares' reducers merged (ties to the smaller case index: any order gives one answer),
  // their heat-map rows laid end to end.
  const Sweep s(plant, c);
  Reducer w;
  long long evaluations = 0;
  out.threads = 0;
  out.pose_margin.clear();
  for (const EnvelopePartial& p : shares) {
    if (!p.error.empty()) return error(p.error);
    Reducer r;
    for (int i = 0; i < kNumLegs; ++i) r.servo[i] = Best(p.servo[i]);
    for (int j = 0; j < kNumJoints; ++j) r.joint[j] = Best(p.joint[j]);
    r.link = Best(p.link);
    r.cases = p.cases, r.poses = p.poses, r.beyond_travel = p.beyond_travel, r.unreachable = p.unreachable,
    r.singular = p.singular;
    w.merge(r);
    evaluations += p.link_evaluations;
    out.threads += p.threads;
    out.pose_margin.insert(out.pose_margin.end(), p.pose_margin.begin(), p.pose_margin.end());
  }
  if (static_cast<int>(out.pose_margin.size()) != c.pose_count()) {
    return error(fmt::format("the shares cover {} of the {} poses", out.pose_margin.size(), c.pose_count()));
  }
  out.seconds = sweep_seconds;
  out.cases_evaluated = w.cases;
  out.poses_evaluated = w.poses;
  out.skipped_beyond_travel = w.beyond_travel;
  out.skipped_unreachable = w.unreachable;
  out.skipped_singular = w.singular;
  out.poses_skipped = w.beyond_travel + w.unreachable + w.singular;
  if (out.poses_evaluated == 0) {
    return error(fmt::format("no pose of the envelope can be evaluated ({} beyond the servo travel, {} unreachable, {} singular)",
                             out.skipped_beyond_travel, out.skipped_unreachable, out.skipped_singular));
  }

  // The worst of each, and of each kind: larger value first, then the smaller case index, then
  // the smaller leg or joint number.
  const dynamics::Robot& robot = plant.robot();
  int worst_leg = 0, worst_joint = 0;
  for (int i = 0; i < kNumLegs; ++i) {
    EnvelopeServo& sv = out.servos[i];
    sv.name = robot.legs[i].name;
    sv.torque_Nm = w.servo[i].signed_value;
    sv.margin = margin_of_safety(out.allowable_torque_Nm, c.factor_of_safety, w.servo[i].value);
    sv.gear_torque_Nm = sv.torque_Nm;  // at rest the gears carry the motor's torque
    sv.gear_margin = margin_of_safety(robot.servo.gear_strength_Nm, c.factor_of_safety, w.servo[i].value);
    sv.at = envelope_point(c, w.servo[i].index);
    if (w.servo[worst_leg].beats(w.servo[i].value, w.servo[i].index)) worst_leg = i;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    EnvelopeJoint& jt = out.joints[j];
    jt.name = dynamics::joint_name(j);
    jt.force_N = std::sqrt(w.joint[j].value);
    jt.at = envelope_point(c, w.joint[j].index);
    if (w.joint[worst_joint].beats(w.joint[j].value, w.joint[j].index)) worst_joint = j;
  }
  out.worst_servo = out.servos[worst_leg];
  out.worst_joint = out.joints[worst_joint];

  if (s.links) {
    // The winner's details, re-solved: the same inputs give the same numbers.
    EnvelopeLink l;
    l.at = envelope_point(c, w.link.index);
    const PoseState ps = s.solve_pose(l.at.pose);
    const LinkStressSummary sum = s.link_summary(ps, l.at.payload, s.gravity[l.at.direction * s.M + l.at.magnitude]);
    l.name = sum.link;
    l.von_mises_Pa = sum.max_von_mises_Pa;
    l.margin_yield = sum.worst_margin_yield;
    l.evaluations = evaluations;
    l.candidates = static_cast<long long>(out.poses_evaluated) * s.P * s.D;
    out.link = l;
  }

  // The heat map of the worst direction: the sweep kept only each pose's worst over all of
  // them, and the worst direction is known only now; re-solving each pose is cheap.
  out.pose_margin_worst_direction.assign(out.poses_total, std::numeric_limits<double>::quiet_NaN());
  {
    tbb::task_arena arena(arena_threads(threads));
    const int d = out.worst_servo.at.direction;
    arena.execute([&] {
      tbb::parallel_for(0, out.poses_total, [&](int pose) {
        if (std::isnan(out.pose_margin[pose])) return;
        const PoseState ps = s.solve_pose(pose);
        if (ps.status != PoseStatus::kOk) return;
        double worst = 0.0;
        for (int pl = 0; pl < s.P; ++pl)
          for (int m = 0; m < s.M; ++m)
            worst = std::max(worst, (ps.unit[pl].torque * s.gravity[d * s.M + m]).cwiseAbs().maxCoeff());
        out.pose_margin_worst_direction[pose] = margin_of_safety(out.allowable_torque_Nm, c.factor_of_safety, worst);
      });
    });
  }

  const auto t1 = std::chrono::steady_clock::now();
  self_check(plant, s, c, out);
  out.self_check_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  if (progress) progress->update(1.0);

  bool pass = out.worst_servo.margin >= 0.0 && out.worst_servo.gear_margin >= 0.0;
  out.governing.consider("servo", out.worst_servo.name, out.worst_servo.margin);
  out.governing.consider("gear", out.worst_servo.name, out.worst_servo.gear_margin);
  if (out.link) {
    pass = pass && out.link->margin_yield >= 0.0;
    out.governing.consider("link_stress", out.link->name, out.link->margin_yield);
  }
  out.verdict = pass ? Verdict::kPass : Verdict::kFail;
  const EnvelopePoint& at = out.worst_servo.at;
  out.headline = fmt::format(
      "worst servo {} {:.4f} N m (margin {:+.2f}) at roll {:.1f} pitch {:.1f} deg heave {:.1f} mm, {} g, {} kg; joint {} "
      "{:.2f} N{}; {} cases ({} poses skipped), {:.3g} cases/s",
      out.worst_servo.name, out.worst_servo.torque_Nm, out.worst_servo.margin, units::rad_to_deg(at.roll_rad),
      units::rad_to_deg(at.pitch_rad), units::m_to_mm(at.heave_m), fmt::format("[{:.3g}, {:.3g}, {:.3g}]", at.load_factor_g.x(),
                                                                          at.load_factor_g.y(), at.load_factor_g.z()),
      at.payload_kg, out.worst_joint.name, out.worst_joint.force_N,
      out.link ? fmt::format("; link {} margin {:+.2f}", out.link->name, out.link->margin_yield) : "", out.cases_evaluated,
      out.poses_skipped, out.cases_per_s());
}

// The results another process gets (loads/archive.h).
// Not results_path nor temporary_file: the rows are in a file of the sender's (a distributed
// envelope ships its shares instead, EnvelopePartial, and its rows separately).
STEWIE_OUTCOME_FIELDS(EnvelopeOutcome, x.allowable_torque_Nm, x.cases_total, x.cases_evaluated, x.poses_total, x.poses_evaluated, x.poses_skipped, x.skipped_beyond_travel, x.skipped_unreachable, x.skipped_singular, x.servos, x.joints, x.worst_servo, x.worst_joint, x.link, x.self_check, x.pose_margin, x.pose_margin_worst_direction, x.seconds, x.self_check_seconds, x.threads, x.results_csv)

}  // namespace stewie::loads
