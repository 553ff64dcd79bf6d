#include "limbnav/io/yaml_reader.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "limbnav/util/error.h"

namespace limbnav {
namespace {

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kText =
    "name: test\n"
    "orbit:\n"
    "  jacobi: 3.09\n"
    "  steps: 865\n"
    "  bad: abc\n"
    "  negative: -5\n"
    "list: [1, 2.5, 3]\n";

TEST(YamlNode, ReadsTypedValues) {
  const YamlNode root = YamlNode::Parse(kText, "s.yaml");
  const YamlNode orbit = root.Child("orbit");
  EXPECT_DOUBLE_EQ(orbit.GetDouble("jacobi"), 3.09);
  EXPECT_EQ(orbit.GetInt("steps"), 865);
  EXPECT_EQ(root.GetString("name"), "test");
  EXPECT_EQ(root.GetDoubleList("list"), (std::vector<double>{1, 2.5, 3}));
  EXPECT_DOUBLE_EQ(orbit.GetDouble("absent", 7.0), 7.0);
}

// Seeds are 64-bit: the largest value reads back, a sign or an overflow is
// refused with the field's name.
TEST(YamlNode, ReadsSeedsUpTo64Bits) {
  const YamlNode root = YamlNode::Parse(
      "a: 18446744073709551615\nb: 2618544536077692770\nc: -1\n"
      "d: 18446744073709551616\ne: 1.5\n",
      "seeds.yaml");
  EXPECT_EQ(root.GetUint64("a"), 18446744073709551615ULL);
  EXPECT_EQ(root.GetUint64("b"), 2618544536077692770ULL);
  EXPECT_EQ(root.GetUint64("absent", 7), 7U);
  for (const char* key : {"c", "d", "e"}) {
    EXPECT_NE(ErrorOf([&] {
                root.GetUint64(key);
              }).find(std::string(key) + ": expected an integer from 0"),
              std::string::npos)
        << key;
  }
}

TEST(YamlNode, ErrorsNameFileLineAndField) {
  const YamlNode root = YamlNode::Parse(kText, "s.yaml");
  const YamlNode orbit = root.Child("orbit");
  EXPECT_EQ(ErrorOf([&] { orbit.GetDouble("bad"); }),
            "s.yaml:5: orbit.bad: expected a number, got 'abc'");
  EXPECT_EQ(ErrorOf([&] { orbit.GetPositive("negative"); }),
            "s.yaml:6: orbit.negative: must be positive, got -5");
  EXPECT_NE(ErrorOf([&] {
              orbit.GetDouble("missing");
            }).find("orbit.missing: missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { root.Child("name"); }).find("expected a mapping"),
            std::string::npos);
}

// A NUL byte ends yaml-cpp's document early (what follows it would be
// ignored): the file is refused, naming its line. Names and paths hold no
// control character and no space at either end: such a value is refused with
// the field's name, and the same value without it reads back.
TEST(YamlNode, NulBytesAndControlCharactersAreRefused) {
  const std::string nul =
      std::string("a: 1\npath: a/b.dat ") + '\0' + "\nb: 2\n";
  EXPECT_NE(ErrorOf([&] {
              YamlNode::Parse(nul, "s.yaml");
            }).find("s.yaml:2: a NUL byte (byte 19)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              YamlNode::Parse("p: \"a\tb\"\n", "s.yaml").GetString("p");
            }).find("p: control character (byte 9) at position 1"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              YamlNode::Parse("p: \"a/b \"\n", "s.yaml").GetString("p");
            }).find("p: a space at the start or end of 'a/b '"),
            std::string::npos);
  EXPECT_EQ(YamlNode::Parse("path: \"a/b.dat\"\n", "s.yaml").GetString("path"),
            "a/b.dat");
}

// A unit quaternion written with 17 digits reads back bit for bit, and its
// text is the same after a second write and read (normalising on every read
// moved the last digit; fuzz_scenario found it). A norm off by 1e-8 is
// normalised; one off by 1e-2 is refused.
TEST(YamlNode, UnitQuaternionsRoundTripBitForBit) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  auto text_of = [](const Eigen::Quaterniond& q) {
    char buf[160];
    std::snprintf(buf,
                  sizeof buf,
                  "q: [%.17g, %.17g, %.17g, %.17g]\n",
                  q.w(),
                  q.x(),
                  q.y(),
                  q.z());
    return std::string(buf);
  };
  for (int i = 0; i < 2000; ++i) {
    const double w = normal(rng), x = normal(rng), y = normal(rng),
                 z = normal(rng);
    const Eigen::Quaterniond q = Eigen::Quaterniond(w, x, y, z).normalized();
    const std::string first = text_of(q);
    const Eigen::Quaterniond read =
        YamlNode::Parse(first, "s.yaml").GetUnitQuaternion("q");
    ASSERT_EQ(read.coeffs(), q.coeffs()) << first;
    ASSERT_EQ(text_of(read), first);
  }
  const Eigen::Quaterniond off =
      YamlNode::Parse("q: [1.00000001, 0, 0, 0]\n", "s.yaml")
          .GetUnitQuaternion("q");
  EXPECT_NEAR(off.norm(), 1.0, 1e-15);
  EXPECT_NE(ErrorOf([] {
              YamlNode::Parse("q: [1.01, 0, 0, 0]\n", "s.yaml")
                  .GetUnitQuaternion("q");
            }).find("q: not a unit quaternion (norm 1.01)"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf([] {
        YamlNode::Parse("q: [1, 0, 0]\n", "s.yaml").GetUnitQuaternion("q");
      }).find("expected 4 numbers [w, x, y, z], got 3"),
      std::string::npos);
}

TEST(YamlNode, UnknownKeyIsReported) {
  const YamlNode root = YamlNode::Parse("a: 1\nb: 2\n", "s.yaml");
  root.GetInt("a");
  EXPECT_EQ(ErrorOf([&] { root.RequireAllKeysUsed(); }),
            "s.yaml:2: b: unknown key (misspelt or unsupported)");
  root.GetInt("b");
  EXPECT_NO_THROW(root.RequireAllKeysUsed());
}

TEST(YamlNode, SyntaxErrorNamesLine) {
  EXPECT_NE(ErrorOf([] {
              YamlNode::Parse("a: [1, 2\nb: 3\n", "x.yaml");
            }).find("x.yaml:"),
            std::string::npos);
}

}  // namespace
}  // namespace limbnav
