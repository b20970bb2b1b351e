#include "loads/fe/calculix.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "loads/fe/c3d10.h"

namespace stewie::loads::fe {
namespace {

namespace fs = std::filesystem;

// A private folder for one ccx run under TMPDIR (the run's own scratch under --out), removed
// when done: ccx writes spooles.out and other files into its working directory.
class RunFolder {
 public:
  RunFolder() {
    std::string pattern = (fs::temp_directory_path() / "stewie-ccx-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw SolverError("cannot make a temporary folder for CalculiX");
    path_ = pattern;
  }
  ~RunFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The last lines of ccx's output, for an error message.
std::string tail_of(const std::string& text, int lines) {
  std::size_t pos = text.size();
  for (int n = 0; n <= lines && pos > 0; ++n) {
    const std::size_t p = text.rfind('\n', pos - 1);
    if (p == std::string::npos) {
      pos = 0;
      break;
    }
    pos = p;
  }
  return text.substr(pos);
}

// Runs `ccx -i job` in `dir`, its output to dir/ccx.log. Throws SolverError when ccx cannot be
// started, exits non-zero or prints an error.
void run_ccx(const fs::path& dir) {
  const std::string ccx = ccx_command();
  const std::string log = (dir / "ccx.log").string();
  const pid_t pid = ::fork();
  if (pid < 0) throw SolverError("cannot start CalculiX (fork failed)");
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::setenv("OMP_NUM_THREADS", "1", 1);
    ::execlp(ccx.c_str(), ccx.c_str(), "-i", "job", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw SolverError("lost the CalculiX process (waitpid failed)");
  }
  const std::string out = read_text(log);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    throw SolverError(fmt::format("CalculiX's `{}` is not installed or not on PATH (Debian package calculix-ccx; "
                                  "or set STEWIE_CCX to its path)",
                                  ccx));
  }
  const bool failed = !WIFEXITED(status) || WEXITSTATUS(status) != 0;
  const std::size_t err = out.find("*ERROR");
  if (failed || err != std::string::npos) {
    throw SolverError(fmt::format("CalculiX ({}) {}:{}", ccx,
                                  failed ? fmt::format("failed (status {})", status) : std::string("reported an error"),
                                  err != std::string::npos ? "\n" + out.substr(err, 400) : tail_of(out, 8)));
  }
}

void write_mesh(std::ostream& o, const Problem& p) {
  const geometry::TetMesh& m = *p.mesh;
  o << "*HEADING\nstewie: one part, C3D10, SI units\n*NODE, NSET=NALL\n";
  for (std::size_t i = 0; i < m.nodes_S_m.size(); ++i) {
    const auto& x = m.nodes_S_m[i];
    o << fmt::format("{}, {:.12e}, {:.12e}, {:.12e}\n", i + 1, x.x(), x.y(), x.z());
  }
  o << "*ELEMENT, TYPE=C3D10, ELSET=EALL\n";
  for (std::size_t e = 0; e < m.tets.size(); ++e) {
    const auto& t = m.tets[e];
    o << fmt::format("{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}\n", e + 1, t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1,
                     t[4] + 1, t[5] + 1, t[6] + 1, t[7] + 1, t[8] + 1, t[9] + 1);
  }
  o << fmt::format("*MATERIAL, NAME=PART\n*ELASTIC\n{:.12e}, {:.12e}\n*DENSITY\n{:.12e}\n", p.material.E_Pa,
                   p.material.nu, p.material.rho_kgpm3);
  o << "*SOLID SECTION, ELSET=EALL, MATERIAL=PART\n";
  // Ball seats: a reference node and a rotation node per seat, after the mesh's nodes.
  const std::size_t n = m.nodes_S_m.size();
  if (!p.ball_seats.empty()) {
    o << "*NODE, NSET=NBALL\n";
    for (std::size_t k = 0; k < p.ball_seats.size(); ++k) {
      const auto& c = p.ball_seats[k].centre_S_m;
      for (int r = 1; r <= 2; ++r) o << fmt::format("{}, {:.12e}, {:.12e}, {:.12e}\n", n + 2 * k + r, c.x(), c.y(), c.z());
    }
  }
  for (std::size_t k = 0; k < p.ball_seats.size(); ++k) {
    o << fmt::format("*NSET, NSET=SEAT{}\n", k + 1);
    for (int i : p.ball_seats[k].nodes) o << i + 1 << ",\n";
    o << fmt::format("*RIGID BODY, NSET=SEAT{}, REF NODE={}, ROT NODE={}\n", k + 1, n + 2 * k + 1, n + 2 * k + 2);
  }
  if (!p.ball_seats.empty()) {
    o << "*BOUNDARY\n";
    for (std::size_t k = 0; k < p.ball_seats.size(); ++k) o << fmt::format("{}, 1, 3\n", n + 2 * k + 1);
  }
  if (!p.supports.empty()) {
    o << "*NSET, NSET=NFIX\n";
    for (const Support& s : p.supports) o << s.node + 1 << ",\n";
    o << "*BOUNDARY\n";
    for (const Support& s : p.supports) {
      for (int d = 0; d < 3; ++d)
        if (s.fixed[d]) o << fmt::format("{}, {}, {}\n", s.node + 1, d + 1, d + 1);
    }
  }
}

void check_problem(const Problem& p) {
  if (!p.mesh || p.mesh->tets.empty()) throw SolverError("no mesh to solve");
  if (!(p.material.E_Pa > 0) || !(p.material.rho_kgpm3 > 0) || !(p.material.nu > -1 && p.material.nu < 0.5)) {
    throw SolverError(fmt::format("the material needs E > 0, density > 0 and -1 < nu < 0.5 (got E {} Pa, nu {}, rho {})",
                                  p.material.E_Pa, p.material.nu, p.material.rho_kgpm3));
  }
  if (!p.nodal_force_N.empty() && p.nodal_force_N.size() != p.mesh->nodes_S_m.size()) {
    throw SolverError("one nodal force per node expected");
  }
}

// One nodal result block of an ASCII .frd file: its name and values per node (1-based ids).
struct FrdBlock {
  std::string name;
  std::vector<std::vector<double>> values;  // [node][component]
};

std::vector<FrdBlock> read_frd(const fs::path& path, std::size_t nodes) {
  std::ifstream in(path);
  if (!in) throw SolverError(fmt::format("CalculiX wrote no results ({} is missing)", path.filename().string()));
  std::vector<FrdBlock> blocks;
  std::string line;
  FrdBlock* current = nullptr;
  while (std::getline(in, line)) {
    if (line.rfind("  100C", 0) == 0) {
      blocks.emplace_back();
      current = &blocks.back();
      current->values.assign(nodes, {});
      continue;
    }
    if (!current) continue;
    if (line.rfind(" -4", 0) == 0) {
      std::istringstream s(line.substr(3));
      s >> current->name;
    } else if (line.rfind(" -1", 0) == 0 && line.size() >= 13) {
      const long id = std::strtol(line.substr(3, 10).c_str(), nullptr, 10);
      if (id < 1 || static_cast<std::size_t>(id) > nodes) continue;
      std::vector<double>& v = current->values[id - 1];
      for (std::size_t pos = 13; pos + 12 <= line.size(); pos += 12) v.push_back(std::strtod(line.substr(pos, 12).c_str(), nullptr));
    } else if (line.rfind(" -3", 0) == 0) {
      current = nullptr;
    }
  }
  return blocks;
}

// The numbers on the lines after `title` in a .dat file that start with an integer, until a
// line that does not.
std::vector<std::vector<double>> dat_table(const std::string& dat, const std::string& title, std::size_t from = 0) {
  std::vector<std::vector<double>> rows;
  const std::size_t at = dat.find(title, from);
  if (at == std::string::npos) return rows;
  std::istringstream in(dat.substr(at + title.size()));
  std::string line;
  bool started = false;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::vector<double> row;
    double v;
    while (s >> v) row.push_back(v);
    const bool numeric = !row.empty() && s.eof();
    if (numeric) {
      rows.push_back(row);
      started = true;
    } else if (started && !line.empty() && line.find_first_not_of(' ') != std::string::npos) {
      break;
    }
  }
  return rows;
}

}  // namespace

std::string ccx_command() {
  const char* env = std::getenv("STEWIE_CCX");
  return env && *env ? env : "ccx";
}

double von_mises(const Eigen::Matrix<double, 6, 1>& s) {
  const double a = s[0] - s[1], b = s[1] - s[2], c = s[2] - s[0];
  return std::sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

std::vector<Eigen::Vector3d> body_field_nodal_loads(const geometry::TetMesh& mesh, double rho,
                                                    const Eigen::Vector3d& f0, const Eigen::Matrix3d& A,
                                                    const Eigen::Vector3d& x0) {
  std::vector<Eigen::Vector3d> F(mesh.nodes_S_m.size(), Eigen::Vector3d::Zero());
  // Keast's five-point rule, exact for cubics on a tetrahedron (N_i quadratic times f linear).
  struct Point {
    double L[4];
    double w;
  };
  static const Point kRule[5] = {{{0.25, 0.25, 0.25, 0.25}, -0.8},
                                 {{0.5, 1. / 6, 1. / 6, 1. / 6}, 0.45},
                                 {{1. / 6, 0.5, 1. / 6, 1. / 6}, 0.45},
                                 {{1. / 6, 1. / 6, 0.5, 1. / 6}, 0.45},
                                 {{1. / 6, 1. / 6, 1. / 6, 0.5}, 0.45}};
  static const std::array<C3D10Shape, 5> kShapes = [] {
    std::array<C3D10Shape, 5> shapes;
    for (int k = 0; k < 5; ++k) shapes[k] = c3d10_shape({kRule[k].L[0], kRule[k].L[1], kRule[k].L[2], kRule[k].L[3]});
    return shapes;
  }();
  for (const auto& t : mesh.tets) {
    for (int k = 0; k < 5; ++k) {
      const Point& q = kRule[k];
      const C3D10Shape& shape = kShapes[k];
      const auto& N = shape.N;
      const auto& dN = shape.dN_dxi;
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 10; ++i) {
        x += N[i] * mesh.nodes_S_m[t[i]];
        J += mesh.nodes_S_m[t[i]] * dN.row(i);
      }
      const double dV = q.w * J.determinant() / 6.0;
      const Eigen::Vector3d f = rho * (f0 + A * (x - x0)) * dV;
      for (int i = 0; i < 10; ++i) F[t[i]] += N[i] * f;
    }
  }
  return F;
}

StaticSolution solve_static(const Problem& p) {
  check_problem(p);
  const auto t0 = std::chrono::steady_clock::now();
  RunFolder dir;
  {
    std::ofstream o(dir.path() / "job.inp");
    write_mesh(o, p);
    // The equation solver: SPOOLES (direct, the default) or CalculiX's own preconditioned
    // conjugate gradients (SOLVER=ITERATIVE CHOLESKY): a quarter faster and far smaller on
    // large meshes (docs/fe.md, "Speed").
    o << (p.iterative ? "*STEP\n*STATIC, SOLVER=ITERATIVE CHOLESKY\n" : "*STEP\n*STATIC\n");
    if (!p.nodal_force_N.empty()) {
      o << "*CLOAD\n";
      for (std::size_t i = 0; i < p.nodal_force_N.size(); ++i) {
        for (int d = 0; d < 3; ++d) {
          if (p.nodal_force_N[i][d] != 0.0) o << fmt::format("{}, {}, {:.12e}\n", i + 1, d + 1, p.nodal_force_N[i][d]);
        }
      }
    }
    o << "*NODE FILE\nU\n*EL FILE\nS\n";
    if (!p.supports.empty()) o << "*NODE PRINT, NSET=NFIX, TOTALS=ONLY\nRF\n";
    o << "*END STEP\n";
    if (!o) throw SolverError("cannot write the CalculiX input deck");
  }
  run_ccx(dir.path());
  const std::size_t n = p.mesh->nodes_S_m.size();
  StaticSolution out;
  out.u_m.assign(n, Eigen::Vector3d::Constant(std::nan("")));
  out.stress_Pa.assign(n, Eigen::Matrix<double, 6, 1>::Constant(std::nan("")));
  for (const FrdBlock& b : read_frd(dir.path() / "job.frd", n)) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto& v = b.values[i];
      if (b.name == "DISP" && v.size() >= 3) out.u_m[i] = Eigen::Vector3d(v[0], v[1], v[2]);
      if (b.name == "STRESS" && v.size() >= 6) out.stress_Pa[i] << v[0], v[1], v[2], v[3], v[4], v[5];
    }
  }
  out.von_mises_Pa.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!out.u_m[i].allFinite() || !out.stress_Pa[i].allFinite()) {
      throw SolverError(fmt::format("CalculiX's results lack node {} (its .frd holds no displacement or stress there)", i + 1));
    }
    out.von_mises_Pa[i] = von_mises(out.stress_Pa[i]);
  }
  if (!p.supports.empty()) {
    const std::string dat = read_text(dir.path() / "job.dat");
    const auto rows = dat_table(dat, "total force (fx,fy,fz) for set NFIX");
    if (rows.empty() || rows[0].size() < 3) {
      throw SolverError("CalculiX's .dat holds no reaction total of the supports (the balance check needs it)");
    }
    out.support_reaction_N = Eigen::Vector3d(rows[0][0], rows[0][1], rows[0][2]);
  }
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

ModalSolution solve_modal(const Problem& p, int modes) {
  check_problem(p);
  if (modes < 1) throw SolverError("at least one mode must be asked for");
  const auto t0 = std::chrono::steady_clock::now();
  RunFolder dir;
  {
    std::ofstream o(dir.path() / "job.inp");
    write_mesh(o, p);
    o << fmt::format("*STEP\n*FREQUENCY\n{}\n*NODE FILE\nU\n*END STEP\n", modes);
    if (!o) throw SolverError("cannot write the CalculiX input deck");
  }
  run_ccx(dir.path());
  const std::size_t n = p.mesh->nodes_S_m.size();
  const std::string dat = read_text(dir.path() / "job.dat");
  ModalSolution out;
  for (const auto& row : dat_table(dat, "E I G E N V A L U E   O U T P U T")) {
    if (row.size() >= 4) out.frequency_hz.push_back(row[3]);
  }
  if (out.frequency_hz.empty()) throw SolverError("CalculiX found no eigenvalues (its .dat holds no eigenvalue table)");
  auto six = [](const std::vector<double>& row) {
    std::array<double, 6> a{};
    for (int k = 0; k < 6 && k + 1 < static_cast<int>(row.size()); ++k) a[k] = row[k + 1];
    return a;
  };
  for (const auto& row : dat_table(dat, "P A R T I C I P A T I O N   F A C T O R S")) out.participation.push_back(six(row));
  for (const auto& row : dat_table(dat, "E F F E C T I V E   M O D A L   M A S S")) out.effective_mass.push_back(six(row));
  // The model's own total (its unconstrained nodes' mass and inertia about the origin), not the
  // TOTAL row under the modal masses, which only sums the modes computed.
  const auto total = dat_table(dat, "T O T A L   E F F E C T I V E   M A S S");
  if (!total.empty() && total[0].size() >= 6) std::copy_n(total[0].begin(), 6, out.total_mass.begin());
  out.participation.resize(out.frequency_hz.size());
  out.effective_mass.resize(out.frequency_hz.size());
  for (const FrdBlock& b : read_frd(dir.path() / "job.frd", n)) {
    if (b.name != "DISP") continue;
    std::vector<Eigen::Vector3d> shape(n, Eigen::Vector3d::Zero());
    for (std::size_t i = 0; i < n; ++i) {
      if (b.values[i].size() >= 3) shape[i] = Eigen::Vector3d(b.values[i][0], b.values[i][1], b.values[i][2]);
    }
    out.shapes.push_back(std::move(shape));
  }
  out.shapes.resize(out.frequency_hz.size());
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace stewie::loads::fe
