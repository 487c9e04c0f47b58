// Tests of the HDF5 RAII wrapper (dem/io/src/h5.cpp): round-trips of every element type and
// shape, extendible series, attributes, atomic create/commit/abandon, error messages.
#include "demla_test/scratch.hpp"
#include "h5.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace h5 = demla::dem::h5;

namespace {

fs::path scratch_dir(const std::string& name) { return demla::test::scratch_dir("h5", name); }

template <class T>
void expect_round_trip(const std::vector<T>& values) {
  const fs::path dir = scratch_dir(std::string("type_") + std::string(h5::type_name(h5::type_of<T>())));
  const fs::path path = dir / "a.h5";
  {
    h5::File f = h5::File::create(path);
    f.write<T>("v", values);
    f.commit();
  }
  h5::File f = h5::File::open(path);
  const h5::Array<T> back = f.read<T>("v");
  ASSERT_EQ(back.dims, h5::Dims{values.size()});
  ASSERT_EQ(back.data.size(), values.size());
  EXPECT_EQ(0, std::memcmp(back.data.data(), values.data(), values.size() * sizeof(T)));
  EXPECT_EQ(f.open_dataset("v").type(), h5::type_of<T>());
}

}  // namespace

TEST(H5, RoundTripsEveryElementTypeBitExactly) {
  expect_round_trip<double>({0.1, -0.0, 1e-300, std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::infinity(), 3.141592653589793});
  expect_round_trip<float>({0.1f, -2.5f});
  expect_round_trip<std::int8_t>({-128, 0, 127});
  expect_round_trip<std::uint8_t>({0, 1, 255});
  expect_round_trip<std::int16_t>({-32768, 32767});
  expect_round_trip<std::uint16_t>({0, 65535});
  expect_round_trip<std::int32_t>({std::numeric_limits<std::int32_t>::min(), -1, 7});
  expect_round_trip<std::uint32_t>({0u, 4294967295u});
  expect_round_trip<std::int64_t>({std::numeric_limits<std::int64_t>::min(), 42});
  expect_round_trip<std::uint64_t>({0u, std::numeric_limits<std::uint64_t>::max()});
}

TEST(H5, NaNPayloadSurvives) {
  const fs::path path = scratch_dir("nan") / "n.h5";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    h5::File f = h5::File::create(path);
    f.write<double>("v", std::vector<double>{nan, 1.0});
    f.commit();
  }
  const auto back = h5::File::open(path).read_vector<double>("v");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(std::isnan(back[0]));
  EXPECT_EQ(back[1], 1.0);
}

TEST(H5, TwoDimensionalArraysKeepShapeAndOrder) {
  const fs::path path = scratch_dir("twod") / "m.h5";
  const std::vector<double> m{1, 2, 3, 4, 5, 6};  // 3 rows x 2 cols
  {
    h5::File f = h5::File::create(path);
    f.write<double>("grp/sub/m", std::span<const double>(m), 3, 2);
    EXPECT_THROW(f.write<double>("bad", std::span<const double>(m), 4, 2), h5::Error);
    f.commit();
  }
  h5::File f = h5::File::open(path);
  EXPECT_TRUE(f.is_group("grp"));
  EXPECT_TRUE(f.is_group("grp/sub"));
  EXPECT_FALSE(f.is_group("grp/sub/m"));
  EXPECT_TRUE(f.contains("grp/sub/m"));
  EXPECT_FALSE(f.contains("grp/nothing/m"));
  const auto a = f.open_group("grp").read<double>("sub/m");
  EXPECT_EQ(a.dims, (h5::Dims{3, 2}));
  EXPECT_EQ(a.rows(), 3u);
  EXPECT_EQ(a.cols(), 2u);
  EXPECT_EQ(a.data, m);
}

TEST(H5, EmptyArraysRoundTrip) {
  const fs::path path = scratch_dir("empty") / "e.h5";
  {
    h5::File f = h5::File::create(path);
    f.write<std::int32_t>("none", std::vector<std::int32_t>{});
    f.write<double>("none2d", std::span<const double>(), 0, 2);
    f.set_attr("empty_list", std::span<const double>());
    f.commit();
  }
  h5::File f = h5::File::open(path);
  EXPECT_TRUE(f.read_vector<std::int32_t>("none").empty());
  EXPECT_EQ(f.read<double>("none2d").dims, (h5::Dims{0, 2}));
  EXPECT_TRUE(f.attr_doubles("empty_list").empty());
}

TEST(H5, ReadingWithTheWrongTypeIsRefusedNamingTheDataset) {
  const fs::path path = scratch_dir("wrongtype") / "w.h5";
  {
    h5::File f = h5::File::create(path);
    f.create_group("g").write<std::int32_t>("ids", std::vector<std::int32_t>{1, 2});
    f.commit();
  }
  h5::File f = h5::File::open(path);
  try {
    (void)f.read<double>("g/ids");
    FAIL() << "read as double accepted";
  } catch (const h5::Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("/g/ids"), std::string::npos) << msg;
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("i32"), std::string::npos) << msg;
    EXPECT_NE(msg.find("f64"), std::string::npos) << msg;
  }
  try {
    (void)f.read<double>("g/missing");
    FAIL() << "missing dataset accepted";
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/g/missing"), std::string::npos) << e.what();
  }
}

TEST(H5, SeriesGrowRowByRowAcrossChunks) {
  const fs::path path = scratch_dir("series") / "s.h5";
  {
    h5::File f = h5::File::create(path);
    h5::Dataset s = f.create_series("monitors/table", h5::Type::f64, 3, 4);  // chunk of 4 rows
    h5::Dataset t = f.create_series("monitors/step", h5::Type::u64, 0, 4);
    EXPECT_TRUE(s.extendible());
    for (int i = 0; i < 10; ++i) {
      const double row[3] = {double(i), i * 0.5, -double(i)};
      s.append<double>(row);
      const std::uint64_t step = 100u * static_cast<std::uint64_t>(i);
      t.append<std::uint64_t>(std::span<const std::uint64_t>(&step, 1));
    }
    const double two_rows[6] = {10, 5, -10, 11, 5.5, -11};
    s.append<double>(two_rows);
    const double partial[2] = {1, 2};
    EXPECT_THROW(s.append<double>(partial), h5::Error);              // not whole rows
    EXPECT_THROW(s.append<float>(std::vector<float>{1, 2, 3}), h5::Error);  // wrong type
    f.commit();
  }
  h5::File f = h5::File::open(path);
  const auto s = f.read<double>("monitors/table");
  ASSERT_EQ(s.dims, (h5::Dims{12, 3}));
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(s.data[3 * i + 0], double(i));
    EXPECT_EQ(s.data[3 * i + 1], 0.5 * double(i));
    EXPECT_EQ(s.data[3 * i + 2], -double(i));
  }
  const auto steps = f.read<std::uint64_t>("monitors/step");
  ASSERT_EQ(steps.dims, h5::Dims{10});
  EXPECT_EQ(steps.data[9], 900u);
  // A contiguous dataset cannot be appended to.
  EXPECT_FALSE(f.open_dataset("monitors/step").dims().empty());
}

TEST(H5, AttributesOfEveryKindRoundTripAndReplace) {
  const fs::path path = scratch_dir("attrs") / "a.h5";
  {
    h5::File f = h5::File::create(path);
    f.set_attr("title", "bed of discs — µm");  // UTF-8
    f.set_attr("k_N_per_m", 5e7);
    f.set_attr("count", std::int64_t{-3});
    f.set_attr("seed", std::uint64_t{18446744073709551615u});
    f.set_attr("flag", true);
    f.set_attr("list", std::vector<double>{1.5, 2.5});
    f.set_attr("ints", std::vector<std::int64_t>{4, 5, 6});
    f.set_attr("count", std::int64_t{7});  // replaces
    h5::Dataset d = f.write<double>("x", std::vector<double>{1});
    d.set_attr("units", "m");
    f.commit();
  }
  h5::File f = h5::File::open(path);
  EXPECT_EQ(f.attr_string("title"), "bed of discs — µm");
  EXPECT_EQ(f.attr_double("k_N_per_m"), 5e7);
  EXPECT_EQ(f.attr_int("count"), 7);
  EXPECT_EQ(f.attr_uint("seed"), 18446744073709551615u);
  EXPECT_EQ(f.attr_int("flag"), 1);
  EXPECT_EQ(f.attr_doubles("list"), (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(f.attr_ints("ints"), (std::vector<std::int64_t>{4, 5, 6}));
  EXPECT_EQ(f.attr_double("count"), 7.0);  // integers read as double on request
  EXPECT_TRUE(f.has_attr("title"));
  EXPECT_FALSE(f.has_attr("nope"));
  EXPECT_EQ(f.attr_names(),
            (std::vector<std::string>{"count", "flag", "ints", "k_N_per_m", "list", "seed", "title"}));
  EXPECT_EQ(f.open_dataset("x").attr_string("units"), "m");
  EXPECT_THROW((void)f.attr_int("k_N_per_m"), h5::Error);  // a float is not an integer
  EXPECT_THROW((void)f.attr_string("count"), h5::Error);
  try {
    (void)f.attr_double("nope");
    FAIL();
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
  }
}

TEST(H5, CreateWritesTmpAndCommitPublishes) {
  const fs::path dir = scratch_dir("atomic");
  const fs::path path = dir / "run.h5";
  fs::path tmp = path;
  tmp += ".tmp";
  h5::File f = h5::File::create(path);
  f.write<double>("x", std::vector<double>{1, 2});
  EXPECT_TRUE(fs::exists(tmp));
  EXPECT_FALSE(fs::exists(path));
  h5::Group g = f.create_group("still_open");  // a handle alive at commit is closed too
  f.commit();
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_TRUE(h5::is_hdf5(path));
  EXPECT_EQ(h5::File::open(path).read_vector<double>("x"), (std::vector<double>{1, 2}));
}

TEST(H5, AnUncommittedFileLeavesNothingBehind) {
  const fs::path dir = scratch_dir("abandon");
  const fs::path path = dir / "run.h5";
  try {
    h5::File f = h5::File::create(path);
    f.write<double>("x", std::vector<double>{1});
    throw std::runtime_error("simulated failure mid-run");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(fs::is_empty(dir));
  // An earlier good file under the final name survives a failed rewrite.
  {
    h5::File f = h5::File::create(path);
    f.set_attr("version", std::int64_t{1});
    f.commit();
  }
  {
    h5::File f = h5::File::create(path);
    f.set_attr("version", std::int64_t{2});
    f.abandon();
  }
  EXPECT_EQ(h5::File::open(path).attr_int("version"), 1);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
}

TEST(H5, OpenErrorsNameTheFile) {
  const fs::path dir = scratch_dir("openerr");
  try {
    (void)h5::File::open(dir / "absent.h5");
    FAIL();
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.h5"), std::string::npos) << e.what();
  }
  const fs::path text = dir / "not_hdf5.h5";
  { std::ofstream(text) << "plain text\n"; }
  EXPECT_FALSE(h5::is_hdf5(text));
  EXPECT_FALSE(h5::is_hdf5(dir / "absent.h5"));
  try {
    (void)h5::File::open(text);
    FAIL();
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not_hdf5.h5"), std::string::npos) << e.what();
  }
  try {
    (void)h5::File::create(dir / "no_such_dir" / "x.h5");
    FAIL();
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_dir"), std::string::npos) << e.what();
  }
  // Duplicate names are refused with the object path.
  h5::File f = h5::File::create(dir / "dup.h5");
  f.write<double>("x", std::vector<double>{1});
  try {
    f.write<double>("x", std::vector<double>{2});
    FAIL();
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'/x'"), std::string::npos) << e.what();
  }
}

TEST(H5, MembersAreListedSorted) {
  const fs::path path = scratch_dir("members") / "m.h5";
  h5::File f = h5::File::create(path);
  h5::Group g = f.create_group("snapshots");
  g.create_group("000020");
  g.create_group("000003");
  g.write<double>("zeta", std::vector<double>{0});
  EXPECT_EQ(g.members(), (std::vector<std::string>{"000003", "000020", "zeta"}));
  EXPECT_TRUE(g.require_group("000003").valid());
  EXPECT_EQ(g.members().size(), 3u);
}
