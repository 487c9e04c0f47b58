// The files of one biaxial test (dem/experiments/src/biaxial_record.cpp): the record's writer
// and reader against each other (every key, null for what is not finite or not given), its
// schema (another version refused naming it, none read as the first), the keys named when
// missing; the series and the snapshot read back what was written.
#include "demla/experiments/biaxial_record.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "demla_test/files.hpp"
#include "demla_test/scratch.hpp"

using namespace demla::dem;

namespace {

// A record with a distinct value in every key (none at its default).
BiaxialRecord full_record() {
  BiaxialRecord r;
  r.micro = {0.3, 125.5, "FF", 80.0, 5.0e7, 0.07, true, 2.5e-6};
  r.specimen = {1081, 0.1612, 0.2, 1.5e-3, 4.5e-3, 7, 123456, true, 8.5e-4, 101.25};
  r.isotropic = {true, 4200, 0.0123, "equilibrium after 4200 steps", 0.198, 0.199};
  r.loading = {"reached_stop", "", true, 98765, 0.456, 51, 1234, 0.2, 0.1};
  r.failure = {350.25, 120.125, 0.0456, 0.0123, 20.05, false, 17, 0.083};
  r.quasi_static = {7.2e-4, 1e-3, 5.1e-3, 0.21, 1e-2, 4.0e-3, 3.5e-3, 0.02, true, "I max 7.2e-4: quasi-static"};
  r.steps = 226421;
  r.wall_time_s = 3.75;
  return r;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string message_of(const std::string& text, const std::string& source) {
  try {
    (void)read_biaxial_record(text, source);
  } catch (const RecordError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no RecordError";
  return {};
}

TEST(BiaxialRecord, WriteThenReadGivesTheSameRecord) {
  const BiaxialRecord r = full_record();
  const std::string text = biaxial_record_text(r);
  EXPECT_NE(text.find("\"schema\": \"demla.biaxial/1\""), std::string::npos) << text;
  EXPECT_EQ(read_biaxial_record(text, "r.json"), r);
  // A time step not given is null, and reads back as not given.
  BiaxialRecord no_dt = r;
  no_dt.micro.dt_s.reset();
  const std::string t2 = biaxial_record_text(no_dt);
  EXPECT_NE(t2.find("\"dt_s\": null"), std::string::npos);
  EXPECT_EQ(read_biaxial_record(t2, "r.json"), no_dt);
  // Through a file.
  const auto dir = demla::test::scratch_dir("biaxial_record", "file");
  std::ofstream(dir / "r.json") << text;
  EXPECT_EQ(load_biaxial_record(dir / "r.json"), r);
}

TEST(BiaxialRecord, ANumberThatIsNotFiniteIsNullAndReadsAsNaN) {
  BiaxialRecord r = full_record();
  r.failure.phi_deg = std::numeric_limits<double>::quiet_NaN();
  const std::string text = biaxial_record_text(r);
  EXPECT_NE(text.find("\"phi_deg\": null"), std::string::npos) << text;
  EXPECT_TRUE(std::isnan(read_biaxial_record(text, "r.json").failure.phi_deg));
}

TEST(BiaxialRecord, AnotherSchemaIsRefusedNamingItAndNoneIsTheFirst) {
  const std::string text = biaxial_record_text(full_record());
  const std::string m = message_of(replaced(text, "demla.biaxial/1", "demla.biaxial/2"), "dir/r.json");
  EXPECT_NE(m.find("dir/r.json"), std::string::npos) << m;
  EXPECT_NE(m.find("'demla.biaxial/2'"), std::string::npos) << m;
  EXPECT_NE(m.find("'demla.biaxial/1'"), std::string::npos) << m;
  // A record written before the schema key (the same keys) reads as version 1.
  EXPECT_EQ(read_biaxial_record(replaced(text, "\"schema\": \"demla.biaxial/1\",", ""), "old.json"), full_record());
}

TEST(BiaxialRecord, AMissingOrMistypedKeyIsNamedWithTheSource) {
  const std::string text = biaxial_record_text(full_record());
  std::string m = message_of(replaced(text, "\"t_kPa\": 120.125", "\"t_kPa_\": 120.125"), "a.json");
  EXPECT_NE(m.find("a.json"), std::string::npos) << m;
  EXPECT_NE(m.find("key 'failure.t_kPa' missing"), std::string::npos) << m;
  m = message_of(replaced(text, "\"discs\": 1081", "\"discs\": \"many\""), "a.json");
  EXPECT_NE(m.find("key 'specimen.discs'"), std::string::npos) << m;
  m = message_of(replaced(text, "\"command\": \"biaxial\"", "\"command\": \"calibrate\""), "a.json");
  EXPECT_NE(m.find("key 'command'"), std::string::npos) << m;
  m = message_of("{\"not\": \"a record\"}", "x.json");
  EXPECT_NE(m.find("x.json"), std::string::npos) << m;
  m = message_of("not json", "y.json");
  EXPECT_NE(m.find("y.json"), std::string::npos) << m;
}

TEST(BiaxialRecord, TheSeriesReadsBackWhatWasWritten) {
  BiaxialResult l;
  for (int k = 0; k < 3; ++k) {
    BiaxialReadout r;
    r.step = 100u * static_cast<unsigned>(k);
    r.ed = 0.1 / 3.0 * k;
    r.ev = -1e-3 * k;
    r.s_Pa = 1e5 + 1234.5678 * k;
    r.t_Pa = 3.3333e4 * k;
    r.max_overlap_over_diameter = 1.0 / (45.0 + k);
    r.bonds_intact = 10u - static_cast<unsigned>(k);
    r.bonds_broken_tension = static_cast<unsigned>(k);
    r.bonds_broken_shear = 2u * static_cast<unsigned>(k);
    l.series.push_back(r);
  }
  const auto dir = demla::test::scratch_dir("biaxial_record", "series");
  std::ofstream(dir / "series.csv") << biaxial_series_csv(l);
  const BiaxialSeries s = load_biaxial_series(dir / "series.csv");
  ASSERT_EQ(s.ed.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(s.ed[k], l.series[k].ed);
    EXPECT_EQ(s.ev[k], l.series[k].ev);
    EXPECT_EQ(s.s_kPa[k], l.series[k].s_Pa / 1e3);
    EXPECT_EQ(s.t_kPa[k], l.series[k].t_Pa / 1e3);
    EXPECT_EQ(s.overlap[k], l.series[k].max_overlap_over_diameter);
    EXPECT_EQ(s.intact[k], l.series[k].bonds_intact);
    EXPECT_EQ(s.tension[k], l.series[k].bonds_broken_tension);
    EXPECT_EQ(s.shear[k], l.series[k].bonds_broken_shear);
  }
  std::ofstream(dir / "short.csv") << "ed,ev\n0,0\n";
  EXPECT_THROW((void)load_biaxial_series(dir / "short.csv"), RecordError);
}

TEST(BiaxialRecord, TheSnapshotReadsItsDiscsAndBonds) {
  const auto dir = demla::test::scratch_dir("biaxial_record", "snapshot");
  std::ofstream(dir / "s.csv") << "# demla biaxial: discs and bonds at the peak of t\n"
                                  "kind,id,x_m,y_m,r_m,id_j,x_j_m,y_j_m,state\n"
                                  "disc,0,0.01,0.02,0.003,,,,\n"
                                  "disc,1,0.016,0.02,0.003,,,,\n"
                                  "bond,0,0.01,0.02,0.003,1,0.016,0.02,intact\n"
                                  "bond,1,0.016,0.02,0.003,0,0.01,0.02,tension\n"
                                  "bond,0,0.01,0.02,0.003,1,0.016,0.021,shear\n";
  const BiaxialSnapshot s = load_biaxial_snapshot(dir / "s.csv");
  ASSERT_EQ(s.discs.size(), 2u);
  EXPECT_EQ(s.discs[1].x_m, 0.016);
  EXPECT_EQ(s.discs[1].r_m, 0.003);
  ASSERT_EQ(s.bonds.size(), 3u);
  EXPECT_EQ(s.bonds[0].state, BondState::intact);
  EXPECT_EQ(s.bonds[1].state, BondState::broken_tension);
  EXPECT_EQ(s.bonds[2].state, BondState::broken_shear);
  EXPECT_EQ(s.bonds[2].y_j_m, 0.021);
  std::ofstream(dir / "bad.csv") << "disc,0,0.01,0.02,0.003,,,,\nbond,0,0.01,0.02,0.003,1,0.016,0.02,glued\n";
  try {
    (void)load_biaxial_snapshot(dir / "bad.csv");
    ADD_FAILURE() << "no RecordError";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv, line 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("glued"), std::string::npos) << e.what();
  }
}

}  // namespace

// --out DIR: the record, the series and the figure scripts; every file written is one a new
// run removes first.
TEST(BiaxialRecord, TheOutputFolderHoldsTheRecordSeriesAndFigureScripts) {
  const BiaxialRecord record = full_record();
  const std::string text = biaxial_record_text(record);
  BiaxialResult l;
  BiaxialReadout r;
  r.step = 100;
  r.ed = 0.01;
  r.t_Pa = 2.5e4;
  l.series.push_back(r);
  const auto dir = demla::test::scratch_dir("biaxial_record", "outputs");
  EXPECT_EQ(write_biaxial_outputs(dir, text, record, l), "biaxial_render.gp");
  using demla::test::slurp;
  EXPECT_EQ(slurp(dir / "biaxial.json"), text);
  EXPECT_EQ(read_biaxial_record(slurp(dir / "biaxial.json"), "biaxial.json"), record);
  EXPECT_EQ(slurp(dir / "series.csv"), biaxial_series_csv(l));
  EXPECT_TRUE(std::filesystem::exists(dir / "biaxial.gp"));
  std::vector<std::string> listed;
  for (const char* f : biaxial_output_files()) listed.emplace_back(f);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_NE(std::find(listed.begin(), listed.end(), e.path().filename().string()), listed.end()) << e.path();
}

// The contact cohesion's key is c_mu_N_per_m; a record of the version before (cohesion_N)
// reads the same.
TEST(BiaxialRecord, ARecordWithTheOldCohesionKeyReadsTheSame) {
  const std::string text = biaxial_record_text(full_record());
  ASSERT_NE(text.find("\"c_mu_N_per_m\""), std::string::npos) << text;
  EXPECT_EQ(read_biaxial_record(replaced(text, "\"c_mu_N_per_m\"", "\"cohesion_N\""), "old.json"), full_record());
}
