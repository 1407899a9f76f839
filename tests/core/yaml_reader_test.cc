#include "core/yaml_reader.h"

#include <gmock/gmock.h>

#include "core/error.h"
#include "core/scene.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/error_of.h"

namespace povscan {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

using test::ErrorOf;

struct Params {
  double speed{50};
  int count{3};
  std::string mode{"a"};
  Eigen::Vector3d v{0, 0, 0};
};

Params Load(const std::string& text) {
  const YamlNode root = LoadYamlString(text, "test.yaml");
  Params p;
  YamlMap m(root);
  m.Get("speed", &p.speed, Positive());
  m.Get("count", &p.count, Between(1, 10));
  m.GetChoice("mode", &p.mode, {"a", "b"});
  m.Get("v", &p.v);
  m.Finish();
  return p;
}

TEST(YamlReaderTest, DefaultsAndValues) {
  const Params d = Load("{}");
  EXPECT_EQ(d.speed, 50);
  EXPECT_EQ(d.count, 3);
  const Params p = Load("speed: 2.5\ncount: 7\nmode: b\nv: [1, 2, 3]\n");
  EXPECT_EQ(p.speed, 2.5);
  EXPECT_EQ(p.count, 7);
  EXPECT_EQ(p.mode, "b");
  EXPECT_EQ(p.v, Eigen::Vector3d(1, 2, 3));
}

TEST(YamlReaderTest, AKeyWithNoValueIsAnErrorNotTheDefault) {
  // `count:` with nothing after it is YAML's null; reading it as absent would silently give the
  // default to a value the user meant to write.
  for (const char* text : {"speed: 1\ncount:\n", "{count: }", "count: ~\n", "count: null\n"}) {
    const std::string msg = ErrorOf([&] { Load(text); });
    EXPECT_THAT(msg,
                AllOf(HasSubstr("test.yaml:"), HasSubstr("key 'count'"), HasSubstr("has no value")))
        << text;
  }
  const YamlNode root = LoadYamlString("speed:\n", "test.yaml");
  YamlMap m(root);
  EXPECT_THAT(ErrorOf([&] { m.Need("speed"); }), HasSubstr("has no value"));
}

TEST(YamlReaderTest, UnknownKeyNamesFileLineAndKey) {
  const std::string msg = ErrorOf([] { Load("speed: 1\nsped: 2\n"); });
  EXPECT_THAT(msg,
              AllOf(HasSubstr("test.yaml:2"), HasSubstr("unknown key 'sped'"), HasSubstr("speed")));
}

TEST(YamlReaderTest, ADuplicateKeyIsAnErrorNotTheFirstValue) {
  // yaml-cpp keeps both pairs and a lookup finds the first: `speed: 10` then `speed: 20` read 10.
  EXPECT_EQ(ErrorOf([] { Load("speed: 10\ncount: 2\nspeed: 20\n"); }),
            "test.yaml:3 key 'speed': duplicate key 'speed' (first at line 1); give each key once");
  EXPECT_THAT(ErrorOf([] { Load("{speed: 1, \"speed\": 2}"); }),
              HasSubstr("test.yaml:1 key 'speed': duplicate key 'speed'"));
  // The same key in two maps is no duplicate.
  EXPECT_NO_THROW(LoadYamlString("a: {k: 1}\nb: {k: 2}\nc: [{k: 1}, {k: 2}]\n"));
}

TEST(YamlReaderTest, ADuplicateKeyInANestedMapIsAnErrorOnLoading) {
  // Refused when the file is read, whether or not a YamlMap ever reads that map.
  EXPECT_EQ(ErrorOf([] { LoadYamlString("scan:\n  speed: 10\n  speed: 20\n", "s.yaml"); }),
            "s.yaml:3 key 'scan.speed': duplicate key 'speed' (first at line 2); give each key "
            "once");
  EXPECT_THAT(ErrorOf([] {
                LoadYamlString("parts:\n  - box: {min: 1, max: 2}\n  - box: {min: 1, min: 2}\n",
                               "s.yaml");
              }),
              HasSubstr("s.yaml:3 key 'parts[1].box.min': duplicate key 'min' (first at line 3)"));
  EXPECT_THAT(ErrorOf([] { LoadYamlString("a: &x {k: 1, k: 2}\nb: *x\n", "s.yaml"); }),
              HasSubstr("s.yaml:1 key 'a.k': duplicate key 'k'"));
  // A node built without the loader's check is refused by YamlMap itself.
  const YamlNode raw(YAML::Load("speed: 1\nspeed: 2\n"), "raw.yaml", "scan");
  EXPECT_THAT(ErrorOf([&] { YamlMap m(raw); }),
              HasSubstr("raw.yaml:2 key 'scan.speed': duplicate key 'speed'"));
}

TEST(YamlReaderTest, TheDuplicateCheckWalksEachAliasedNodeOnce) {
  // 40 levels of 10 aliases: 10^40 paths through a few kB of text.
  std::string text = "l0: &l0 [1, 2]\n";
  for (int i = 1; i <= 40; ++i) {
    text += Str("l", i, ": &l", i, " [");
    for (int j = 0; j < 10; ++j) text += Str(j ? ", " : "", "*l", i - 1);
    text += "]\n";
  }
  EXPECT_NO_THROW(LoadYamlString(text + "top: {a: *l40, b: *l40}\n"));
  EXPECT_THAT(ErrorOf([&] { LoadYamlString(text + "top: {a: *l40, a: *l40}\n", "al.yaml"); }),
              HasSubstr("al.yaml:42 key 'top.a': duplicate key 'a'"));
}

TEST(YamlReaderTest, AKeyThatIsNoNameIsAnError) {
  // Found by the probe fuzz target: a tagged empty key, a list or a map as key reached yaml-cpp's
  // string conversion, which threw its own exception past every catch.
  for (const char* text :
       {"{ !a:b: [1, 2] }\n", "speed: 1\n? [a, b]\n: 2\n", "{ ? {a: 1} : 2 }\n"}) {
    const std::string msg = ErrorOf([&] { Load(text); });
    EXPECT_THAT(msg, HasSubstr("a key must be a plain name")) << text;
    EXPECT_THAT(msg, HasSubstr("test.yaml:")) << text;
  }
}

TEST(YamlReaderTest, OutOfRangeNamesValueAndExpectation) {
  const std::string msg = ErrorOf([] { Load("count: 1\nspeed: -4\n"); });
  EXPECT_THAT(msg,
              AllOf(HasSubstr("test.yaml:2"),
                    HasSubstr("'speed'"),
                    HasSubstr("-4"),
                    HasSubstr("a number > 0")));
  EXPECT_THAT(ErrorOf([] { Load("count: 11"); }), HasSubstr("[1, 10]"));
}

TEST(YamlReaderTest, WrongTypes) {
  EXPECT_THAT(ErrorOf([] { Load("speed: fast"); }), HasSubstr("'fast' is not a number"));
  EXPECT_THAT(ErrorOf([] { Load("count: 2.5"); }), HasSubstr("not a whole number"));
  EXPECT_THAT(ErrorOf([] { Load("v: [1, 2]"); }), HasSubstr("a list of 2; expected a list of 3"));
  EXPECT_THAT(ErrorOf([] { Load("speed: [1]"); }), HasSubstr("expected a number"));
  EXPECT_THAT(ErrorOf([] { Load("mode: c"); }), HasSubstr("'c' is not one of: a | b"));
  EXPECT_THAT(ErrorOf([] { Load("speed: .nan"); }), HasSubstr("not finite"));
}

TEST(YamlReaderTest, AWholeNumberTooLargeIsOutOfRangeNotAFraction) {
  auto read_int = [](const std::string& text) {
    int n = 0;
    YamlMap m(LoadYamlString(text, "test.yaml"));
    m.Get("count", &n);
    return n;
  };
  EXPECT_EQ(read_int("count: 2147483647"), 2147483647);
  EXPECT_EQ(ErrorOf([&] { read_int("count: 99999999999"); }),
            "test.yaml:1 key 'count': value '99999999999' is out of the representable range; "
            "expected a whole number in [-2147483648, 2147483647]");
  for (const char* v : {"count: -2147483649", "count: 1e16"})
    EXPECT_THAT(ErrorOf([&] { read_int(v); }),
                HasSubstr("is out of the representable range; expected a whole number in "
                          "[-2147483648, 2147483647]"))
        << v;
  // Past 2^53 - 1 a double would round it: 9007199254740993 would read as ...992.
  const auto as_int = [](const std::string& v) { return LoadYamlString(v, "n.yaml").AsInt(); };
  EXPECT_EQ(as_int("9007199254740991"), 9007199254740991LL);
  for (const char* v : {"9007199254740992", "99999999999999999", "1e300", "-1e16"})
    EXPECT_THAT(ErrorOf([&] { as_int(v); }),
                AllOf(HasSubstr("n.yaml:1: value '"),
                      HasSubstr("' is out of the representable range; expected a whole number in "
                                "[-9007199254740991, 9007199254740991]")))
        << v;
  EXPECT_THAT(ErrorOf([&] { read_int("count: 1.5"); }),
              HasSubstr("test.yaml:1 key 'count': value '1.5' is not a whole number"));
  EXPECT_THAT(ErrorOf([&] { read_int("count: abc"); }),
              HasSubstr("test.yaml:1 key 'count': value 'abc' is not a number"));
}

TEST(YamlReaderTest, DenormalsAreNumbersAndHugeValuesAreNotFinite) {
  // 5e-324 used to be "not a number" (strtod's underflow); the planners refuse it by size.
  EXPECT_EQ(Load("speed: 5e-324").speed, 5e-324);
  EXPECT_EQ(Load("speed: 0x1p-1074").speed, 5e-324);
  EXPECT_THAT(ErrorOf([] { Load("speed: 1e400"); }), HasSubstr("'1e400' is not finite"));
  EXPECT_THAT(ErrorOf([] { Load("speed: '3 '"); }), HasSubstr("not a number"));
}

TEST(YamlReaderTest, DeepNestingIsASyntaxErrorWithItsDepth) {
  const std::string deep = "a: " + std::string(3000, '[') + std::string(3000, ']');
  EXPECT_THAT(ErrorOf([&] { LoadYamlString(deep, "deep.yaml"); }),
              AllOf(HasSubstr("deep.yaml:1"), HasSubstr("nested more than")));
}

TEST(YamlReaderTest, AFileNameTooLongIsAnError) {
  // The throwing std::filesystem calls throw filesystem_error (ENAMETOOLONG) for this name.
  const std::string name = std::string(5000, 'x') + ".yaml";
  const std::string e = ErrorOf([&] { LoadYamlFile(name); });
  EXPECT_THAT(e, HasSubstr("no such file"));
  // The system's reason follows, so that the user is not told the file is missing.
  EXPECT_THAT(e, HasSubstr("(" + std::make_error_code(std::errc::filename_too_long).message()));
  // A file that is simply missing gets no reason appended.
  EXPECT_THAT(ErrorOf([] { LoadYamlFile("/nonexistent_povscan_dir/x.yaml"); }),
              testing::EndsWith("(or not a regular file)"));
}

TEST(YamlReaderTest, SyntaxErrorNamesLine) {
  EXPECT_THAT(ErrorOf([] { Load("speed: 1\n  - x: [\n"); }), HasSubstr("test.yaml:"));
}

TEST(YamlReaderTest, WorkpieceErrors) {
  auto load = [](const std::string& t) { LoadWorkpiece(LoadYamlString(t, "w.yaml")); };
  EXPECT_THAT(ErrorOf([&] { load("parts: [ { box: { min: [0,0,0], max: [1,1,-1] } } ]"); }),
              HasSubstr("box max must exceed min"));
  EXPECT_THAT(ErrorOf([&] { load("parts: [ { cone: { r: 1 } } ]"); }),
              HasSubstr("unknown part type 'cone'"));
  EXPECT_THAT(ErrorOf([&] { load("albedo: 1.5\nparts: []"); }), HasSubstr("'albedo'"));
  EXPECT_THAT(ErrorOf([&] { load("albedo: 0.5"); }), HasSubstr("missing required key 'parts'"));
  EXPECT_THAT(ErrorOf([&] { load("parts: [ { sphere: { center: [0,0,0], radius: 0 } } ]"); }),
              HasSubstr("parts[0].sphere.radius"));
  EXPECT_THAT(ErrorOf([&] { load("parts: [ { mesh: { file: nowhere.stl } } ]"); }),
              AllOf(HasSubstr("parts[0].mesh.file"), HasSubstr("nowhere.stl")));
  // Outside the modelled world (+-1 km): the ground truth's float ray casts would overflow.
  EXPECT_THAT(ErrorOf([&] { load("parts: [ { box: { min: [0,0,0], max: [1,1,1e300] } } ]"); }),
              AllOf(HasSubstr("parts[0].box.max"), HasSubstr("outside the modelled world")));
  EXPECT_THAT(ErrorOf([&] { load("parts: [ { sphere: { center: [0,0,0], radius: 2e6 } } ]"); }),
              HasSubstr("parts[0].sphere.radius"));
  EXPECT_THAT(ErrorOf([&] {
                load("parts: [ { cylinder: { from: [0,0,0], to: [0,0,-1e7], radius: 1 } } ]");
              }),
              HasSubstr("parts[0].cylinder.to"));
}

TEST(YamlReaderTest, PoseIsZyzDegrees) {
  const RigidTransform X = ReadPose(LoadYamlString("{ xyz: [1, 2, 3], ypr: [90, 0, 0] }"));
  EXPECT_TRUE(test::CompareMatrices(X * Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 3, 3), 1e-12));
}

}  // namespace
}  // namespace povscan
