// Tests of the TOML scene files (dem/io/src: toml_reader, scene_writer, particle_files): the example scenes load, units in
// key names convert to SI, a written scene reads back bit-identically, and every kind of bad
// file is refused at load with the file, the key, the line and the reason, writing nothing.
#include <gtest/gtest.h>

#include "demla_test/cli.hpp"
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "demla_test/scratch.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/expansion.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/tolerance.hpp"
#include "h5.hpp"

namespace fs = std::filesystem;
using namespace demla::dem;

namespace {

fs::path scratch_dir(const std::string& name) { return demla::test::scratch_dir("scene_toml", name); }

std::size_t files_in(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}

// A minimal valid scene, to which each bad-scene test adds or changes one thing.
const char* kBase = R"(name = "base"
[material]
stiffness_kN_per_m = 5.0e4
tan_phi_mu = 0.3

[particles.generate]
box_m = [0.0, 0.0, 0.1, 0.1]
r_min_mm = 1.5
r_max_mm = 4.5
count = 50

[stop]
end_step = 10
)";

struct Refusal {
  std::string what;
  std::string key;
  std::uint32_t line = 0;
};

// Write `text` as <dir>/scene.toml, load it, expect a refusal; check nothing else appeared.
Refusal refuse(const std::string& test, const std::string& text) {
  const fs::path dir = scratch_dir(test);
  const fs::path file = dir / "scene.toml";
  std::ofstream(file) << text;
  try {
    (void)load_scene(file);
  } catch (const SceneFileError& e) {
    EXPECT_EQ(files_in(dir), 1u) << "a refused scene must write nothing";
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << "message must name the file: " << e.what();
    return {e.what(), e.key, e.line};
  }
  ADD_FAILURE() << "scene accepted:\n" << text;
  return {};
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

}  // namespace

// --- the example scenes ------------------------------------------------------------------

TEST(SceneToml, ExampleSettlingBedLoadsInSI) {
  const Scene s = load_scene(demla::test::data_path("scenes/settling_bed.toml"));
  EXPECT_EQ(s.name, "settling bed");
  EXPECT_EQ(s.material.k_normal_N_per_m, 5.0e7);  // 5e4 kN/m
  EXPECT_EQ(s.material.k_shear_N_per_m, 5.0e7);
  ASSERT_TRUE(s.particles.generate.has_value());
  EXPECT_EQ(s.particles.generate->r_min_m, 1.5 / 1000);  // 1.5 mm
  EXPECT_EQ(s.particles.generate->r_max_m, 4.5 / 1000);
  EXPECT_EQ(s.particles.generate->count, std::optional<std::size_t>(300));
  ASSERT_TRUE(s.gravity_m_per_s2.has_value());
  EXPECT_EQ(s.gravity_m_per_s2->y, -9.81);
  ASSERT_EQ(s.walls.size(), 3u);
  EXPECT_EQ(s.walls[1].name, "left");
  EXPECT_FALSE(s.bonds.has_value());
  EXPECT_FALSE(s.free_rotation);
}

TEST(SceneToml, ExampleBondedPairLoads) {
  const Scene s = load_scene(demla::test::data_path("scenes/bonded_pair.toml"));
  ASSERT_TRUE(s.bonds.has_value());
  EXPECT_EQ(s.bonds->c_mu_N_per_m, 1000.0);  // 1 kN
  EXPECT_EQ(s.bonds->model, BondModel::DF);
  EXPECT_EQ(s.particles.x_m, (std::vector<double>{0.0, 0.019999}));
  EXPECT_EQ(s.particles.vx_m_per_s, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(s.particles.fixed, (std::vector<std::uint8_t>{1, 0}));
  EXPECT_EQ(s.time_step.safety, 0.05);
  ASSERT_TRUE(s.stop.monitor.has_value());
  EXPECT_EQ(s.stop.monitor->monitor, MonitorId::bonds_broken_tension);
}

TEST(SceneToml, EveryExampleSceneLoadsAndRuns) {
  std::size_t scenes = 0;
  for (const auto& entry : fs::directory_iterator(demla::test::data_path("scenes"))) {
    if (entry.path().extension() != ".toml") continue;
    ++scenes;
    SCOPED_TRACE(entry.path().string());
    // Cliff files (cliff-*.toml, data/scenes/README.md "Cliff files") are read by the cliff
    // protocol, which expands them into a staged scene (dem/cliff.hpp).
    const bool cliff = entry.path().filename().string().rfind("cliff-", 0) == 0;
    const Scene s = cliff ? cliff_scene(load_cliff_spec(entry.path())) : load_scene(entry.path());
    State state = make_initial_state(s);  // biaxial*.toml: the expansion
    const RunResult r = run(s, state, after_steps(state, 200));
    EXPECT_FALSE(is_trouble(r.status)) << r.message;
    EXPECT_EQ(state.step, 200u);
  }
  EXPECT_GE(scenes, 3u);
}

TEST(SceneToml, UnitSuffixesConvertToSI) {
  const std::string text = std::string(kBase) + R"(
[bonds]
cohesion_kN = 2.5
[time_step]
dt_ms = 0.002
[[walls]]
p0_mm = [0.0, 0.0]
p1_mm = [100.0, 0.0]
k_normal_MN_per_m = 20.0
motion = "servo"
[walls.servo]
target_stress_kPa = 150.0
max_speed_mm_per_s = 5.0
)";
  const Scene s = parse_scene(replace(text, "tan_phi_mu = 0.3", "phi_mu_deg = 45.0"), "units.toml");
  EXPECT_EQ(s.bonds->c_mu_N_per_m, 2500.0);
  EXPECT_EQ(*s.time_step.dt_s, 0.002 / 1000);
  EXPECT_EQ(s.walls[0].p1_m.x, 0.1);
  EXPECT_EQ(*s.walls[0].k_normal_N_per_m, 2.0e7);
  EXPECT_EQ(s.walls[0].servo.target_stress_Pa, 1.5e5);
  EXPECT_EQ(*s.walls[0].servo.max_speed_m_per_s, 0.005);
  EXPECT_REL_NEAR(s.material.tan_phi_mu, 1.0, 1e-15);
}

TEST(SceneToml, RadiusRatioGivesRMax) {
  const Scene s = parse_scene(replace(kBase, "r_max_mm = 4.5", "radius_ratio = 3.0"), "ratio.toml");
  EXPECT_EQ(s.particles.generate->r_max_m, 3.0 * (1.5 / 1000));
}

// --- round trip -------------------------------------------------------------------------

TEST(SceneToml, FormatDoubleRoundTripsBitExactly) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::uint64_t> bits;
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    double v;
    const std::uint64_t b = bits(rng);
    std::memcpy(&v, &b, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string text = format_double(v);
    const double w = std::strtod(format_double(v).c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&v, &w, sizeof v), 0) << text;
    ++checked;
  }
  EXPECT_GT(checked, 19000);
  EXPECT_EQ(format_double(2650.0), "2650.0");
  EXPECT_EQ(format_double(0.1), "0.1");
}

TEST(SceneToml, WrittenSceneReadsBackIdentically) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene s;
  s.name = "round \"trip\" \\ test\twith µ";
  s.threads = 2;
  s.material = {2650.0 + u(rng), 5e7 * (1 + u(rng)), 4e7 * (1 + u(rng)), u(rng)};
  s.bonds = Bonds{BondModel::FF, 1234.5678901234567 * u(rng), true};
  s.gravity_m_per_s2 = Vec2{std::numeric_limits<double>::denorm_min(), -9.81 - u(rng)};
  s.damping = LocalDamping{0.05 * u(rng)};
  s.free_rotation = true;
  for (int w = 0; w < 3; ++w) {
    Wall wall;
    wall.name = "w" + std::to_string(w);
    wall.p0_m = {u(rng), u(rng)};
    wall.p1_m = {wall.p0_m.x + 1 + u(rng), wall.p0_m.y + 0.1 * w};
    wall.particles_on_left = (w % 2) == 0;
    if (w == 1) wall.k_normal_N_per_m = 1e8 * u(rng) + 1;
    wall.motion = static_cast<WallMotion>(w);
    wall.velocity_m_per_s = w == 1 ? Vec2{u(rng), -u(rng)} : Vec2{};
    if (w == 2) wall.servo = Servo{1e5 * u(rng), 0.5 * u(rng) + 0.1, 0.01 * u(rng) + 1e-6};
    s.walls.push_back(wall);
  }
  const std::size_t n = 100;
  for (std::size_t k = 0; k < n; ++k) {
    // A jittered grid left of the walls: no overlap, none behind a wall (check_initial_discs).
    s.particles.x_m.push_back(-0.8 + 0.02 * static_cast<double>(k % 10) + 0.004 * u(rng));
    s.particles.y_m.push_back(0.02 * static_cast<double>(k / 10) + 0.004 * u(rng));
    s.particles.radius_m.push_back(0.001 + 0.003 * u(rng));
    s.particles.vx_m_per_s.push_back((u(rng) - 0.5) * std::pow(10.0, static_cast<int>(k % 601) - 300));
    s.particles.vy_m_per_s.push_back(-u(rng));
    s.particles.fixed.push_back(k % 7 == 0 ? 1 : 0);
  }
  s.time_step = TimeStep{0.3 + 0.1 * u(rng), 1e-7 * u(rng) + 1e-9, 17};
  s.neighbour = NeighbourSearch{1e-4 * u(rng) + 1e-6, 5};
  s.output = OutputRequest{"out.h5", {"x_m", "y_m", "contact_bond"}, 10, 3, 100};
  s.stop.end_time_s = u(rng);
  s.stop.end_step = 123456789;
  s.stop.check_every_steps = 7;
  s.stop.monitor = MonitorStop{MonitorId::wall_stress_Pa, 2, Crossing::falls_below, 1e5 * u(rng), 99};
  s.guards.domain = Box{-1 - u(rng), -1, 2 + u(rng), 3};
  s.guards.max_overlap_over_diameter = 0.25 + u(rng) * 0.1;
  s.guards.max_energy_growth_rel = 1e-3 * u(rng) + 1e-9;
  s.guards.check_every_steps = 11;
  validate(s);

  const std::string text = scene_to_toml(s);
  const Scene b = parse_scene(text, "roundtrip.toml");
  EXPECT_EQ(scene_to_toml(b), text);  // the writer is a fixed point

  // Field by field, bit for bit (== on doubles is exact; no NaN in a valid scene).
  EXPECT_EQ(b.name, s.name);
  EXPECT_EQ(b.threads, s.threads);
  EXPECT_EQ(b.material.density_kg_per_m3, s.material.density_kg_per_m3);
  EXPECT_EQ(b.material.k_normal_N_per_m, s.material.k_normal_N_per_m);
  EXPECT_EQ(b.material.k_shear_N_per_m, s.material.k_shear_N_per_m);
  EXPECT_EQ(b.material.tan_phi_mu, s.material.tan_phi_mu);
  ASSERT_TRUE(b.bonds);
  EXPECT_EQ(b.bonds->model, s.bonds->model);
  EXPECT_EQ(b.bonds->c_mu_N_per_m, s.bonds->c_mu_N_per_m);
  EXPECT_EQ(b.bonds->bond_initial_contacts, true);
  EXPECT_EQ(b.gravity_m_per_s2->x, s.gravity_m_per_s2->x);
  EXPECT_EQ(b.gravity_m_per_s2->y, s.gravity_m_per_s2->y);
  EXPECT_EQ(b.damping->alpha, s.damping->alpha);
  EXPECT_TRUE(b.free_rotation);
  ASSERT_EQ(b.walls.size(), 3u);
  for (std::size_t w = 0; w < 3; ++w) {
    EXPECT_EQ(b.walls[w].name, s.walls[w].name);
    EXPECT_EQ(b.walls[w].p0_m.x, s.walls[w].p0_m.x);
    EXPECT_EQ(b.walls[w].p1_m.y, s.walls[w].p1_m.y);
    EXPECT_EQ(b.walls[w].particles_on_left, s.walls[w].particles_on_left);
    EXPECT_EQ(b.walls[w].k_normal_N_per_m, s.walls[w].k_normal_N_per_m);
    EXPECT_EQ(b.walls[w].motion, s.walls[w].motion);
    EXPECT_EQ(b.walls[w].velocity_m_per_s.x, s.walls[w].velocity_m_per_s.x);
    EXPECT_EQ(b.walls[w].velocity_m_per_s.y, s.walls[w].velocity_m_per_s.y);
  }
  EXPECT_EQ(b.walls[2].servo.target_stress_Pa, s.walls[2].servo.target_stress_Pa);
  EXPECT_EQ(b.walls[2].servo.gain_alpha, s.walls[2].servo.gain_alpha);
  EXPECT_EQ(b.walls[2].servo.max_speed_m_per_s, s.walls[2].servo.max_speed_m_per_s);
  EXPECT_EQ(b.particles.x_m, s.particles.x_m);
  EXPECT_EQ(b.particles.y_m, s.particles.y_m);
  EXPECT_EQ(b.particles.radius_m, s.particles.radius_m);
  EXPECT_EQ(b.particles.vx_m_per_s, s.particles.vx_m_per_s);
  EXPECT_EQ(b.particles.vy_m_per_s, s.particles.vy_m_per_s);
  EXPECT_EQ(b.particles.fixed, s.particles.fixed);
  EXPECT_EQ(b.time_step.safety, s.time_step.safety);
  EXPECT_EQ(b.time_step.dt_s, s.time_step.dt_s);
  EXPECT_EQ(b.time_step.recompute_every_steps, 17u);
  EXPECT_EQ(b.neighbour.skin_m, s.neighbour.skin_m);
  EXPECT_EQ(b.neighbour.resort_every_rebuilds, 5u);
  EXPECT_EQ(b.output.path, "out.h5");
  EXPECT_EQ(b.output.snapshot_fields, s.output.snapshot_fields);
  EXPECT_EQ(b.output.snapshot_every_steps, 10u);
  EXPECT_EQ(b.output.series_every_steps, 3u);
  EXPECT_EQ(b.output.checkpoint_every_steps, 100u);
  EXPECT_EQ(b.stop.end_time_s, s.stop.end_time_s);
  EXPECT_EQ(b.stop.end_step, s.stop.end_step);
  EXPECT_EQ(b.stop.check_every_steps, 7u);
  ASSERT_TRUE(b.stop.monitor);
  EXPECT_EQ(b.stop.monitor->monitor, MonitorId::wall_stress_Pa);
  EXPECT_EQ(b.stop.monitor->wall, 2u);
  EXPECT_EQ(b.stop.monitor->crossing, Crossing::falls_below);
  EXPECT_EQ(b.stop.monitor->value, s.stop.monitor->value);
  EXPECT_EQ(b.stop.monitor->not_before_step, 99u);
  EXPECT_EQ(b.guards.domain->x_min_m, s.guards.domain->x_min_m);
  EXPECT_EQ(b.guards.domain->x_max_m, s.guards.domain->x_max_m);
  EXPECT_EQ(b.guards.max_overlap_over_diameter, s.guards.max_overlap_over_diameter);
  EXPECT_EQ(b.guards.max_energy_growth_rel, s.guards.max_energy_growth_rel);
  EXPECT_EQ(b.guards.check_every_steps, 11u);
}

TEST(SceneToml, GeneratedSceneRoundTripsAndSavesAtomically) {
  const Scene s = load_scene(demla::test::data_path("scenes/settling_bed.toml"));
  const fs::path dir = scratch_dir("save");
  save_scene(dir / "saved.toml", s);
  EXPECT_EQ(files_in(dir), 1u);  // no .tmp left
  const Scene b = load_scene(dir / "saved.toml");
  EXPECT_EQ(scene_to_toml(b), scene_to_toml(s));
  EXPECT_EQ(b.particles.generate->seed, 7u);
  EXPECT_EQ(b.particles.generate->r_max_m, s.particles.generate->r_max_m);
}

TEST(SceneToml, FlattenNamesEveryWrittenKey) {
  const Scene s = load_scene(demla::test::data_path("scenes/settling_bed.toml"));
  const auto fields = flatten_scene(s);
  auto find = [&](const std::string& key) -> SceneValue {
    for (const auto& f : fields) {
      if (f.key == key) return f.value;
    }
    ADD_FAILURE() << "no flattened field " << key;
    return SceneValue{std::string("<missing>")};
  };
  EXPECT_EQ(std::get<double>(find("material.k_normal_N_per_m")), 5e7);
  EXPECT_EQ(std::get<std::string>(find("walls[2].name")), "right");
  EXPECT_EQ(std::get<std::int64_t>(find("particles.generate.count")), 300);
  EXPECT_EQ(std::get<std::vector<double>>(find("gravity.acceleration_m_per_s2")), (std::vector<double>{0.0, -9.81}));
  // Every key=value line of the TOML text has a flattened counterpart.
  std::size_t value_lines = 0;
  std::istringstream in(scene_to_toml(s));
  for (std::string line; std::getline(in, line);) {
    if (line.find(" = ") != std::string::npos) ++value_lines;
  }
  EXPECT_EQ(fields.size(), value_lines);
}

// --- particle files ------------------------------------------------------------------------

TEST(SceneToml, ParticlesFromCsvAndHdf5Files) {
  const fs::path dir = scratch_dir("pfile");
  std::ofstream(dir / "discs.csv") << "# three discs\nx_m, y_m, radius_m, fixed\n0.01,0.02,0.003,0\n"
                                      "0.05,0.02,0.004,1\n0.09,0.03,0.002,0\n";
  {
    h5::File f = h5::File::create(dir / "discs.h5");
    const std::vector<double> pos{0.01, 0.02, 0.05, 0.02};
    f.write<double>("snap/position_m", std::span<const double>(pos), 2, 2);
    f.write<double>("snap/radius_m", std::vector<double>{0.003, 0.004});
    f.commit();
  }
  const std::string tail = "\n[stop]\nend_step = 1\n";
  std::ofstream(dir / "csv.toml") << "[particles]\nfile = \"discs.csv\"\n" << tail;
  std::ofstream(dir / "h5.toml") << "[particles]\nfile = \"discs.h5\"\ngroup = \"snap\"\n" << tail;
  const Scene a = load_scene(dir / "csv.toml");
  EXPECT_EQ(a.particles.x_m, (std::vector<double>{0.01, 0.05, 0.09}));
  EXPECT_EQ(a.particles.radius_m, (std::vector<double>{0.003, 0.004, 0.002}));
  EXPECT_EQ(a.particles.fixed, (std::vector<std::uint8_t>{0, 1, 0}));
  const Scene b = load_scene(dir / "h5.toml");
  EXPECT_EQ(b.particles.x_m, (std::vector<double>{0.01, 0.05}));
  EXPECT_EQ(b.particles.y_m, (std::vector<double>{0.02, 0.02}));

  std::ofstream(dir / "bad.csv") << "x_m,y_m,radius_m\n0.01,0.02,0.003\n0.05,abc,0.004\n";
  std::ofstream(dir / "badcsv.toml") << "[particles]\nfile = \"bad.csv\"\n" << tail;
  try {
    (void)load_scene(dir / "badcsv.toml");
    FAIL();
  } catch (const SceneFileError& e) {
    expect_has(e.what(), "bad.csv:3");
    expect_has(e.what(), "'y_m'");
    expect_has(e.what(), "abc");
  }
}

// --- refusals ------------------------------------------------------------------------------

TEST(SceneTomlRefuses, MissingParticles) {
  const auto r = refuse("missing_particles", "[material]\ntan_phi_mu = 0.2\n[stop]\nend_step = 1\n");
  EXPECT_EQ(r.key, "particles");
  expect_has(r.what, "missing key");
}

TEST(SceneTomlRefuses, MissingRequiredKey) {
  const auto r = refuse("missing_rmin", replace(kBase, "r_min_mm = 1.5\n", ""));
  EXPECT_EQ(r.key, "particles.generate.r_min_m");
  expect_has(r.what, "missing key");
  expect_has(r.what, "r_min_mm");
}

TEST(SceneTomlRefuses, NegativeRadius) {
  const auto r = refuse("neg_radius", replace(kBase, "r_min_mm = 1.5", "r_min_mm = -1.5"));
  EXPECT_EQ(r.key, "particles.generate.r_min_mm");
  EXPECT_EQ(r.line, 8u);
  expect_has(r.what, "scene.toml:8:");
  expect_has(r.what, "must be > 0");
  const auto r2 = refuse("neg_radius_array",
                         "[particles]\nx_m = [0.0, 0.1]\ny_m = [0.0, 0.0]\nradius_m = [0.01, -0.02]\n[stop]\nend_step = 1\n");
  EXPECT_EQ(r2.key, "particles.radius_m");
  EXPECT_EQ(r2.line, 4u);
  expect_has(r2.what, "entry 1");
}

TEST(SceneTomlRefuses, RadiusRatioBelowOne) {
  const auto r = refuse("ratio", replace(kBase, "r_max_mm = 4.5", "r_max_mm = 1.0"));
  EXPECT_EQ(r.key, "particles.generate.r_max_mm");
  expect_has(r.what, "radius ratio");
  expect_has(r.what, "below 1");
  const auto r2 = refuse("ratio2", replace(kBase, "r_max_mm = 4.5", "radius_ratio = 0.5"));
  EXPECT_EQ(r2.key, "particles.generate.radius_ratio");
  expect_has(r2.what, "must be >= 1");
}

TEST(SceneTomlRefuses, UnknownComponent) {
  const auto r = refuse("component", std::string(kBase) + "\n[weathering]\nrate = 1.0\n");
  EXPECT_EQ(r.key, "weathering");
  expect_has(r.what, "unknown component");
  expect_has(r.what, "gravity");  // lists the known ones
}

// The "did you mean" rule: within a third of the word's length in edits (at least 2), a name
// the word begins, or the same last dotted part; only the nearest (ties in the candidates'
// order, at most `max`); nothing when none is near.
TEST(SceneToml, NearestNamesKeepOnlyTheNearest) {
  const std::vector<std::string> keys = {"stiffness_N_per_m", "stiffness_kN_per_m", "stiffness_MN_per_m", "tan_phi_mu"};
  EXPECT_EQ(nearest_names("stifness_kN_per_m", keys), std::vector<std::string>{"stiffness_kN_per_m"});
  EXPECT_EQ(nearest_names("stiffness_XN_per_m", keys),
            (std::vector<std::string>{"stiffness_N_per_m", "stiffness_kN_per_m", "stiffness_MN_per_m"}));  // one edit from each
  EXPECT_EQ(nearest_names("stiffness_XN_per_m", keys, 1), std::vector<std::string>{"stiffness_N_per_m"});
  EXPECT_EQ(nearest_names("stiffness_XN_per_m", {"tan_phi_mu", "stiffness_kN_per_m", "stiffness_N"}),
            std::vector<std::string>{"stiffness_kN_per_m"});  // one edit, not the prefix "stiffness_N" (7 edits)
  EXPECT_EQ(nearest_names("tan", keys), std::vector<std::string>{"tan_phi_mu"});        // a prefix
  EXPECT_TRUE(nearest_names("ta", keys).empty());                                       // too short a prefix
  EXPECT_TRUE(nearest_names("density", keys).empty());
  EXPECT_EQ(nearest_names("until", {"until"}), std::vector<std::string>{});             // the word itself is no hint
  EXPECT_EQ(nearest_names("untill", {"steps", "until"}), std::vector<std::string>{"until"});
  EXPECT_EQ(nearest_names("cliff.tolerance_rel", {"cliff.height_m", "weathering.tolerance_rel"}),
            std::vector<std::string>{"weathering.tolerance_rel"});  // the key in the wrong table
  EXPECT_EQ(did_you_mean({}), "");
  EXPECT_EQ(did_you_mean({"a"}), "did you mean 'a'?");
  EXPECT_EQ(did_you_mean({"a", "b", "c"}, "[", "]"), "did you mean [a], [b] or [c]?");
}

// An unknown key gets the nearest allowed key of its table, as a mistyped command-line option
// does, not the table's whole list; a key near none lists them; so for components.
TEST(SceneTomlRefuses, UnknownKeyGetsTheNearestKey) {
  const auto r = refuse("key", replace(kBase, "stiffness_kN_per_m", "stifness_kN_per_m"));
  EXPECT_EQ(r.key, "material.stifness_kN_per_m");
  EXPECT_EQ(r.line, 3u);
  expect_has(r.what, "key 'material.stifness_kN_per_m': unknown key; did you mean 'stiffness_kN_per_m'?");
  EXPECT_EQ(r.what.find("density_kg_per_m3"), std::string::npos) << r.what;
  const auto far = refuse("far_key", replace(kBase, "tan_phi_mu = 0.3", "tan_phi_mu = 0.3\nzzzz = 1"));
  EXPECT_EQ(far.key, "material.zzzz");
  expect_has(far.what, "unknown key (allowed here: ");
  expect_has(far.what, "density_kg_per_m3");
  const auto comp = refuse("near_component", replace(kBase, "[stop]", "[stpo]"));
  EXPECT_EQ(comp.key, "stpo");
  expect_has(comp.what, "unknown component; did you mean 'stop'?");
}

// An unknown table is called unknown, with the nearest name, also where the table it
// misspells is required (a [stages.untill] was "missing key stages[0].until").
TEST(SceneTomlRefuses, UnknownTableIsCalledUnknownWithTheNearestName) {
  const std::string staged = replace(kBase, "[stop]\nend_step = 10\n", "[[stages]]\nname = \"settle\"\n[stages.until]\nsteps = 10\n");
  const auto until = refuse("untill", replace(staged, "[stages.until]", "[stages.untill]"));
  EXPECT_EQ(until.key, "stages[0].untill");
  EXPECT_EQ(until.line, 14u);
  expect_has(until.what, "unknown table; did you mean 'until'?");
  EXPECT_EQ(until.what.find("missing"), std::string::npos) << until.what;
  const auto generate = refuse("generat", replace(kBase, "[particles.generate]", "[particles.generat]"));
  EXPECT_EQ(generate.key, "particles.generat");
  EXPECT_EQ(generate.line, 6u);
  expect_has(generate.what, "unknown table; did you mean 'generate'?");
  const auto strain = refuse("strian", staged + "[stages.until.strian]\nvalue = 0.1\n");
  EXPECT_EQ(strain.key, "stages[0].until.strian");
  expect_has(strain.what, "unknown table; did you mean 'strain'?");
}

TEST(SceneTomlRefuses, WrongType) {
  const auto r = refuse("type", replace(kBase, "count = 50", "count = \"fifty\""));
  EXPECT_EQ(r.key, "particles.generate.count");
  expect_has(r.what, "must be an integer, got a string");
  const auto r2 = refuse("type2", replace(kBase, "count = 50", "count = 50.0"));
  expect_has(r2.what, "must be an integer, got a float");
  const auto r3 = refuse("type3", std::string(kBase) + "[gravity]\nacceleration_m_per_s2 = -9.81\n");
  EXPECT_EQ(r3.key, "gravity.acceleration_m_per_s2");
  expect_has(r3.what, "array of 2 numbers");
}

TEST(SceneTomlRefuses, OverlappingWalls) {
  const auto r = refuse("walls", std::string(kBase) +
                                     "[[walls]]\nname = \"bottom\"\np0_m = [0.0, 0.0]\np1_m = [0.1, 0.0]\n"
                                     "[[walls]]\nname = \"floor2\"\np0_m = [0.05, 0.0]\np1_m = [0.2, 0.0]\n");
  EXPECT_EQ(r.key, "walls[1]");
  EXPECT_EQ(r.line, 18u);
  expect_has(r.what, "overlaps");
  expect_has(r.what, "bottom");
}

TEST(SceneTomlRefuses, NaNAndInfinity) {
  const auto r = refuse("nan", replace(kBase, "tan_phi_mu = 0.3", "tan_phi_mu = nan"));
  EXPECT_EQ(r.key, "material.tan_phi_mu");
  expect_has(r.what, "finite");
  const auto r2 = refuse("inf", replace(kBase, "box_m = [0.0, 0.0, 0.1, 0.1]", "box_m = [0.0, 0.0, inf, 0.1]"));
  EXPECT_EQ(r2.key, "particles.generate.box_m[2]");
  expect_has(r2.what, "finite");
}

TEST(SceneTomlRefuses, RangeErrorsFromValidateNameTheTomlKeyAndLine) {
  const auto r = refuse("range", std::string(kBase) + "[damping]\nalpha = 1.5\n");
  EXPECT_EQ(r.key, "damping.alpha");
  EXPECT_EQ(r.line, 15u);
  expect_has(r.what, "[0, 1)");
  const auto r2 = refuse("range2", replace(kBase, "stiffness_kN_per_m = 5.0e4", "stiffness_kN_per_m = -5.0e4"));
  EXPECT_EQ(r2.key, "material.stiffness_kN_per_m");
  expect_has(r2.what, "> 0");
}

TEST(SceneTomlRefuses, SyntaxErrorWithLine) {
  const auto r = refuse("syntax", replace(kBase, "count = 50", "count = = 50"));
  EXPECT_EQ(r.line, 10u);
  expect_has(r.what, "TOML syntax error");
}

TEST(SceneTomlRefuses, SameQuantityInTwoUnits) {
  const auto r = refuse("twice", replace(kBase, "r_min_mm = 1.5", "r_min_mm = 1.5\nr_min_m = 0.0015"));
  expect_has(r.what, "also given as");
}

TEST(SceneTomlRefuses, UnknownEnumAndSnapshotField) {
  const auto r = refuse("enum", std::string(kBase) + "[bonds]\nmodel = \"DX\"\n");
  EXPECT_EQ(r.key, "bonds.model");
  expect_has(r.what, "DF, FF, DD");
  const auto r2 = refuse("snap", std::string(kBase) + "[output]\nsnapshot_fields = [\"x_m\", \"pressure\"]\nsnapshot_every_steps = 10\n");
  EXPECT_EQ(r2.key, "output.snapshot_fields");
  expect_has(r2.what, "pressure");
  expect_has(r2.what, "radius_m");
}

TEST(SceneTomlRefuses, ServoWallWithoutTarget) {
  const auto r = refuse("servo", std::string(kBase) + "[[walls]]\np0_m = [0.0, 0.0]\np1_m = [0.1, 0.0]\nmotion = \"servo\"\n");
  EXPECT_EQ(r.key, "walls[0].servo");
  expect_has(r.what, "missing key");
}

TEST(SceneTomlRefuses, MissingFileIsNamed) {
  try {
    (void)load_scene("/nonexistent/dir/scene.toml");
    FAIL();
  } catch (const SceneFileError& e) {
    expect_has(e.what(), "/nonexistent/dir/scene.toml");
  }
}

// --- wall loaded length -------------------------------------------------------------------

namespace {
// A box of four named walls around kBase's discs; `extra[i]` is added to wall i's table.
std::string box_scene(const std::vector<std::string>& extra) {
  const char* walls[4][3] = {{"bottom", "[-0.01, 0.0]", "[0.11, 0.0]"},
                             {"right", "[0.1, -0.01]", "[0.1, 0.11]"},
                             {"top", "[0.11, 0.1]", "[-0.01, 0.1]"},
                             {"left", "[0.0, 0.11]", "[0.0, -0.01]"}};
  std::string s = kBase;
  for (int i = 0; i < 4; ++i) {
    s += std::string("[[walls]]\nname = \"") + walls[i][0] + "\"\np0_m = " + walls[i][1] + "\np1_m = " + walls[i][2] + "\n";
    if (i < static_cast<int>(extra.size())) s += extra[i];
  }
  return s;
}
}  // namespace

TEST(SceneToml, WallLoadedLengthKeysReadAndRoundTrip) {
  const Scene s = parse_scene(box_scene({"loaded_length = \"opposite_walls\"\n", "loaded_length = [\"top\", \"bottom\"]\n",
                                         "loaded_length_mm = 50.0\n", ""}),
                              "box.toml");
  EXPECT_EQ(s.walls[0].loaded_length, LoadedLength::opposite_walls);
  EXPECT_TRUE(s.walls[0].opposite_walls[0].empty());
  EXPECT_EQ(s.walls[1].loaded_length, LoadedLength::opposite_walls);
  EXPECT_EQ(s.walls[1].opposite_walls[0], "top");
  EXPECT_EQ(s.walls[1].opposite_walls[1], "bottom");
  EXPECT_EQ(s.walls[2].loaded_length, LoadedLength::given);
  EXPECT_EQ(s.walls[2].loaded_length_m, 0.05);
  EXPECT_EQ(s.walls[3].loaded_length, LoadedLength::touching_discs);  // the default
  const std::string text = scene_to_toml(s);
  const Scene b = parse_scene(text, "roundtrip.toml");
  EXPECT_EQ(scene_to_toml(b), text);
  for (std::size_t w = 0; w < 4; ++w) {
    EXPECT_EQ(b.walls[w].loaded_length, s.walls[w].loaded_length);
    EXPECT_EQ(b.walls[w].opposite_walls, s.walls[w].opposite_walls);
    EXPECT_EQ(b.walls[w].loaded_length_m, s.walls[w].loaded_length_m);
  }
  // The example servo scene loads its box walls' stress over the opposite walls' distance.
  const Scene ex = load_scene(demla::test::data_path("scenes/servo_compression.toml"));
  for (const Wall& w : ex.walls) EXPECT_EQ(w.loaded_length, LoadedLength::opposite_walls) << w.name;
}

TEST(SceneTomlRefuses, BadWallLoadedLength) {
  const auto r = refuse("ll_both", box_scene({"loaded_length = \"opposite_walls\"\nloaded_length_m = 0.1\n"}));
  EXPECT_EQ(r.key, "walls[0].loaded_length");
  expect_has(r.what, "not both");
  const auto r2 = refuse("ll_value", box_scene({"loaded_length = \"segment\"\n"}));
  EXPECT_EQ(r2.key, "walls[0].loaded_length");
  expect_has(r2.what, "touching_discs");
  const auto r3 = refuse("ll_name", box_scene({"loaded_length = [\"left\", \"rihgt\"]\n"}));
  EXPECT_EQ(r3.key, "walls[0].loaded_length");
  EXPECT_EQ(r3.line, 18u);
  expect_has(r3.what, "no wall named 'rihgt'");
  const auto r4 = refuse("ll_parallel", box_scene({"loaded_length = [\"left\", \"top\"]\n"}));
  expect_has(r4.what, "'top' is not perpendicular");
  const auto r5 = refuse("ll_neg", box_scene({"", "", "loaded_length_m = -0.1\n"}));
  EXPECT_EQ(r5.key, "walls[2].loaded_length_m");
  expect_has(r5.what, "> 0");
  // Two walls only: "opposite_walls" has nothing to measure between.
  const auto r6 = refuse("ll_alone", std::string(kBase) + "[[walls]]\np0_m = [0.0, 0.0]\np1_m = [0.1, 0.0]\n"
                                                          "loaded_length = \"opposite_walls\"\n");
  EXPECT_EQ(r6.key, "walls[0].loaded_length");
  expect_has(r6.what, "needs exactly two walls perpendicular to this one, found 0");
}

// --- initial state --------------------------------------------------------------------------
// Given discs a run cannot start from are refused at load with the file, the disc ids and
// the reason, and `demla dem run` writes nothing for them. Before, each of these loaded and
// ran on (a disc centred on the floor left the domain at about 77 m/s).

namespace {

// Two discs of r = 5 mm above a floor wall, at the given centres.
std::string two_discs(const std::string& x, const std::string& y) {
  return "name = \"initial\"\n[material]\nstiffness_kN_per_m = 5.0e4\n[particles]\nx_m = " + x + "\ny_m = " + y +
         "\nradius_m = [0.005, 0.005]\n[stop]\nend_step = 10\n[[walls]]\nname = \"floor\"\np0_m = [0.0, 0.0]\n"
         "p1_m = [0.1, 0.0]\n";
}

int run_demla(const std::vector<std::string>& args, const fs::path& log) {
  return demla::test::run_demla_logged(args, log);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The command line refuses the scene too, before creating its output folder.
void expect_cli_refuses(const std::string& test, const std::string& text, const std::string& part) {
  const fs::path dir = scratch_dir(test + "_cli");
  std::ofstream(dir / "scene.toml") << text;
  const fs::path log = dir.parent_path() / (test + "_cli.log");
  const int rc = run_demla({"dem", "run", (dir / "scene.toml").string(), "--out", (dir / "out").string()}, log);
  const std::string said = read_text(log);
  EXPECT_NE(rc, 0) << said;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a refused scene must write nothing";
  EXPECT_EQ(files_in(dir), 1u);
  expect_has(said, (dir / "scene.toml").string());
  expect_has(said, part);
}

}  // namespace

TEST(SceneTomlRefuses, InitialOverlapAboveTheGuardLimit) {
  // Centres 4 mm apart: overlap 6 mm = 0.6 of the diameter, above the default limit 0.5.
  const std::string text = two_discs("[0.05, 0.054]", "[0.05, 0.05]");
  const auto r = refuse("init_overlap", text);
  EXPECT_EQ(r.key, "particles.x_m");
  expect_has(r.what, "discs 0 and 1 overlap by 0.6 of the smaller diameter");
  expect_has(r.what, "guards.max_overlap_over_diameter = 0.5");
  expect_cli_refuses("init_overlap", text, "discs 0 and 1 overlap");
  // Within a raised limit the same pair loads.
  EXPECT_NO_THROW(parse_scene(text + "[guards]\nmax_overlap_over_diameter = 0.7\n", "ok.toml"));
}

TEST(SceneTomlRefuses, InitialCoincidentCentres) {
  const std::string text = two_discs("[0.05, 0.05]", "[0.05, 0.05]") + "[guards]\nmax_overlap_over_diameter = 2.0\n";
  const auto r = refuse("init_coincident", text);
  expect_has(r.what, "discs 0 and 1 have coincident centres at (0.05, 0.05) m");
  expect_cli_refuses("init_coincident", text, "coincident centres");
}

TEST(SceneTomlRefuses, InitialDiscCentredOnAWall) {
  const std::string text = two_discs("[0.05, 0.02]", "[0.05, 0.0]");
  const auto r = refuse("init_on_wall", text);
  expect_has(r.what, "disc 1 at (0.02, 0) m is centred on wall 0 ('floor')");
  expect_cli_refuses("init_on_wall", text, "centred on wall 0");
}

TEST(SceneTomlRefuses, InitialDiscBehindAWall) {
  const std::string text = two_discs("[0.05, 0.02]", "[0.05, -0.0005]");
  const auto r = refuse("init_behind", text);
  expect_has(r.what, "disc 1 at (0.02, -0.0005) m is centred behind wall 0 ('floor'), 0.0005 m on the side without particles");
  expect_cli_refuses("init_behind", text, "centred behind wall 0");
  // From a particle file: the message names the file key; several problems are all counted.
  const fs::path dir = scratch_dir("init_behind_csv");
  std::ofstream(dir / "discs.csv") << "x_m, y_m, radius_m\n0.05,0.05,0.005\n0.02,-0.001,0.005\n0.08,-0.002,0.005\n";
  std::ofstream(dir / "scene.toml") << "[particles]\nfile = \"discs.csv\"\n[[walls]]\nname = \"floor\"\n"
                                       "p0_m = [0.0, 0.0]\np1_m = [0.1, 0.0]\n";
  try {
    (void)load_scene(dir / "scene.toml");
    ADD_FAILURE() << "discs behind the floor were accepted";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "particles.file");
    expect_has(e.what(), (dir / "scene.toml").string());
    expect_has(e.what(), "2 problems");
    expect_has(e.what(), "disc 1 at (0.02, -0.001) m is centred behind wall 0");
    expect_has(e.what(), "disc 2 at (0.08, -0.002) m is centred behind wall 0");
  }
  EXPECT_EQ(files_in(dir), 2u);
}

// --- generation messages --------------------------------------------------------------------

TEST(SceneTomlRefuses, HugeCountWithTheMemoryItWouldNeed) {
  // Was accepted, then ended in a bare std::bad_alloc when make_state drew the radii.
  const auto r = refuse("huge_count", replace(kBase, "count = 50", "count = 2000000000"));
  EXPECT_EQ(r.key, "particles.generate.count");
  expect_has(r.what, "would need about 1200 GB");
  expect_has(r.what, "of memory");
  // A porosity that implies as many discs (tiny radii in a large box) likewise.
  const auto r2 = refuse("huge_porosity", replace(replace(replace(kBase, "count = 50", "porosity = 0.5"), "r_min_mm = 1.5",
                                                                 "r_min_mm = 0.001"), "r_max_mm = 4.5", "r_max_mm = 0.002"));
  EXPECT_EQ(r2.key, "particles.generate.porosity");
  expect_has(r2.what, "implies about");
}

TEST(SceneTomlRefuses, GenerationFailureNamesTheFileTheKeyAndTheMethodInUse) {
  // Too dense for random placement at the expansion's placement radii: the message names the
  // file and expansion_factor, and does not suggest the method already in use.
  const std::string dense = replace(replace(kBase, "count = 50", "porosity = 0.2\nmethod = \"expansion\"\n"
                                                                 "expansion_factor = 0.97\nmax_attempts_per_disc = 50"),
                                    "tan_phi_mu = 0.3", "tan_phi_mu = 0.0");
  const fs::path dir = scratch_dir("gen_fail_cli");
  std::ofstream(dir / "scene.toml") << dense;
  const fs::path log = dir.parent_path() / "gen_fail_cli.log";
  const int rc = run_demla({"dem", "run", (dir / "scene.toml").string(), "--out", (dir / "out").string()}, log);
  const std::string said = read_text(log);
  EXPECT_NE(rc, 0) << said;
  EXPECT_FALSE(fs::exists(dir / "out"));
  expect_has(said, (dir / "scene.toml").string());
  expect_has(said, "particles.generate.expansion_factor");
  expect_has(said, "lower particles.generate.expansion_factor");
  EXPECT_EQ(said.find("use method"), std::string::npos) << said;
  // Random placement: names its key and suggests the expansion method.
  const std::string dense2 = replace(kBase, "count = 50", "porosity = 0.2\nmax_attempts_per_disc = 50");
  std::ofstream(dir / "scene.toml") << dense2;
  EXPECT_NE(run_demla({"dem", "run", (dir / "scene.toml").string(), "--out", (dir / "out").string()}, log), 0);
  const std::string said2 = read_text(log);
  expect_has(said2, (dir / "scene.toml").string());
  expect_has(said2, "particles.generate.porosity");
  expect_has(said2, "use method = \"expansion\"");
}

// A dt_s above the critical step is found once the discs and their contacts exist (after the
// load): the refusal names the file, line and column of the key, as every other refusal of a
// scene file does (scene_field_error), also at the command line (exit 2).
TEST(SceneTomlRefuses, DtAboveTheCriticalStepNamesFileLineAndColumn) {
  const fs::path dir = scratch_dir("dt_above");
  const fs::path file = dir / "scene.toml";
  std::ofstream(file) << kBase << "[time_step]\ndt_s = 1.0e-3\n";  // dt_s on line 15
  const Scene s = load_scene(file);
  std::string message;
  try {
    (void)make_state(s);
    ADD_FAILURE() << "dt_s = 1e-3 s accepted";
  } catch (const std::invalid_argument& e) {
    message = e.what();
  }
  const SceneFileError located = scene_field_error(file, message);
  EXPECT_EQ(located.key, "time_step.dt_s");
  EXPECT_EQ(located.line, 15u);
  EXPECT_GT(located.column, 0u);
  expect_has(located.what(), file.string() + ":15:" + std::to_string(located.column) + ": key 'time_step.dt_s': value 0.001 s is above the critical time step");
  // A message naming no field of the file is kept, after the file's name.
  EXPECT_EQ(std::string(scene_field_error(file, "no discs").what()), file.string() + ": no discs");

  const fs::path log = dir.parent_path() / "dt_above.log";
  EXPECT_EQ(run_demla({"dem", "run", file.string(), "--out", (dir / "out").string()}, log), 2);
  const std::string said = read_text(log);
  expect_has(said, "demla: error: " + file.string() + ":15:" + std::to_string(located.column) + ": key 'time_step.dt_s': ");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// --- renamed keys ------------------------------------------------------------------------

// The contact cohesion is c_mu in N per m everywhere: bonds.c_mu_N_per_m (and the stage
// actions bond_c_mu_N_per_m, set_c_mu_N_per_m). The names of the version before
// (bonds.cohesion_N, bond_cohesion_N, set_cohesion_N) still load to the same scene, each
// with a note naming its line; both names at once are refused.
TEST(SceneToml, RenamedCohesionKeysStillLoadWithANote) {
  const std::string stages = "[[stages]]\nname = \"a\"\nbond = true\n@BOND = 30.0\n[stages.until]\nsteps = 5\n"
                             "[[stages]]\nname = \"b\"\n@SET = 1.5\n[stages.until]\nsteps = 5\n";
  const auto scene_text = [&](const std::string& c_mu, const std::string& bond, const std::string& set) {
    std::string t = replace(kBase, "[stop]\nend_step = 10\n", "[bonds]\n" + c_mu + " = 40.0\n" + stages);
    t = replace(t, "@BOND", bond);
    return replace(t, "@SET", set);
  };
  std::vector<std::string> new_notes, old_notes;
  const Scene now = parse_scene(scene_text("c_mu_N_per_m", "bond_c_mu_N_per_m", "set_c_mu_N_per_m"), "new.toml", {},
                                &new_notes);
  const Scene old = parse_scene(scene_text("cohesion_N", "bond_cohesion_N", "set_cohesion_N"), "old.toml", {},
                                &old_notes);
  EXPECT_TRUE(new_notes.empty());
  ASSERT_TRUE(now.bonds && old.bonds);
  EXPECT_EQ(now.bonds->c_mu_N_per_m, 40.0);
  EXPECT_EQ(old.bonds->c_mu_N_per_m, 40.0);
  EXPECT_EQ(old.stages[0].actions.bond_c_mu_N_per_m, 30.0);
  EXPECT_EQ(old.stages[1].actions.set_c_mu_N_per_m, 1.5);
  EXPECT_EQ(scene_to_toml(old), scene_to_toml(now));  // the same scene, written under the new names
  ASSERT_EQ(old_notes.size(), 3u);
  expect_has(old_notes[0], "old.toml:13:");
  expect_has(old_notes[0], "key 'bonds.cohesion_N' is now 'bonds.c_mu_N_per_m'");
  expect_has(old_notes[1], "bond_cohesion_N' is now");
  expect_has(old_notes[2], "set_cohesion_N' is now");
  // An old kN value is 1000 N per m.
  const Scene kn = parse_scene(replace(kBase, "[stop]", "[bonds]\ncohesion_kN = 0.04\n[stop]"), "kn.toml");
  EXPECT_EQ(kn.bonds->c_mu_N_per_m, 40.0);
  const Refusal both = refuse("RenamedCohesionKeysStillLoadWithANote",
                              replace(kBase, "[stop]", "[bonds]\nc_mu_N_per_m = 40.0\ncohesion_N = 40.0\n[stop]"));
  expect_has(both.what, "the same quantity is also given as 'bonds.c_mu_N_per_m'");
  EXPECT_EQ(both.key, "bonds.cohesion_N");
}
