// The tension test's record (tension_record.hpp): writer against reader, the refusals, the
// record of a test as the calibration reads it back, the command that tells it from a
// biaxial record.
#include "demla/experiments/tension_record.hpp"

#include <gtest/gtest.h>

#include <string>

#include "demla/experiments/biaxial_record.hpp"
#include "demla/experiments/calibration_fit.hpp"
#include "demla/experiments/record.hpp"
#include "demla/dem/text_files.hpp"
#include "demla_test/scratch.hpp"

using namespace demla::dem;

namespace {
TensionTestRecord full_record() {
  TensionTestRecord r;
  r.specimen = {0.2, 2, 10.0};
  r.tan_phi_mu = 0.3;
  r.c_mu_N_per_m = 400.0;
  r.t_mu_N_per_m = 1333.3;
  r.mean_diameter_m = 6.0e-3;
  r.bonds_formed = 3021;
  r.isotropic_reached = true;
  r.sigma_t_kPa = 101.5;
  r.strain_at_peak = 2.5e-4;
  r.peaked = true;
  r.message = "peak passed";
  r.steps = 12345;
  r.wall_time_s = 9.5;
  r.calibration = "paper";
  r.cohesion_kPa = 112.0;
  r.tension_over_cohesion = 101.5 / 112.0;
  return r;
}
}  // namespace

TEST(TensionTestRecord, WriterAndReaderAgreeAndNullsStayNull) {
  const TensionTestRecord r = full_record();
  EXPECT_EQ(read_tension_record(tension_record_text(r), "t.json"), r);
  TensionTestRecord u = r;
  u.cohesion_kPa.reset();
  u.tension_over_cohesion.reset();
  const std::string text = tension_record_text(u);
  EXPECT_NE(text.find("\"cohesion_kPa\": null"), std::string::npos) << text;
  EXPECT_EQ(read_tension_record(text, "t.json"), u);
}

TEST(TensionTestRecord, RefusesAnotherCommandOrAMissingKeyNamingIt) {
  std::string text = tension_record_text(full_record());
  EXPECT_TRUE(is_tension_record_text(text));
  EXPECT_FALSE(is_tension_record_text(biaxial_record_text(BiaxialRecord{})));
  EXPECT_FALSE(is_tension_record_text("not json"));
  EXPECT_THROW(read_tension_record(biaxial_record_text(BiaxialRecord{}), "b.json"), RecordError);
  const std::size_t at = text.find("\"sigma_t_kPa\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 13, "\"sigma_kPa\"");
  try {
    read_tension_record(text, "t.json");
    FAIL() << "read a record without sigma_t_kPa";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_t_kPa"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t.json"), std::string::npos) << e.what();
  }
}

// A folder of results read once, each file by its command: biaxial tests and tension tests.
TEST(TensionTestRecord, SweepResultsTellTensionFromBiaxialRecords) {
  const auto dir = demla::test::scratch_dir("tension_record", "results");
  BiaxialRecord b;
  b.micro.tan_phi_mu = 0.3;
  b.specimen.seed = 3;
  write_text_atomically(dir / "a.json", biaxial_record_text(b));
  write_text_atomically(dir / "b.json", tension_record_text(full_record()));
  const calibration::SweepResults r = calibration::load_sweep_results({dir / "a.json", dir / "b.json"});
  ASSERT_EQ(r.tests.size(), 1u);
  EXPECT_EQ(r.tests[0].record, b);
  ASSERT_EQ(r.tension.size(), 1u);
  EXPECT_EQ(r.tension[0].seed, 2);
  EXPECT_EQ(r.tension[0].sigma_t_kPa, 101.5);
  EXPECT_TRUE(r.tension[0].peaked);
  EXPECT_EQ(r.tension[0].file, (dir / "b.json").string());
}
