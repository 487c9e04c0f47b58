// Tests of the run output (dem/io/src/output.cpp): bit-identical restart from a checkpoint (in
// process and through the `demla` binary in fresh processes), snapshots holding only the
// requested fields, series rows, scene attributes, XDMF well-formedness and consistency with
// the HDF5 file, atomic files, and the command line refusing bad scenes without writing.
#include <gtest/gtest.h>

#include "demla_test/cli.hpp"
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "demla_test/scratch.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"
#include "demla/experiments/expansion.hpp"
#include "demla_test/tolerance.hpp"
#include "h5.hpp"

namespace fs = std::filesystem;
using namespace demla::dem;
namespace h5 = demla::dem::h5;

namespace {

fs::path scratch_dir(const std::string& name) { return demla::test::scratch_dir("output", name); }

// A gravity bed in a box: friction, damping, walls; frequent rebuilds and re-sorts.
const char* kBed = R"(name = "restart bed"
[material]
stiffness_kN_per_m = 5.0e4
tan_phi_mu = 0.3
[gravity]
acceleration_m_per_s2 = [0.0, -9.81]
[damping]
alpha = 0.05
[particles.generate]
box_m = [0.0, 0.0, 0.06, 0.08]
r_min_mm = 1.5
r_max_mm = 3.0
count = 120
seed = 3
[neighbour]
resort_every_rebuilds = 2
[output]
snapshot_fields = ["x_m", "y_m", "radius_m", "vx_m_per_s", "vy_m_per_s", "id", "contact_ij", "contact_fn_N"]
snapshot_every_steps = 500
series_every_steps = 100
checkpoint_every_steps = 1000
[stop]
end_step = 3000
[[walls]]
name = "bottom"
p0_m = [0.0, 0.0]
p1_m = [0.06, 0.0]
[[walls]]
name = "left"
p0_m = [0.0, 0.1]
p1_m = [0.0, 0.0]
[[walls]]
name = "right"
p0_m = [0.06, 0.0]
p1_m = [0.06, 0.1]
)";

// Every component switched on: bonds (DF), free rotation, a servo wall, gravity, damping.
const char* kBondedServo = R"(name = "restart bonded servo"
[material]
stiffness_kN_per_m = 5.0e4
tan_phi_mu = 0.25
[bonds]
model = "DF"
cohesion_kN = 20.0
bond_initial_contacts = true
[gravity]
acceleration_m_per_s2 = [0.0, -9.81]
[damping]
alpha = 0.05
[rotation]
free = true
[particles.generate]
box_m = [0.0, 0.0, 0.05, 0.05]
r_min_mm = 1.5
r_max_mm = 3.0
porosity = 0.16   # jammed once grown (staged expansion): the initial contacts bond
seed = 11
method = "expansion"
expansion_factor = 0.8
[neighbour]
resort_every_rebuilds = 1
[output]
snapshot_fields = ["x_m", "y_m", "radius_m", "omega_rad_per_s", "bonds_broken", "contact_ij", "contact_fn_N", "contact_fs_N", "contact_bond"]
snapshot_every_steps = 400
series_every_steps = 50
checkpoint_every_steps = 400
[stop]
end_step = 2000
[[walls]]
name = "bottom"
p0_m = [0.0, 0.0]
p1_m = [0.05, 0.0]
[[walls]]
name = "left"
p0_m = [0.0, 0.06]
p1_m = [0.0, 0.0]
[[walls]]
name = "right"
p0_m = [0.05, 0.0]
p1_m = [0.05, 0.06]
[[walls]]
name = "top"
p0_m = [0.05, 0.05]
p1_m = [0.0, 0.05]
motion = "servo"
[walls.servo]
target_stress_kPa = 2000.0   # above the grown packing's stress: the wall moves in
max_speed_m_per_s = 0.5
)";

template <class T>
::testing::AssertionResult same_bits(const char* name, const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) {
    return ::testing::AssertionFailure() << name << ": sizes " << a.size() << " vs " << b.size();
  }
  if (!a.empty() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) != 0) {
    std::size_t k = 0;
    while (k < a.size() && std::memcmp(&a[k], &b[k], sizeof(T)) == 0) ++k;
    return ::testing::AssertionFailure() << name << ": first difference at index " << k << " of " << a.size();
  }
  return ::testing::AssertionSuccess();
}

bool same_double(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_vec2(Vec2 a, Vec2 b) { return same_double(a.x, b.x) && same_double(a.y, b.y); }

// Every field of two States, bit for bit (listed here independently of output.cpp).
void expect_identical(const State& a, const State& b) {
#define DEMLA_SAME(field) EXPECT_TRUE(same_bits(#field, a.field, b.field))
  DEMLA_SAME(particles.x_m);
  DEMLA_SAME(particles.y_m);
  DEMLA_SAME(particles.vx_m_per_s);
  DEMLA_SAME(particles.vy_m_per_s);
  DEMLA_SAME(particles.fx_N);
  DEMLA_SAME(particles.fy_N);
  DEMLA_SAME(particles.radius_m);
  DEMLA_SAME(particles.inv_mass_per_kg);
  DEMLA_SAME(particles.omega_rad_per_s);
  DEMLA_SAME(particles.torque_N_m);
  DEMLA_SAME(particles.theta_rad);
  DEMLA_SAME(particles.id);
  DEMLA_SAME(particles.bonds_broken);
  DEMLA_SAME(contacts.i);
  DEMLA_SAME(contacts.j);
  DEMLA_SAME(contacts.fs_N);
  DEMLA_SAME(contacts.bond);
  DEMLA_SAME(contacts.c_mu_N_per_m);
  DEMLA_SAME(contacts.fn_N);
  DEMLA_SAME(contacts.fx_N);
  DEMLA_SAME(contacts.fy_N);
  DEMLA_SAME(contacts.row_start);
  DEMLA_SAME(wall_contacts.particle);
  DEMLA_SAME(wall_contacts.wall);
  DEMLA_SAME(neighbour.x_ref_m);
  DEMLA_SAME(neighbour.y_ref_m);
#undef DEMLA_SAME
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t w = 0; w < a.walls.size(); ++w) {
    const WallState& p = a.walls[w];
    const WallState& q = b.walls[w];
    EXPECT_TRUE(same_vec2(p.p0_m, q.p0_m)) << "wall " << w;
    EXPECT_TRUE(same_vec2(p.p1_m, q.p1_m)) << "wall " << w;
    EXPECT_TRUE(same_vec2(p.normal, q.normal)) << "wall " << w;
    EXPECT_TRUE(same_double(p.k_normal_N_per_m, q.k_normal_N_per_m));
    EXPECT_EQ(p.motion, q.motion);
    EXPECT_TRUE(same_vec2(p.velocity_m_per_s, q.velocity_m_per_s)) << "wall " << w;
    EXPECT_TRUE(same_double(p.target_stress_Pa, q.target_stress_Pa));
    EXPECT_TRUE(same_double(p.gain_alpha, q.gain_alpha));
    EXPECT_TRUE(same_double(p.max_speed_m_per_s, q.max_speed_m_per_s));
    EXPECT_TRUE(same_vec2(p.ref_p0_m, q.ref_p0_m));
    EXPECT_TRUE(same_vec2(p.force_N, q.force_N)) << "wall " << w;
    EXPECT_TRUE(same_double(p.normal_force_N, q.normal_force_N));
    EXPECT_TRUE(same_double(p.stress_Pa, q.stress_Pa)) << "wall " << w;
    EXPECT_EQ(p.n_contacts, q.n_contacts);
    EXPECT_TRUE(same_double(p.spring_energy_J, q.spring_energy_J));
  }
  EXPECT_TRUE(same_double(a.neighbour.skin_m, b.neighbour.skin_m));
  EXPECT_EQ(a.neighbour.rebuilds, b.neighbour.rebuilds);
  EXPECT_EQ(a.neighbour.rebuilds_since_resort, b.neighbour.rebuilds_since_resort);
  EXPECT_EQ(a.neighbour.rebuild_requested, b.neighbour.rebuild_requested);
  EXPECT_EQ(a.counters.bonds_broken_tension, b.counters.bonds_broken_tension);
  EXPECT_EQ(a.counters.bonds_broken_shear, b.counters.bonds_broken_shear);
  EXPECT_EQ(a.counters.particles_removed, b.counters.particles_removed);
  EXPECT_TRUE(same_double(a.counters.work_by_walls_J, b.counters.work_by_walls_J));
  EXPECT_TRUE(same_double(a.time_s, b.time_s));
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_double(a.dt_s, b.dt_s));
  EXPECT_TRUE(same_double(a.dt_critical_s, b.dt_critical_s));
  EXPECT_TRUE(same_double(a.domain.x_min_m, b.domain.x_min_m) && same_double(a.domain.y_min_m, b.domain.y_min_m) &&
              same_double(a.domain.x_max_m, b.domain.x_max_m) && same_double(a.domain.y_max_m, b.domain.y_max_m));
  EXPECT_TRUE(same_double(a.energy_reference_J, b.energy_reference_J));
  EXPECT_TRUE(same_double(a.energy_scale_J, b.energy_scale_J));
}

// N + M steps straight vs N steps, checkpoint file, load into a fresh State, M steps.
State check_restart(const std::string& test, const char* toml, std::uint64_t n, std::uint64_t m) {
  const Scene scene = parse_scene(toml, test + ".toml");
  State straight = make_initial_state(scene);
  RunResult r1 = run(scene, straight, after_steps(straight, n + m));
  EXPECT_FALSE(is_trouble(r1.status)) << r1.message;
  EXPECT_EQ(straight.step, n + m);

  const fs::path file = scratch_dir(test) / "checkpoint.h5";
  {
    State first = make_initial_state(scene);
    RunResult r2 = run(scene, first, after_steps(first, n));
    EXPECT_FALSE(is_trouble(r2.status)) << r2.message;
    write_checkpoint_file(file, scene, first);
  }  // `first` is gone: the continuation sees only the file
  Scene loaded_scene;
  State resumed = load_checkpoint(file, loaded_scene);
  EXPECT_EQ(scene_to_toml(loaded_scene), scene_to_toml(scene));
  EXPECT_EQ(resumed.step, n);
  RunResult r3 = run(loaded_scene, resumed, after_steps(resumed, m));
  EXPECT_FALSE(is_trouble(r3.status)) << r3.message;
  expect_identical(straight, resumed);

  // The scenario must exercise what it claims: rebuilds (and re-sorts) between N and N + M.
  EXPECT_GT(straight.neighbour.rebuilds, 2u);
  EXPECT_GT(straight.contacts.size(), 0u);
  return straight;
}

// Tiny XML well-formedness check: balanced tags, quoted attributes, a single root, only
// declaration / DOCTYPE / comments outside it. Returns the element names in document order.
::testing::AssertionResult well_formed_xml(const std::string& text, std::vector<std::string>* elements) {
  std::vector<std::string> stack;
  std::size_t pos = 0;
  int roots = 0;
  while (pos < text.size()) {
    const std::size_t lt = text.find('<', pos);
    if (lt == std::string::npos) break;
    const std::string between = text.substr(pos, lt - pos);
    if (stack.empty() && between.find_first_not_of(" \t\r\n") != std::string::npos) {
      return ::testing::AssertionFailure() << "text outside the root: " << between;
    }
    if (between.find('&') != std::string::npos &&
        !std::regex_search(between, std::regex("&(amp|lt|gt|quot|apos);"))) {
      return ::testing::AssertionFailure() << "bare '&' in text";
    }
    if (text.compare(lt, 4, "<!--") == 0) {
      const std::size_t end = text.find("-->", lt);
      if (end == std::string::npos) return ::testing::AssertionFailure() << "unterminated comment";
      if (text.substr(lt + 4, end - lt - 4).find("--") != std::string::npos) {
        return ::testing::AssertionFailure() << "'--' inside a comment (XML forbids it; ParaView's reader refuses the file)";
      }
      pos = end + 3;
      continue;
    }
    const std::size_t gt = text.find('>', lt);
    if (gt == std::string::npos) return ::testing::AssertionFailure() << "unterminated tag at " << lt;
    const std::string tag = text.substr(lt + 1, gt - lt - 1);
    pos = gt + 1;
    if (tag.rfind("?xml", 0) == 0 || tag.rfind("!DOCTYPE", 0) == 0) {
      if (!stack.empty() || roots > 0) return ::testing::AssertionFailure() << "prolog after the root: " << tag;
      continue;
    }
    if (tag.empty()) return ::testing::AssertionFailure() << "empty tag";
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) {
        return ::testing::AssertionFailure() << "closing </" << name << "> does not match <"
                                             << (stack.empty() ? "" : stack.back()) << ">";
      }
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    const std::string body = self_closing ? tag.substr(0, tag.size() - 1) : tag;
    static const std::regex element(R"(^([A-Za-z_][\w.-]*)((\s+[A-Za-z_][\w.-]*="[^"<&]*")*)\s*$)");
    std::smatch m;
    if (!std::regex_match(body, m, element)) return ::testing::AssertionFailure() << "malformed tag <" << tag << ">";
    if (stack.empty()) ++roots;
    if (roots > 1) return ::testing::AssertionFailure() << "more than one root element";
    if (elements != nullptr) elements->push_back(m[1]);
    if (!self_closing) stack.push_back(m[1]);
  }
  if (!stack.empty()) return ::testing::AssertionFailure() << "unclosed <" << stack.back() << ">";
  if (roots != 1) return ::testing::AssertionFailure() << "no root element";
  return ::testing::AssertionSuccess();
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a scene through RunOutput the way the command line does.
fs::path run_with_output(const fs::path& dir, const Scene& scene, const std::string& name = "run") {
  State state = make_initial_state(scene);
  RunOutput out(dir / (name + ".h5"), scene);
  out.observe(state);
  const RunResult r = run(scene, state, scene.stop, out.observer());
  out.finish(state, r);
  return out.path();
}

// `demla ARGS...` without a shell (arguments verbatim: paths need no quoting).
using Args = std::vector<std::string>;
int run_demla(const Args& args, const fs::path& log, const fs::path& out_file = {}, const fs::path& err_file = {}) {
  return demla::test::run_demla_logged(args, log, out_file, err_file);
}
Args operator+(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

// --- checkpoints -------------------------------------------------------------------------

TEST(Output, CheckpointCoversEveryStateField) {
  // If one of these fails, a field was added to the State: add it to output.cpp's checkpoint
  // (for_each_array / the wall tables / the scalar attributes) and to expect_identical above.
  EXPECT_EQ(sizeof(ParticleStore), 13 * sizeof(std::vector<double>));
  EXPECT_EQ(sizeof(ContactStore), 9 * sizeof(std::vector<double>));
  EXPECT_EQ(sizeof(WallContactStore), 2 * sizeof(std::vector<double>));
  EXPECT_EQ(sizeof(NeighbourState), sizeof(double) + 2 * sizeof(std::vector<double>) + 8 + 8);
  EXPECT_EQ(sizeof(Counters), 4 * 8u);
  EXPECT_EQ(sizeof(WallState), 6 * sizeof(Vec2) + 8 * sizeof(double) + 8 /* motion, padded */ + 8 /* n_contacts, padded */);
  // (of the 8 doubles, loaded_length_m is not saved: every force pass sets it before use)
  EXPECT_EQ(sizeof(State), sizeof(ParticleStore) + sizeof(ContactStore) + sizeof(std::vector<WallState>) +
                               sizeof(WallContactStore) + sizeof(NeighbourState) + sizeof(Counters) +
                               4 * sizeof(double) + 8 + sizeof(Box) + sizeof(double) +
                               sizeof(ThreadSplit) /* scheduling hint, not saved: no effect on results */);
}

TEST(Output, RestartIsBitIdenticalGravityBed) { check_restart("restart_bed", kBed, 2500, 2500); }

TEST(Output, RestartIsBitIdenticalBondsRotationServo) {
  const Scene scene = parse_scene(kBondedServo, "bonded.toml");
  State probe = make_initial_state(scene);
  EXPECT_GT(probe.contacts.size(), 0u);
  std::size_t bonded = 0;
  for (auto b : probe.contacts.bond) bonded += b == static_cast<std::uint8_t>(BondState::intact);
  EXPECT_GT(bonded, 10u) << "the scenario must start with bonds";
  const State end = check_restart("restart_bonded", kBondedServo, 1000, 1000);
  // Rotation, bonds and the servo wall all took part.
  EXPECT_TRUE(std::any_of(end.particles.omega_rad_per_s.begin(), end.particles.omega_rad_per_s.end(),
                          [](double w) { return w != 0.0; }));
  EXPECT_GT(std::count(end.contacts.bond.begin(), end.contacts.bond.end(), static_cast<std::uint8_t>(BondState::intact)), 10);
  EXPECT_NE(end.walls[3].p0_m.y, 0.05) << "the servo wall should have moved";
}

TEST(Output, LoadCheckpointPicksAStepAndRefusesMissingOnes) {
  const fs::path dir = scratch_dir("pick");
  const Scene scene = parse_scene(kBed, "bed.toml");
  const fs::path h5_path = run_with_output(dir, scene);
  EXPECT_EQ(list_checkpoints(h5_path), (std::vector<std::uint64_t>{0, 1000, 2000, 3000}));
  Scene s;
  const State at1000 = load_checkpoint(h5_path, s, 1000);
  EXPECT_EQ(at1000.step, 1000u);
  EXPECT_EQ(load_checkpoint(h5_path, s).step, 3000u);
  try {
    (void)load_checkpoint(h5_path, s, 1234);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint at step 1234"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1000"), std::string::npos) << e.what();
  }
  // A restart under an incompatible scene is refused.
  Scene other = scene;
  other.walls.pop_back();
  EXPECT_THROW(check_restart_compatible(other, at1000), std::invalid_argument);
}

// A run's files after kills and restarts: <stem>.h5 and <stem>.restart-K.h5, each also as
// .tmp, with their checkpoints; an unreadable file, other files and other runs' files are left
// out (run.weathering.h5 is the run "run.weathering"'s, not "run"'s).
TEST(Output, RunFileFamilyListsTheRestartsWithTheirCheckpoints) {
  const fs::path dir = scratch_dir("family");
  const Scene scene = parse_scene(kBed, "bed.toml");
  const fs::path h5_path = run_with_output(dir, scene);  // checkpoints 0 .. 3000
  fs::create_directories(dir / "f");
  fs::copy_file(h5_path, dir / "f" / "run.h5");
  State later = make_state(scene);
  later.step = 4000;
  write_checkpoint_file(dir / "f" / "run.restart-1.h5.tmp", scene, later);
  std::ofstream(dir / "f" / "run.restart-2.h5") << "not an HDF5 file";
  fs::copy_file(h5_path, dir / "f" / "run.weathering.h5");
  fs::copy_file(h5_path, dir / "f" / "other.h5");
  std::ofstream(dir / "f" / "run.restart-1.xmf") << "<Xdmf/>";
  const std::vector<RunFileCheckpoints> fam = run_file_family(dir / "f" / "run.h5");
  ASSERT_EQ(fam.size(), 2u);
  EXPECT_EQ(fam[0].path.filename(), "run.h5");
  EXPECT_EQ(fam[0].steps, (std::vector<std::uint64_t>{0, 1000, 2000, 3000}));
  EXPECT_EQ(fam[1].path.filename(), "run.restart-1.h5.tmp");
  EXPECT_EQ(fam[1].steps, (std::vector<std::uint64_t>{4000}));
  EXPECT_EQ(run_file_family(dir / "f" / "run.weathering.h5").size(), 1u);
  EXPECT_TRUE(run_file_family(dir / "f" / "none.h5").empty());
}

// --- run file contents -------------------------------------------------------------------

TEST(Output, RunFileHoldsSceneSeriesAndOnlyTheRequestedFields) {
  const fs::path dir = scratch_dir("contents");
  Scene scene = parse_scene(kBed, "bed.toml");
  scene.output.snapshot_fields = {"radius_m"};  // positions are always written
  scene.output.checkpoint_every_steps = 0;
  const fs::path h5_path = run_with_output(dir, scene);
  EXPECT_FALSE(fs::exists(dir / "run.h5.tmp"));
  const h5::File f = h5::File::open(h5_path);
  EXPECT_EQ(f.attr_string("format"), "demla-dem-run");
  EXPECT_EQ(f.attr_string("status"), "reached_end_step");

  // Scene: every flattened field as an attribute, and the TOML text reading back the same.
  const h5::Group sg = f.open_group("scene");
  for (const auto& field : flatten_scene(scene)) EXPECT_TRUE(sg.has_attr(field.key)) << field.key;
  EXPECT_EQ(sg.attr_double("material.k_normal_N_per_m"), 5e7);
  EXPECT_EQ(sg.attr_string("walls[1].name"), "left");
  EXPECT_EQ(scene_to_toml(parse_scene(sg.read_string("toml"), "stored")), scene_to_toml(scene));

  // Series: one row every 100 steps from 0 to 3000.
  const auto steps = f.read_vector<std::uint64_t>("series/step");
  ASSERT_EQ(steps.size(), 31u);
  for (std::size_t k = 0; k < steps.size(); ++k) EXPECT_EQ(steps[k], 100 * k);
  EXPECT_EQ(f.read<double>("series/wall_stress_Pa").dims, (h5::Dims{31, 3}));
  const auto ke = f.read_vector<double>("series/kinetic_energy_J");
  EXPECT_EQ(ke.front(), 0.0);  // generated at rest
  EXPECT_GT(*std::max_element(ke.begin(), ke.end()), 0.0);

  // Snapshots: exactly position_m, radius_m and the walls', at 0, 500, ..., 3000.
  const h5::Group snaps = f.open_group("snapshots");
  const auto names = snaps.members();
  ASSERT_EQ(names.size(), 7u);
  EXPECT_EQ(names.front(), "000000000000");
  EXPECT_EQ(names.back(), "000000003000");
  for (const auto& n : names) {
    const h5::Group g = snaps.open_group(n);
    EXPECT_EQ(g.members(), (std::vector<std::string>{"position_m", "radius_m", "wall_motion", "wall_position_m",
                                                     "wall_stress_Pa", "wall_velocity_m_per_s"}))
        << n;  // the walls' are always written (the scene has walls)
    EXPECT_EQ(g.read<double>("position_m").dims, (h5::Dims{120, 2}));
  }
  // The last snapshot's positions are the final state's (checkpoint-free run: compare to
  // an independent run of the same scene).
  State again = make_state(scene);
  (void)run(scene, again, scene.stop);
  const auto pos = snaps.open_group("000000003000").read_vector<double>("position_m");
  for (std::size_t p = 0; p < 120; ++p) {
    ASSERT_EQ(pos[2 * p], again.particles.x_m[p]);
    ASSERT_EQ(pos[2 * p + 1], again.particles.y_m[p]);
  }
  // Interval 0: the start state (a file always holds a good checkpoint) and the final one.
  EXPECT_EQ(list_checkpoints(h5_path), (std::vector<std::uint64_t>{0, 3000}));
}

TEST(Output, ContactSnapshotsHoldTheContactNetwork) {
  const fs::path dir = scratch_dir("contacts");
  const Scene scene = parse_scene(kBondedServo, "bonded.toml");
  const fs::path h5_path = run_with_output(dir, scene);
  const h5::File f = h5::File::open(h5_path);
  const h5::Group g = f.open_group("snapshots/000000002000");
  const std::uint64_t n = g.attr_uint("n_particles");
  const std::uint64_t nc = g.attr_uint("n_contacts");
  ASSERT_GT(nc, 0u);
  const auto ij = g.read<std::uint32_t>("contact_ij");
  EXPECT_EQ(ij.dims, (h5::Dims{nc, 2}));
  for (auto idx : ij.data) EXPECT_LT(idx, n);
  EXPECT_EQ(g.read_vector<double>("contact_fn_N").size(), nc);
  EXPECT_EQ(g.read_vector<double>("contact_fs_N").size(), nc);
  EXPECT_EQ(g.read_vector<std::uint8_t>("contact_bond").size(), nc);
  EXPECT_EQ(g.read_vector<std::uint16_t>("bonds_broken").size(), n);
  EXPECT_EQ(g.read_vector<double>("omega_rad_per_s").size(), n);
  // Each listed contact is touching or bonded.
  const auto pos = g.read_vector<double>("position_m");
  const auto rad = g.read_vector<double>("radius_m");
  const auto bond = g.read_vector<std::uint8_t>("contact_bond");
  for (std::size_t k = 0; k < nc; ++k) {
    const auto a = ij.data[2 * k], b = ij.data[2 * k + 1];
    const double d = std::hypot(pos[2 * b] - pos[2 * a], pos[2 * b + 1] - pos[2 * a + 1]);
    EXPECT_TRUE(d < rad[a] + rad[b] || bond[k] == 1) << "contact " << k;
  }
}

// --- XDMF --------------------------------------------------------------------------------

TEST(Output, XdmfIsWellFormedAndMatchesTheHdf5File) {
  const fs::path dir = scratch_dir("xdmf");
  const Scene scene = parse_scene(kBondedServo, "bonded.toml");
  const fs::path h5_path = run_with_output(dir, scene, "bonded");
  const fs::path xmf = dir / "bonded.xmf";
  ASSERT_TRUE(fs::exists(xmf));
  const std::string text = read_text(xmf);
  std::vector<std::string> elements;
  ASSERT_TRUE(well_formed_xml(text, &elements));
  EXPECT_EQ(elements.front(), "Xdmf");

  // Every DataItem names a dataset of the run file with the declared shape and type.
  const h5::File f = h5::File::open(h5_path);
  static const std::regex item(
      R"re(<DataItem Dimensions="([0-9 ]+)" NumberType="(\w+)" Precision="(\d)" Format="HDF">([^:<]+):([^<]+)</DataItem>)re");
  std::size_t items = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), item); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    ++items;
    EXPECT_EQ(m[4].str(), "bonded.h5");
    const std::string path = m[5].str();
    ASSERT_TRUE(f.contains(path.substr(1))) << path;
    const h5::Dataset d = f.open_dataset(path.substr(1));
    std::string dims;
    for (auto v : d.dims()) {
      if (!dims.empty()) dims.push_back(' ');
      dims.append(std::to_string(v));
    }
    EXPECT_EQ(m[1].str(), dims) << path;
    const h5::Type t = d.type();
    const std::string expect_type = t == h5::Type::f64                            ? "Float"
                                    : (t == h5::Type::u32 || t == h5::Type::u16) ? "UInt"
                                    : t == h5::Type::u8                          ? "UChar"
                                                                                 : "?";
    EXPECT_EQ(m[2].str(), expect_type) << path;
  }
  // One particles grid per snapshot (topology + geometry + attributes) and increasing times.
  const auto snaps = f.open_group("snapshots").members();
  const std::regex time(R"re(<Grid Name="particles_(\d+)" GridType="Uniform">\s*<Time Value="([^"]+)"/>)re");
  std::vector<double> times;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), time); it != std::sregex_iterator(); ++it) {
    times.push_back(std::stod((*it)[2].str()));
  }
  ASSERT_EQ(times.size(), snaps.size());
  for (std::size_t k = 1; k < times.size(); ++k) EXPECT_GT(times[k], times[k - 1]);
  EXPECT_GT(items, 3 * snaps.size());
  EXPECT_NE(text.find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_NE(text.find("TopologyType=\"Polyvertex\""), std::string::npos);
  EXPECT_NE(text.find("TopologyType=\"Polyline\""), std::string::npos);  // the contact network
  EXPECT_NE(text.find("GeometryType=\"XY\""), std::string::npos);

  // The checker itself rejects broken XML (so the test above can fail).
  EXPECT_FALSE(well_formed_xml("<a><b></a></b>", nullptr));
  EXPECT_FALSE(well_formed_xml("<a x=1></a>", nullptr));
  EXPECT_FALSE(well_formed_xml("<a></a><b/>", nullptr));
  EXPECT_FALSE(well_formed_xml("<!-- a --b --><a/>", nullptr));
  EXPECT_TRUE(well_formed_xml("<?xml version=\"1.0\" ?>\n<a x=\"1\"><b/>t</a>\n", nullptr));
}

TEST(Output, XdmfFollowsParticleRemoval) {
  // The cliff's erosion deletes discs mid-run: each snapshot's particle grid must declare its
  // own count, with position and field arrays of that length, and the ids of the survivors.
  const fs::path dir = scratch_dir("xdmf_removal");
  const Scene scene = parse_scene(kBed, "bed.toml");
  State state = make_state(scene);
  RunOutput out(dir / "removal.h5", scene);
  std::vector<std::uint32_t> counts;
  for (int phase = 0; phase < 3; ++phase) {
    for (int k = 0; k < 500; ++k) step(scene, state);
    out.write_snapshot(state);
    counts.push_back(state.particles.size());
    std::vector<std::uint8_t> remove(state.particles.size(), 0);
    for (std::uint32_t p = 0; p < remove.size(); p += 7) remove[p] = 1;  // every 7th disc
    ASSERT_GT(remove_particles(scene, state, remove), 0u);
  }
  out.finish(state, RunResult{});
  const std::string text = read_text(dir / "removal.xmf");
  ASSERT_TRUE(well_formed_xml(text, nullptr));
  static const std::regex grid(R"re(<Grid Name="particles_(\d+)" GridType="Uniform">\s*<Time Value="[^"]+"/>\s*<Topology TopologyType="Polyvertex" NumberOfElements="(\d+)")re");
  std::vector<std::uint32_t> declared;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), grid); it != std::sregex_iterator(); ++it) {
    declared.push_back(static_cast<std::uint32_t>(std::stoul((*it)[2].str())));
  }
  // Snapshots at steps 500 and 1000 with their counts; the one at 1500 was taken before that
  // step's removal, and finish() (same step, changed state) replaced it by the final state.
  ASSERT_EQ(declared.size(), 3u);
  EXPECT_EQ(declared[0], counts[0]);
  EXPECT_EQ(declared[1], counts[1]);
  EXPECT_LT(declared[1], declared[0]);
  EXPECT_LT(declared[2], counts[2]);
  EXPECT_EQ(out.snapshots_written(), 3u);
  // The last listed snapshot is the final state: its ids are the survivors'.
  const h5::File f = h5::File::open(dir / "removal.h5");
  const auto snaps = f.open_group("snapshots").members();
  const std::vector<std::uint32_t> ids = f.read_vector<std::uint32_t>("snapshots/" + snaps.back() + "/id");
  EXPECT_EQ(ids, state.particles.id);
  EXPECT_EQ(declared.back(), state.particles.size());
  // The final checkpoint (same step as the last snapshot before the removal) is the state
  // after it: a restart must not bring the removed discs back.
  Scene loaded;
  const State back = load_checkpoint(dir / "removal.h5", loaded);
  EXPECT_EQ(back.particles.id, state.particles.id);
  EXPECT_EQ(back.counters.particles_removed, state.counters.particles_removed);
}

// The walls block: one 2-node Polyline grid per snapshot, each wall a segment at the
// position the snapshot stored, against the prescribed motion p(t) = p0 + v t.
namespace {

// kBed with a fixed time step and a fourth wall, "top", moving at a constant velocity.
std::string moving_wall_scene() {
  return std::string(kBed) + R"([time_step]
dt_s = 4.0e-6
[[walls]]
name = "top"
p0_m = [0.06, 0.1]
p1_m = [0.0, 0.1]
motion = "velocity"
velocity_m_per_s = [0.2, -1.0]
)";
}

struct XmfWallGrid {
  std::string snapshot;  // 12-digit step
  double time_s = 0.0;
  std::uint64_t cells = 0;
  std::string topology, geometry;         // dataset paths in the .h5
  std::map<std::string, std::string> cell_data;  // name -> dataset path
};

// The walls grids of an .xmf, parsed from its text.
std::vector<XmfWallGrid> xmf_wall_grids(const std::string& text) {
  std::vector<XmfWallGrid> out;
  const std::size_t start = text.find("<Grid Name=\"walls\"");
  if (start == std::string::npos) return out;
  static const std::regex grid(
      R"re(<Grid Name="walls_(\d+)" GridType="Uniform">\s*<Time Value="([^"]+)"/>\s*<Topology TopologyType="Polyline" NumberOfElements="(\d+)" NodesPerElement="2">\s*<DataItem[^>]*>[^:<]+:([^<]+)</DataItem>\s*</Topology>\s*<Geometry GeometryType="XY">\s*<DataItem[^>]*>[^:<]+:([^<]+)</DataItem>\s*</Geometry>((\s*<Attribute [^>]*>\s*<DataItem[^>]*>[^<]*</DataItem>\s*</Attribute>)*))re");
  static const std::regex attr(R"re(<Attribute Name="([^"]+)" AttributeType="\w+" Center="Cell">\s*<DataItem[^>]*>[^:<]+:([^<]+)</DataItem>)re");
  const std::string rest = text.substr(start);
  for (auto it = std::sregex_iterator(rest.begin(), rest.end(), grid); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    XmfWallGrid g{m[1].str(), std::stod(m[2].str()), std::stoull(m[3].str()), m[4].str(), m[5].str(), {}};
    const std::string attrs = m[6].str();
    for (auto a = std::sregex_iterator(attrs.begin(), attrs.end(), attr); a != std::sregex_iterator(); ++a) {
      g.cell_data[(*a)[1].str()] = (*a)[2].str();
    }
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace

TEST(Output, XdmfWallsBlockFollowsAMovingWall) {
  const fs::path dir = scratch_dir("xdmf_walls");
  const Scene scene = parse_scene(moving_wall_scene(), "walls.toml");
  ASSERT_EQ(scene.walls.size(), 4u);
  const fs::path h5_path = run_with_output(dir, scene, "walls");
  const std::string text = read_text(dir / "walls.xmf");
  ASSERT_TRUE(well_formed_xml(text, nullptr));
  const std::vector<XmfWallGrid> grids = xmf_wall_grids(text);
  ASSERT_EQ(grids.size(), 7u);  // a walls grid per snapshot (0, 500, ..., 3000)
  const h5::File f = h5::File::open(h5_path);
  // Hand-computed: fixed walls where the scene put them; "top" at p0 + v t, t = step dt.
  const double dt = 4.0e-6;
  const double p_fixed[3][4] = {{0.0, 0.0, 0.06, 0.0}, {0.0, 0.1, 0.0, 0.0}, {0.06, 0.0, 0.06, 0.1}};
  std::size_t checked = 0;
  for (const XmfWallGrid& g : grids) {
    const std::uint64_t step = std::stoull(g.snapshot);
    if (step != 1000 && step != 3000) continue;  // two snapshots, the wall moved between them
    ++checked;
    const double t = static_cast<double>(step) * dt;
    EXPECT_NEAR(g.time_s, t, 1e-15) << g.snapshot;
    EXPECT_EQ(g.cells, 4u);
    EXPECT_EQ(g.geometry, "/snapshots/" + g.snapshot + "/wall_position_m");
    const h5::Array<double> xy = f.read<double>(g.geometry.substr(1));
    ASSERT_EQ(xy.dims, (h5::Dims{8, 2})) << g.snapshot;  // p0, p1 of each wall
    const h5::Array<std::uint32_t> seg = f.read<std::uint32_t>(g.topology.substr(1));
    EXPECT_EQ(seg.dims, (h5::Dims{4, 2}));
    EXPECT_EQ(seg.data, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
    for (int w = 0; w < 3; ++w) {
      for (int c = 0; c < 4; ++c) EXPECT_EQ(xy.data[4 * w + c], p_fixed[w][c]) << "wall " << w << " at " << step;
    }
    const double top[4] = {0.06 + 0.2 * t, 0.1 - 1.0 * t, 0.0 + 0.2 * t, 0.1 - 1.0 * t};
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(xy.data[12 + c], top[c], 1e-12) << "top wall, coordinate " << c << " at " << step;
    // Cell data: the wall's index in the scene (names in the Information elements), its
    // motion (WallMotion), its velocity.
    ASSERT_EQ(g.cell_data.count("wall_index"), 1u);
    ASSERT_EQ(g.cell_data.count("wall_motion"), 1u);
    ASSERT_EQ(g.cell_data.count("wall_velocity_m_per_s"), 1u);
    EXPECT_EQ(f.read_vector<std::uint32_t>(g.cell_data.at("wall_index").substr(1)), (std::vector<std::uint32_t>{0, 1, 2, 3}));
    EXPECT_EQ(f.read_vector<std::uint8_t>(g.cell_data.at("wall_motion").substr(1)), (std::vector<std::uint8_t>{0, 0, 0, 1}));
    EXPECT_EQ(f.read_vector<double>(g.cell_data.at("wall_velocity_m_per_s").substr(1)),
              (std::vector<double>{0, 0, 0, 0, 0, 0, 0.2, -1.0}));
  }
  EXPECT_EQ(checked, 2u);
  EXPECT_NE(text.find("<Information Name=\"wall_3\" Value=\"top\"/>"), std::string::npos);
  // The wall arrays are not disc attributes (8 wall points could equal a disc count).
  const std::size_t walls_at = text.find("<Grid Name=\"walls\"");
  EXPECT_EQ(text.substr(0, walls_at).find("wall_"), std::string::npos);
}

TEST(Output, XdmfOfARunFileWithoutWallPositionsHasNoWallsBlock) {
  // Run files written before the walls were stored in the snapshots still give an XDMF file:
  // discs and contacts as before, no walls block.
  const fs::path dir = scratch_dir("xdmf_old");
  const Scene scene = parse_scene(kBondedServo, "bonded.toml");
  const fs::path h5_path = run_with_output(dir, scene, "old");
  {
    h5::File f = h5::File::open(h5_path, h5::File::Access::read_write);
    const h5::Group snaps = f.open_group("snapshots");
    for (const auto& name : snaps.members()) {
      const h5::Group g = snaps.open_group(name);
      for (const auto& ds : g.members()) {
        if (ds.rfind("wall_", 0) == 0) g.remove(ds);
      }
    }
  }
  {
    const h5::File f = h5::File::open(h5_path);
    EXPECT_FALSE(f.contains("snapshots/000000002000/wall_position_m"));
  }
  write_xdmf(h5_path, dir / "old.xmf");
  const std::string text = read_text(dir / "old.xmf");
  ASSERT_TRUE(well_formed_xml(text, nullptr));
  EXPECT_EQ(text.find("<Grid Name=\"walls\""), std::string::npos);
  EXPECT_NE(text.find("<Grid Name=\"contacts\""), std::string::npos);
  static const std::regex grid(R"re(<Grid Name="particles_(\d+)" GridType="Uniform">)re");
  EXPECT_EQ(std::distance(std::sregex_iterator(text.begin(), text.end(), grid), std::sregex_iterator()), 6);
}

// --- atomicity and trouble ---------------------------------------------------------------

TEST(Output, AnUnfinishedRunLeavesNoFile) {
  const fs::path dir = scratch_dir("unfinished");
  const Scene scene = parse_scene(kBed, "bed.toml");
  {
    State state = make_state(scene);
    RunOutput out(dir / "run.h5", scene);
    out.observe(state);
    (void)run(scene, state, after_steps(state, 200), out.observer());
    EXPECT_TRUE(fs::exists(dir / "run.h5.tmp"));
    EXPECT_FALSE(fs::exists(dir / "run.h5"));
    // Destroyed without finish(), as when an exception unwinds the run.
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Output, NumericalTroubleKeepsTheLastGoodCheckpoint) {
  const fs::path dir = scratch_dir("trouble");
  Scene scene = parse_scene(kBed, "bed.toml");
  // The topmost disc shot upwards out of a small guard domain (nothing above it): it leaves
  // the domain after about (0.09 - 0.08) / 20 = 5e-4 s, a few hundred steps.
  scene.guards.domain = Box{-0.01, -0.01, 0.07, 0.09};
  scene.guards.check_every_steps = 10;
  scene.output.checkpoint_every_steps = 20;
  State state = make_state(scene);
  const auto top = std::max_element(state.particles.y_m.begin(), state.particles.y_m.end()) - state.particles.y_m.begin();
  state.particles.vy_m_per_s[static_cast<std::size_t>(top)] = 20.0;
  RunOutput out(dir / "run.h5", scene);
  out.observe(state);
  const RunResult r = run(scene, state, scene.stop, out.observer());
  ASSERT_EQ(r.status, RunStatus::left_domain) << r.message;
  out.finish(state, r);
  const h5::File f = h5::File::open(dir / "run.h5");
  EXPECT_EQ(f.attr_string("status"), "left_domain");
  EXPECT_NE(f.attr_string("message").find("left the domain"), std::string::npos);
  EXPECT_TRUE(f.is_group("failure"));
  const auto cps = list_checkpoints(dir / "run.h5");
  ASSERT_FALSE(cps.empty());
  EXPECT_LE(cps.back(), r.last_good_step);
  Scene s;
  const State good = load_checkpoint(dir / "run.h5", s);
  for (double y : good.particles.y_m) EXPECT_LT(y, 0.09);  // inside the domain
}

// --- the command line ----------------------------------------------------------------------

TEST(OutputCli, RestartInFreshProcessesIsBitIdentical) {
  const fs::path dir = scratch_dir("cli_restart");
  const fs::path scene_file = dir / "bed.toml";
  std::ofstream(scene_file) << kBed;
  const std::string sf = scene_file.string();
  ASSERT_EQ(run_demla({"dem", "run", sf, "--steps", "2400", "--out", (dir / "straight").string()}, dir / "a.log"), 0)
      << read_text(dir / "a.log");
  ASSERT_EQ(run_demla({"dem", "run", sf, "--steps", "1000", "--out", (dir / "first").string()}, dir / "b.log"), 0)
      << read_text(dir / "b.log");
  ASSERT_EQ(run_demla({"dem", "run", sf, "--steps", "1400", "--restart", (dir / "first" / "bed.h5").string(), "--out",
                       (dir / "second").string()},
                      dir / "c.log"),
            0)
      << read_text(dir / "c.log");
  Scene s1, s2;
  const State a = load_checkpoint(dir / "straight" / "bed.h5", s1);
  const State b = load_checkpoint(dir / "second" / "bed.h5", s2);
  ASSERT_EQ(a.step, 2400u);
  ASSERT_EQ(b.step, 2400u);
  expect_identical(a, b);
  // The restarted run's series starts at the restart step.
  const auto steps = h5::File::open(dir / "second" / "bed.h5").read_vector<std::uint64_t>("series/step");
  ASSERT_FALSE(steps.empty());
  EXPECT_EQ(steps.front(), 1000u);
}

// One disc flying out of a small guard domain at 10 m/s (about step 550), a second at rest.
std::string flyer_scene(std::uint64_t checkpoint_every) {
  return std::string(R"(name = "flyer"
[material]
stiffness_N_per_m = 1.0e6
[particles]
x_m = [0.0, 0.5]
y_m = [0.0, 0.5]
radius_m = [0.01, 0.01]
vx_m_per_s = [10.0, 0.0]
vy_m_per_s = [0.0, 0.0]
[guards]
domain_m = [-1.0, -1.0, 1.0, 1.0]
check_every_steps = 1
[stop]
end_step = 100000
[output]
series_every_steps = 100
checkpoint_every_steps = )") + std::to_string(checkpoint_every) + "\n";
}

TEST(OutputCli, TroubleStopNamesACheckpointThatIsInTheFile) {
  // The stop message names "last good checkpoint: step N in FILE": N must be a checkpoint
  // the file holds (seen before: the last step that passed the guards, with no checkpoint
  // there, or none at all with checkpoint_every_steps = 0), and it must be a good state.
  for (std::uint64_t every : {std::uint64_t{0}, std::uint64_t{200}}) {
    const fs::path dir = scratch_dir("cli_trouble_" + std::to_string(every));
    const fs::path scene_file = dir / "flyer.toml";
    std::ofstream(scene_file) << flyer_scene(every);
    const int rc = run_demla({"dem", "run", scene_file.string(), "--out", (dir / "out").string()}, dir / "log");
    const std::string log = read_text(dir / "log");
    ASSERT_EQ(rc, 1) << log;
    EXPECT_NE(log.find("left_domain"), std::string::npos) << log;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, std::regex("last good checkpoint: step (\\d+) in ([^)]+)\\)"))) << log;
    const std::uint64_t named = std::stoull(m[1].str());
    const fs::path file = dir / "out" / "flyer.h5";
    EXPECT_EQ(fs::path(m[2].str()), file) << log;
    const auto cps = list_checkpoints(file);
    ASSERT_FALSE(cps.empty()) << "every = " << every;
    EXPECT_EQ(cps.back(), named) << "every = " << every << ": " << log;
    EXPECT_EQ(h5::File::open(file).attr_uint("last_checkpoint_step"), named);
    Scene s;
    const State good = load_checkpoint(file, s, named);
    EXPECT_LT(good.particles.x_m[0], 1.0);  // inside the domain
    if (every == 200) {
      EXPECT_EQ(named, 400u) << log;  // the disc leaves at step ~550
    }
  }
}

TEST(OutputCli, RestartKeepsItsSourceAndContinuesBitIdentically) {
  // README's restart example: the scene x.toml, the run file out/x/x.h5, a restart from it
  // into the same folder. Seen before: the restart rewrote x.h5 from the restart step on
  // (the checkpoints before it were gone).
  const fs::path dir = scratch_dir("cli_restart_source");
  const fs::path scene_file = dir / "bed.toml";
  std::ofstream(scene_file) << kBed;
  const std::string sf = scene_file.string();
  const fs::path out = dir / "out";
  const fs::path source = out / "bed.h5";
  ASSERT_EQ(run_demla({"dem", "run", sf, "--out", out.string()}, dir / "a.log"), 0) << read_text(dir / "a.log");
  const std::vector<std::uint64_t> before{0, 1000, 2000, 3000};
  ASSERT_EQ(list_checkpoints(source), before);
  const std::string source_bytes = read_text(source);
  const Args restart{"dem", "run", sf, "--steps", "2000", "--restart", source.string(), "--out", out.string()};
  ASSERT_EQ(run_demla(restart, dir / "b.log"), 0) << read_text(dir / "b.log");
  // The source is untouched, byte for byte; the restart went to a new file.
  EXPECT_EQ(list_checkpoints(source), before);
  EXPECT_TRUE(read_text(source) == source_bytes) << "the restart source was rewritten";
  const fs::path first = out / "bed.restart-1.h5";
  ASSERT_TRUE(fs::exists(first)) << read_text(dir / "b.log");
  EXPECT_TRUE(fs::exists(out / "bed.restart-1.xmf"));
  EXPECT_NE(read_text(dir / "b.log").find(first.string()), std::string::npos) << read_text(dir / "b.log");
  EXPECT_EQ(list_checkpoints(first), (std::vector<std::uint64_t>{3000, 4000, 5000}));
  const h5::File f = h5::File::open(first);
  EXPECT_EQ(fs::path(f.attr_string("restart_source")), source);
  EXPECT_EQ(f.attr_uint("restart_step"), 3000u);
  // A second restart from the same source takes the next free name; neither earlier file changes.
  const std::string first_bytes = read_text(first);
  ASSERT_EQ(run_demla(restart, dir / "c.log"), 0) << read_text(dir / "c.log");
  EXPECT_TRUE(fs::exists(out / "bed.restart-2.h5"));
  EXPECT_TRUE(read_text(source) == source_bytes);
  EXPECT_TRUE(read_text(first) == first_bytes);
  // The history continues bit-identically: a straight 5000-step run ends in the same state.
  ASSERT_EQ(run_demla({"dem", "run", sf, "--steps", "5000", "--out", (dir / "straight").string()}, dir / "d.log"), 0)
      << read_text(dir / "d.log");
  Scene s1, s2;
  const State a = load_checkpoint(dir / "straight" / "bed.h5", s1);
  const State b = load_checkpoint(first, s2);
  ASSERT_EQ(a.step, 5000u);
  expect_identical(a, b);
  for (std::uint64_t k : before) expect_identical(load_checkpoint(dir / "straight" / "bed.h5", s1, k), load_checkpoint(source, s2, k));
}

TEST(OutputCli, ARunNeverOverwritesAnEarlierRunsFileUnlessForced) {
  const fs::path dir = scratch_dir("cli_no_overwrite");
  const fs::path scene_file = dir / "bed.toml";
  std::ofstream(scene_file) << kBed;
  const Args run{"dem", "run", scene_file.string(), "--out", (dir / "out").string()};
  const fs::path file = dir / "out" / "bed.h5";
  ASSERT_EQ(run_demla(run + Args{"--steps", "200"}, dir / "a.log"), 0) << read_text(dir / "a.log");
  const std::string bytes = read_text(file);
  // Again into the same folder: refused in one line naming the file and --force; untouched.
  EXPECT_NE(run_demla(run + Args{"--steps", "100"}, dir / "b.log"), 0);
  const std::string log = read_text(dir / "b.log");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(log.find(file.string()), std::string::npos) << log;
  EXPECT_NE(log.find("--force"), std::string::npos) << log;
  EXPECT_TRUE(read_text(file) == bytes) << "an earlier run's file was overwritten";
  // A killed run's partial file (.h5.tmp, holding its checkpoints so far) is kept too.
  fs::remove(file);
  std::ofstream(dir / "out" / "bed.h5.tmp") << "partial";
  EXPECT_NE(run_demla(run + Args{"--steps", "100"}, dir / "c.log"), 0);
  EXPECT_NE(read_text(dir / "c.log").find("bed.h5.tmp"), std::string::npos) << read_text(dir / "c.log");
  EXPECT_EQ(read_text(dir / "out" / "bed.h5.tmp"), "partial");
  EXPECT_FALSE(fs::exists(file));
  // Asked with --force: overwritten.
  ASSERT_EQ(run_demla(run + Args{"--steps", "100", "--force"}, dir / "d.log"), 0) << read_text(dir / "d.log");
  EXPECT_EQ(h5::File::open(file).attr_uint("final_step"), 100u);
  EXPECT_FALSE(fs::exists(dir / "out" / "bed.h5.tmp"));
}

TEST(OutputCli, ARunStartsWithABannerAndWarnsAboutBondsThatDidNotForm) {
  // Discs generated apart with bond_initial_contacts = true: 0 bonds form. Seen before: no
  // word of it. The run prints one banner line (describe_setup) and a warning on stderr.
  const fs::path dir = scratch_dir("cli_banner");
  const fs::path scene_file = dir / "loose.toml";
  std::ofstream(scene_file) << std::regex_replace(std::string(kBed), std::regex("\\[neighbour\\]"),
                                                  "[bonds]\nmodel = \"DF\"\ncohesion_kN = 1.0\nbond_initial_contacts = true\n[neighbour]");
  const Args base{"dem", "run", scene_file.string(), "--steps", "10", "--out", (dir / "out").string()};
  ASSERT_EQ(run_demla(base, dir / "log", dir / "stdout", dir / "stderr"), 0)
      << read_text(dir / "stderr");
  const std::string out = read_text(dir / "stdout");
  const std::string err = read_text(dir / "stderr");
  const std::string first = out.substr(0, out.find('\n'));
  EXPECT_NE(first.find("120 discs | 0 contacts, "), std::string::npos) << out;
  EXPECT_NE(first.find("0 bonds formed (bonds.bond_initial_contacts)"), std::string::npos) << out;
  EXPECT_NE(first.find("(time_step.safety)"), std::string::npos) << out;
  EXPECT_NE(first.find("gravity [0, -9.81] m/s2, DF bonds c_mu 1e+03 N/m, damping 0.05, 3 walls"), std::string::npos) << out;
  EXPECT_NE(first.find((dir / "out" / "loose.h5").string()), std::string::npos) << out;
  EXPECT_NE(err.find("warning: bonds.bond_initial_contacts = true formed 0 bonds"), std::string::npos) << err;
  // A scene whose discs bond prints no warning.
  const fs::path pair_file = dir / "pair.toml";
  std::ofstream(pair_file) << R"(name = "pair"
[material]
stiffness_N_per_m = 1.0e6
[bonds]
c_mu_N_per_m = 100.0
bond_initial_contacts = true
[particles]
x_m = [0.0, 0.0199]
y_m = [0.0, 0.0]
radius_m = [0.01, 0.01]
[stop]
end_step = 10
)";
  ASSERT_EQ(run_demla({"dem", "run", pair_file.string(), "--out", (dir / "pair").string()}, dir / "pair.log"), 0);
  const std::string log = read_text(dir / "pair.log");
  EXPECT_NE(log.find("2 discs | 1 contacts, 0 on walls | 1 bonds formed"), std::string::npos) << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
}

TEST(OutputCli, BadSceneIsOneLineNonZeroAndWritesNothing) {
  const fs::path dir = scratch_dir("cli_bad");
  const fs::path scene_file = dir / "bad.toml";
  std::ofstream(scene_file) << std::regex_replace(std::string(kBed), std::regex("r_min_mm = 1.5"), "r_min_mm = -1.5");
  const fs::path out = dir / "out";
  const int rc = run_demla({"dem", "run", scene_file.string(), "--out", out.string()}, dir / "log");
  EXPECT_NE(rc, 0);
  const std::string log = read_text(dir / "log");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(log.find("bad.toml:"), std::string::npos) << log;
  EXPECT_NE(log.find("particles.generate.r_min_mm"), std::string::npos) << log;
  EXPECT_NE(log.find("must be > 0"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out)) << "nothing may be written for a refused scene";

  // A missing scene file is a parse error naming the argument (CLI11's non-zero exit code).
  EXPECT_NE(run_demla({"dem", "run", (dir / "absent.toml").string()}, dir / "log2"), 0);
  EXPECT_NE(read_text(dir / "log2").find("absent.toml"), std::string::npos);
}

// A restart of a run that reached its stop (its [stop] end_step, or every stage) has nothing
// to continue: exit 2 saying so and how to run longer, and no file written (it wrote an empty
// <name>.restart-1.h5 and exited 0). With --steps it goes on.
TEST(OutputCli, RestartOfAFinishedRunSaysThereIsNothingToContinue) {
  const fs::path dir = scratch_dir("cli_restart_finished");
  const fs::path scene_file = dir / "bed.toml";
  std::ofstream(scene_file) << kBed;
  const std::string sf = scene_file.string();
  const fs::path out = dir / "out";
  ASSERT_EQ(run_demla({"dem", "run", sf, "--out", out.string()}, dir / "a.log"), 0) << read_text(dir / "a.log");
  const int rc = run_demla({"dem", "run", sf, "--restart", (out / "bed.h5").string(), "--out", out.string()}, dir / "b.log");
  EXPECT_EQ(rc, 2) << read_text(dir / "b.log");
  EXPECT_NE(read_text(dir / "b.log").find("nothing to continue"), std::string::npos) << read_text(dir / "b.log");
  EXPECT_NE(read_text(dir / "b.log").find("--steps"), std::string::npos) << read_text(dir / "b.log");
  EXPECT_FALSE(fs::exists(out / "bed.restart-1.h5"));
  EXPECT_FALSE(fs::exists(out / "bed.restart-1.h5.tmp"));
  ASSERT_EQ(run_demla({"dem", "run", sf, "--steps", "100", "--restart", (out / "bed.h5").string(), "--out", out.string()},
                      dir / "c.log"),
            0)
      << read_text(dir / "c.log");
  EXPECT_TRUE(fs::exists(out / "bed.restart-1.h5"));

  // Every stage done: the same.
  const std::string staged = demla::test::data_path("scenes/staged_settle_bond.toml").string();
  ASSERT_EQ(run_demla({"dem", "run", staged, "--out", (dir / "s").string()}, dir / "d.log"), 0) << read_text(dir / "d.log");
  const int rs = run_demla({"dem", "run", staged, "--restart", (dir / "s" / "staged_settle_bond.h5").string(), "--out",
                            (dir / "s").string()},
                           dir / "e.log");
  EXPECT_EQ(rs, 2) << read_text(dir / "e.log");
  EXPECT_NE(read_text(dir / "e.log").find("nothing to continue"), std::string::npos) << read_text(dir / "e.log");
  EXPECT_FALSE(fs::exists(dir / "s" / "staged_settle_bond.restart-1.h5"));
}
