// The FE cases of the reference robot's parts (docs/fe.md): the loads the mechanism puts on a
// part balance, the distributing couplings carry exactly their force and moment, the paper's
// set-up carries its 70 N into the seats, and a crank's solid agrees with its beam away from
// the holes (Saint-Venant). Meshes: C3D10, sizes stated in each test.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "geometry/cad_import.h"
#include "geometry/mesh_export.h"
#include "geometry/units.h"
#include "loads/fe/calculix.h"
#include "loads/fe/fe_modal.h"
#include "loads/fe/fe_static.h"
#include "loads/fe/part_model.h"
#include "loads/statics/quasi_static.h"
#include "studies/input/study_file.h"
#include "tests/test_support.h"

namespace stewie {
namespace {

using testing::reference_plant;
using testing::reference_robot;

loads::QuasiStaticCase boost_case() {
  loads::QuasiStaticCase c;
  c.name = "boost";
  c.gravity_B_mps2 = Eigen::Vector3d(0, 0, -units::gee_to_mps2(12));
  c.payload = dynamics::Payload::point(0.6);
  return c;
}

loads::fe::MechanismLoad mechanism_load(const loads::QuasiStaticCase& c) {
  const loads::QuasiStaticOutcome qs = loads::evaluate(reference_plant(), c);
  EXPECT_TRUE(qs.ok()) << qs.error;
  loads::fe::MechanismLoad l;
  l.joints = qs.joints;
  l.poses = reference_plant().kinematics().body_poses(qs.config);
  l.gravity_B_mps2 = c.gravity_B_mps2;
  l.payload = c.payload;
  l.plate_force_B_N = c.plate_force_B_N;
  return l;
}

// A study file written to a private folder and read back (the reader under test sees a real file).
studies::Study study_from(const std::string& name, const std::string& yaml) {
  const auto dir = std::filesystem::temp_directory_path() / ("stewie-" + name);
  std::filesystem::create_directories(dir);
  const auto path = dir / "study.yaml";
  std::ofstream(path) << yaml;
  studies::Study study = studies::load_study(path.string());
  std::filesystem::remove_all(dir);
  return study;
}

loads::fe::PartRef part(const std::string& spec) {
  std::string why;
  const auto ref = loads::fe::find_part(reference_robot(), spec, &why);
  EXPECT_TRUE(ref) << why;
  return *ref;
}

TEST(FePart, PartNamesResolveOrSayWhatToWrite) {
  EXPECT_EQ(part("plate").label, "plate.top_plate");
  EXPECT_EQ(part("top_plate").label, "plate.top_plate");
  EXPECT_EQ(part("leg2.rod").label, "leg2.rod.link2");  // the rod's heaviest part, not its ball
  EXPECT_EQ(part("leg3.rod.ball_joint").label, "leg3.rod.ball_joint");
  EXPECT_EQ(part("leg1.link1").label, "leg1.crank.link1");
  std::string why;
  EXPECT_FALSE(loads::fe::find_part(reference_robot(), "link1", &why));
  EXPECT_NE(why.find("name the leg"), std::string::npos) << why;
  EXPECT_FALSE(loads::fe::find_part(reference_robot(), "leg4.crank", &why));
  EXPECT_FALSE(loads::fe::find_part(reference_robot(), "plate.lid", &why));
  EXPECT_NE(why.find("top_plate"), std::string::npos) << why;
}

// The coupling's forces sum to F and their moment about r0 is M, to round-off, for a seat of
// random nodes and weights.
TEST(FePart, DistributingCouplingCarriesItsForceAndMomentExactly) {
  geometry::TetMesh mesh;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  loads::fe::Seat seat;
  for (int i = 0; i < 40; ++i) {
    mesh.nodes_S_m.push_back({u(rng), u(rng), u(rng)});
    seat.nodes.push_back(i);
    seat.weights.push_back(1e-6 * (1.0 + std::abs(u(rng)) * 100));
  }
  const Eigen::Vector3d r0(0.003, -0.02, 0.005), F(3.0, -40.0, 12.0), M(0.2, 0.05, -0.7);
  std::vector<Eigen::Vector3d> nodal(mesh.nodes_S_m.size(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d lost = loads::fe::add_distributing_coupling(mesh, seat, r0, F, M, &nodal);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < nodal.size(); ++i) sum += nodal[i], moment += (mesh.nodes_S_m[i] - r0).cross(nodal[i]);
  EXPECT_LT((sum - F).norm(), 1e-12 * F.norm());
  EXPECT_LT((moment - M).norm(), 1e-12 * M.norm());
  EXPECT_EQ(lost.norm(), 0.0);
}

// The plate under the boost (12 g, a 0.6 kg payload): the three ball reactions, the payload
// over the load patch and the plate's own inertia sum to zero, so the 3-2-1 hold carries
// nothing. Tolerances: the loads' sum within 1e-9 of the largest load (the reactions are solved
// to round-off, and the inertia is integrated exactly over the same curved elements whose
// volume sets the density); the hold's reaction within 1e-4 (CalculiX's solve of 30k nodes and
// its printed totals: 5e-6 measured). Leaving out the payload's 7 N, or the plate's own 6 N,
// fails both. Mesh: C3D10 at 3 mm.
TEST(FePart, PlateLoadsFromTheMechanismBalance) {
  loads::FeStaticCase c;
  c.name = "plate-boost";
  c.part = "plate";
  c.mesh.size_m = 3e-3;
  c.loads = boost_case();
  const auto out = loads::FeStaticAnalysis(c).run(loads::RunContext(reference_plant(), nullptr));
  const auto& r = static_cast<const loads::FeStaticOutcome&>(*out);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_LT(r.load_resultant_N.norm(), 1e-9 * r.largest_load_N);
  EXPECT_LT(r.support_reaction_N.norm(), 1e-4 * r.largest_load_N);
  EXPECT_NEAR(r.material.mass_kg, 0.053, 1e-12);  // the declared 53 g, smeared
  // 12 g on (plate + payload) is what the three balls carry up.
  double up = 0;
  for (const auto& s : r.seat_loads)
    if (s.seat.find(".ball") != std::string::npos) up += s.force_S_N.z();
  EXPECT_NEAR(up, (0.6 + 0.053) * units::gee_to_mps2(12), 1e-9 * up);
  EXPECT_GT(r.max_von_mises_Pa, 0.0);
  EXPECT_TRUE(std::isfinite(r.margin_yield));
}

// The paper's set-up: the ball seats held, 70 N down over the load patch. The supports carry
// the 70 N (CalculiX's reaction total, 1e-6: its printed precision), the plate moves down
// where the load is, and the stress is linear in the load (twice the load, twice the stress,
// 1e-4: the .frd's five digits). Mesh: C3D10 at 3 mm.
TEST(FePart, PaperSetupCarriesItsSeventyNewtonsIntoTheBallSeats) {
  auto run = [](double newtons) {
    loads::FeStaticCase c;
    c.name = "plate-paper";
    c.part = "plate";
    c.mesh.size_m = 3e-3;
    c.supports = loads::FeStaticCase::Supports::kPaper;
    c.loads.plate_force_B_N = Eigen::Vector3d(0, 0, -newtons);
    auto out = loads::FeStaticAnalysis(c).run(loads::RunContext(reference_plant(), nullptr));
    return std::unique_ptr<loads::FeStaticOutcome>(static_cast<loads::FeStaticOutcome*>(out.release()));
  };
  const auto a = run(70.0), b = run(140.0);
  ASSERT_TRUE(a->ok()) << a->error;
  ASSERT_TRUE(b->ok()) << b->error;
  EXPECT_EQ(a->fixed_seats.size(), 3u);
  EXPECT_NEAR(a->support_reaction_N.z(), 70.0, 70.0 * 1e-6);
  EXPECT_NEAR(b->max_von_mises_Pa / a->max_von_mises_Pa, 2.0, 2e-4);
  // The plate's centre region goes down (a sign flip of the load or of the supports fails it).
  double dz = 0;
  int n = 0;
  for (std::size_t i = 0; i < a->node_p_S_m.size(); ++i) {
    if (a->node_p_S_m[i].head<2>().norm() < 0.010) dz += a->node_displacement_m[i].z(), ++n;
  }
  ASSERT_GT(n, 0);
  EXPECT_LT(dz / n, 0.0);
}

// Beams against solids (Saint-Venant): the crank of leg 1 under the boost. At its mid-span
// section (x = 7.5 mm, 6 mm from each pin hole's edge) sigma_xx of the solid, fitted as
// a + b y + c z over the nodes within 0.25 mm of the section, gives the beam's axial force and
// bending moments; its peak over the 10 x 6 mm section agrees with link_loads' within 5 %
// (the tolerance: the section is about one depth from the holes, so some of their
// disturbance remains). At the holes the solid's peak is higher and governs. Mesh: C3D10 at
// 0.8 mm.
TEST(FePart, CrankSolidAgreesWithItsBeamAwayFromTheHoles) {
  const loads::QuasiStaticCase qc = boost_case();
  const loads::QuasiStaticOutcome qs = loads::evaluate(reference_plant(), qc);
  ASSERT_TRUE(qs.ok());
  const loads::fe::PartRef ref = part("leg1.crank");
  loads::fe::MeshSpec spec;
  spec.size_m = 0.8e-3;
  const loads::fe::PartModel m = loads::fe::build_part_model(reference_robot(), ref, spec, 1.0, false);
  std::vector<loads::fe::SeatLoad> seats;
  loads::fe::Problem p;
  p.mesh = &m.mesh;
  p.material = {m.material.E_Pa, m.material.nu, m.material.rho_kgpm3};
  p.nodal_force_N = loads::fe::mechanism_nodal_loads(reference_robot(), m, mechanism_load(qc), &seats);
  p.supports = loads::fe::three_two_one(m.mesh);
  const loads::fe::StaticSolution s = loads::fe::solve_static(p);

  const double x_section = 7.5e-3, half = 0.25e-3;
  Eigen::MatrixXd A(0, 4);
  Eigen::VectorXd y(0);
  for (std::size_t i = 0; i < m.mesh.nodes_S_m.size(); ++i) {
    const Eigen::Vector3d& x = m.mesh.nodes_S_m[i];
    if (std::abs(x.x() - x_section) > half) continue;
    A.conservativeResize(A.rows() + 1, 4);
    y.conservativeResize(y.size() + 1);
    A.row(A.rows() - 1) << 1.0, x.y(), x.z(), x.x() - x_section;
    y(y.size() - 1) = s.stress_Pa[i][0];
  }
  ASSERT_GT(A.rows(), 20);
  const Eigen::Vector4d fit = A.colPivHouseholderQr().solve(y);
  const double cy = 5e-3, cz = 3e-3;  // the 10 x 6 mm bar's half depths
  const double fe_peak = std::abs(fit[0]) + std::abs(fit[1]) * cy + std::abs(fit[2]) * cz;
  // The beam at the same section: interpolate link_loads' sections of leg1.crank.
  const loads::LinkResult* crank = nullptr;
  for (const auto& l : qs.links)
    if (l.name == "leg1.crank") crank = &l;
  ASSERT_NE(crank, nullptr);
  const loads::LinkSection* at = &crank->sections.front();
  for (const auto& sec : crank->sections)
    if (std::abs(sec.s_m - x_section) < std::abs(at->s_m - x_section)) at = &sec;
  ASSERT_NEAR(at->s_m, x_section, 1e-9) << "no beam section at mid-span";
  const double area = 10e-3 * 6e-3, Iy = 10e-3 * std::pow(6e-3, 3) / 12, Iz = 6e-3 * std::pow(10e-3, 3) / 12;
  const double beam_peak = std::abs(at->axial_N) / area + std::abs(at->bending_Nm[0]) * cz / Iy + std::abs(at->bending_Nm[1]) * cy / Iz;
  std::printf("crank mid-span: solid %.4g MPa, beam %.4g MPa; fit a %.4g b %.4g c %.4g; solid peak %.4g MPa\n", fe_peak * 1e-6,
              beam_peak * 1e-6, fit[0], fit[1], fit[2], *std::max_element(s.von_mises_Pa.begin(), s.von_mises_Pa.end()) * 1e-6);
  EXPECT_NEAR(fe_peak / beam_peak, 1.0, 0.05);
  // The sign of the bending: the fitted gradients have the beam's signs (b = -Mz / Iz, c = My / Iy).
  EXPECT_GT(fit[1] * (-at->bending_Nm[1]), 0.0);
  EXPECT_GT(*std::max_element(s.von_mises_Pa.begin(), s.von_mises_Pa.end()), beam_peak);
}

// The free plate's modes: six rigid motions near 0 Hz, then the elastic ones; CalculiX's total
// effective mass in x, y and z is the plate's mass (1e-3: its printed digits). C3D10 at 3 mm.
TEST(FePart, FreePlateHasSixRigidModesAndItsOwnMass) {
  loads::FeModalCase c;
  c.name = "plate-free";
  c.part = "plate";
  c.mesh.size_m = 3e-3;
  c.supports = loads::FeModalCase::Supports::kFree;
  c.modes = 3;
  const auto out = loads::FeModalAnalysis(c).run(loads::RunContext(reference_plant(), nullptr));
  const auto& r = static_cast<const loads::FeModalOutcome&>(*out);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.rigid_modes, 6);
  ASSERT_EQ(r.modes.size(), 3u);
  EXPECT_GT(r.modes.front().frequency_Hz, 100.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.total_mass[k], r.material.mass_kg, 1e-3 * r.material.mass_kg);
}

// No CalculiX: an error naming it, never numbers.
TEST(FePart, AMissingSolverIsAnErrorThatNamesIt) {
  ::setenv("STEWIE_CCX", "/nonexistent/ccx", 1);
  loads::FeModalCase c;
  c.name = "no-ccx";
  c.part = "plate";
  c.mesh.size_m = 5e-3;
  const auto out = loads::FeModalAnalysis(c).run(loads::RunContext(reference_plant(), nullptr));
  ::unsetenv("STEWIE_CCX");
  EXPECT_FALSE(out->ok());
  EXPECT_NE(out->error.find("calculix-ccx"), std::string::npos) << out->error;
}


// loads_from an envelope: the case the FE takes is the envelope's worst force on the part's
// joints. The quasi-static solve of that case (Simbody's statics) gives the same force at that
// joint as the envelope's kernel (its own superposition), to 1e-9: two computations agreeing,
// and the plate's seat loads are that solve's. C3D10 at 5 mm.
TEST(FePart, EnvelopeWorstCaseLoadsThePart) {
  const studies::Study study = study_from("fe-envelope-test", "study: fe-envelope\nrobot: stewie\ncases:\n"
                         "  - {name: env, type: envelope, roll_deg: [-8, 8, 2], pitch_deg: [-8, 8, 2], heave_mm: [0, 0, 1],\n"
                         "     load_factor_g: {magnitude: [2, 12, 2], directions: 12}, payload_kg: 0.612}\n"
                         "  - {name: plate-env, type: fe_static, part: plate, loads_from: env, mesh_size_mm: 5}\n");
  ASSERT_EQ(study.cases.size(), 2u);
  const loads::RunContext context(reference_plant(), nullptr);
  const auto env_out = study.cases[0]->run(context);
  const auto fe_out = study.cases[1]->run(context);
  const auto& env = static_cast<const loads::EnvelopeOutcome&>(*env_out);
  const auto& fe = static_cast<const loads::FeStaticOutcome&>(*fe_out);
  ASSERT_TRUE(fe.ok()) << fe.error;
  double worst = 0;
  std::string name;
  for (int leg = 0; leg < 3; ++leg) {
    const auto& j = env.joints[dynamics::joint_id(leg, dynamics::JointType::kBall)];
    if (j.force_N > worst) worst = j.force_N, name = j.name;
  }
  bool found = false;
  for (const auto& s : fe.seat_loads) {
    if (s.seat != name) continue;
    found = true;
    EXPECT_NEAR(s.force_S_N.norm(), worst, 1e-9 * worst) << s.seat;
  }
  EXPECT_TRUE(found) << name;
  EXPECT_NE(fe.loads_note.find(name), std::string::npos) << fe.loads_note;
  EXPECT_LT(fe.load_resultant_N.norm(), 1e-9 * fe.largest_load_N);
}

// loads_from a transient: the plate, a crank and a rod at the instant of their largest joint
// force in a roll step under 6 g (the plate accelerates and turns; the cranks swing; the rods'
// motion follows from their two ends). The reactions are
// Simbody's at that state and the inertia field is the bodies' motion then: independent parts
// of one dynamic balance, so the loads sum to zero: in force to 1e-6 of the largest load, in
// moment to 1e-5 of it over a 50 mm lever (the field is linear and integrated exactly; the
// revolutes' reaction moments carry the solve's precision: 1.3e-6 measured on the rod). A wrong
// sign of the angular acceleration or the Coriolis term, the rod's turning about its elbow left
// out, or the payload's own rotational inertia left out is 1e-3 or more, and fails it. C3D10 at 5 mm (plate), 2.5 mm (crank, rod).
TEST(FePart, TransientInstantLoadsBalance) {
  const studies::Study study = study_from("fe-transient-test", "study: fe-transient\nrobot: stewie\ncases:\n"
                         "  - name: roll-step\n    type: transient\n    duration_s: 0.4\n    load_factor_g: [1, 0, -6]\n"
                         "    payload: {mass_kg: 0.3, com_mm: [0, 0, 20], inertia_kgm2: [4e-4, 4e-4, 3e-4, 0, 0, 0]}\n"
                         "    servo_step: {at_s: 0.05, pose: {roll_deg: 6}}\n"
                         "  - {name: plate-tr, type: fe_static, part: plate, loads_from: roll-step, mesh_size_mm: 5}\n"
                         "  - {name: crank-tr, type: fe_static, part: leg2.crank, loads_from: roll-step, mesh_size_mm: 2.5}\n"
                         "  - {name: rod-tr, type: fe_static, part: leg2.rod, loads_from: roll-step, mesh_size_mm: 2.5}\n");
  const loads::RunContext context(reference_plant(), nullptr);
  for (int k : {1, 2, 3}) {
    const auto out = study.cases[k]->run(context);
    const auto& fe = static_cast<const loads::FeStaticOutcome&>(*out);
    ASSERT_TRUE(fe.ok()) << fe.error;
    std::printf("%s: %s; resultant %.3g N, %.3g N m; largest %.4g N\n", fe.name.c_str(), fe.loads_note.c_str(),
                fe.load_resultant_N.norm(), fe.load_moment_resultant_Nm.norm(), fe.largest_load_N);
    EXPECT_LT(fe.load_resultant_N.norm(), 1e-6 * fe.largest_load_N) << fe.name;
    EXPECT_LT(fe.load_moment_resultant_Nm.norm(), 1e-5 * fe.largest_load_N * 0.05) << fe.name;  // 50 mm lever
  }
}

// A part from a mesh file (no B-rep): its closed triangles bound the volume as they are.
// A 20 x 10 x 6 mm box written as STL and read back meshes to the box's volume (the faces are
// flat, so to round-off: 1e-9) and its surface is the file's. C3D10, the file's triangles.
TEST(FePart, AClosedMeshFileMeshesToItsVolume) {
  const geometry::Box box{{0.02, 0.01, 0.006}};
  geometry::MeshShape shape;
  shape.mesh = std::make_shared<const geometry::TriangleMesh>(geometry::tessellate(box));
  shape.unit_properties = geometry::polyhedron_unit_properties(*shape.mesh);
  shape.source = "box.stl";
  const geometry::TetMesh m = geometry::mesh_solid(shape, {3e-3, {}});
  EXPECT_EQ(m.source, "closed triangle mesh");
  EXPECT_NEAR(m.volume_m3, 0.02 * 0.01 * 0.006, 1e-9 * 0.02 * 0.01 * 0.006);
  EXPECT_GT(m.quality_min, 0.05);
  // Its boundary is wound outward: the divergence theorem over it gives +volume.
  double v = 0;
  for (const auto& t : m.boundary) {
    v += m.nodes_S_m[t[0]].dot(m.nodes_S_m[t[1]].cross(m.nodes_S_m[t[2]])) / 6.0;
  }
  EXPECT_NEAR(v, m.volume_m3, 1e-9 * m.volume_m3);
}

// CalculiX's iterative solver gives the direct solver's answer: the paper's plate at 5 mm, its
// largest deformation within 1e-4 (the conjugate gradients' tolerance and the .frd's five
// digits) and its peak stress within 1e-3 (a derivative, at a held seat's edge, where the
// solve's residual shows most: 2e-4 measured).
TEST(FePart, IterativeSolverAgreesWithTheDirectOne) {
  auto run = [](bool iterative) {
    loads::FeStaticCase c;
    c.name = "plate-paper";
    c.part = "plate";
    c.mesh.size_m = 5e-3;
    c.supports = loads::FeStaticCase::Supports::kPaper;
    c.loads.plate_force_B_N = Eigen::Vector3d(0, 0, -70.0);
    c.iterative_solver = iterative;
    auto out = loads::FeStaticAnalysis(c).run(loads::RunContext(reference_plant(), nullptr));
    return std::unique_ptr<loads::FeStaticOutcome>(static_cast<loads::FeStaticOutcome*>(out.release()));
  };
  const auto direct = run(false), iterative = run(true);
  ASSERT_TRUE(direct->ok() && iterative->ok()) << direct->error << iterative->error;
  EXPECT_NEAR(iterative->max_displacement_m / direct->max_displacement_m, 1.0, 1e-4);
  EXPECT_NEAR(iterative->max_von_mises_Pa / direct->max_von_mises_Pa, 1.0, 1e-3);
}

}  // namespace
}  // namespace stewie

namespace stewie {
namespace {

// The mesher on STEP files another tool wrote (Debian's occt-misc: linkrods.step from Matra
// Datavision's Euclid, screw.step): each product's B-rep meshes into C3D10 whose curved
// (isoparametric) volume is OpenCASCADE's exact B-rep volume to 1e-3 (the midside nodes sit on
// the true surface; the corners' facets lose about (h / R)^2 / 12 of a curved face's volume
// and the midsides give most of it back).
TEST(FePart, StepFilesAnotherToolWroteMeshToTheirExactVolume) {
  for (const char* name : {"linkrods.step", "screw.step"}) {
    SCOPED_TRACE(name);
    const std::string path = std::string("/usr/share/opencascade/data/step/") + name;
    const geometry::CadFile file = geometry::read_step(path, {1e-4, 0.3});
    ASSERT_EQ(file.parts.size(), 1u);
    const double exact = file.parts[0].exact_unit_properties->mass_kg;  // at unit density: m^3
    geometry::MeshShape shape;
    shape.mesh = std::make_shared<const geometry::TriangleMesh>(file.parts[0].mesh);
    shape.source = path;
    shape.step_path = path;
    shape.step_product = file.parts[0].name;
    const geometry::Box3 box = geometry::bounding_box(file.parts[0].mesh);
    const double size = (box.max - box.min).maxCoeff();
    const geometry::TetMesh m = geometry::mesh_solid(shape, {size / 15, {}});
    EXPECT_EQ(m.source, "STEP product's B-rep");
    double curved = 0;
    for (const auto& f : loads::fe::body_field_nodal_loads(m, 1.0, Eigen::Vector3d::UnitX(), Eigen::Matrix3d::Zero(),
                                                           Eigen::Vector3d::Zero())) {
      curved += f.x();
    }
    std::printf("%s: %zu C3D10, volume %.6g m^3 against the B-rep's %.6g (straight-sided %.6g)\n", name, m.tets.size(), curved,
                exact, m.volume_m3);
    EXPECT_NEAR(curved / exact, 1.0, 1e-3);
  }
}

}  // namespace
}  // namespace stewie
