// Tests of the experiment reader: a complete experiment file and its measured curve land in the
// right fields in SI units, and every validation rule of the TOML file and of the CSV produces a
// message that names the file, line (and column), key and value and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "calibration/experiment.hpp"

#include "test_support.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using test::bad;
using test::BadInput;
using test::error_of;
using test::line_of;
using test::replaced;
using test::TempDir;

// Every key, most with a value other than its default.
constexpr std::string_view kQuasiStatic = R"(# a three-point bending test
[experiment]
name = "bend-07"
kind = "quasi_static"
weight = 2.5
species = "Picea abies"
moisture_content = 0.85
notes = "knot near mid-span"

[stem]
length = 1.2
base_diameter = 0.045
top_diameter = 0.035
density = 950

[setup]
span = 1.0
support_radius = 0.015
load_position = 0.4
nose_radius = 0.02
rate = 0.0001

[data]
file = "curve.csv"
)";

constexpr std::string_view kImpact = R"([experiment]
name = "drop-03"
kind = "impact"
weight = 0.5
species = "Pinus sylvestris"
moisture_content = 1.1
notes = "second drop"

[stem]
length = 1.5
diameter = 0.05
density = 880

[setup]
span = 1.2
support_radius = 0.02
load_position = 0.45
impactor_mass = 12.5
impactor_shape = "cylinder"
impactor_radius = 0.025
impactor_length = 0.2
drop_height = 0.8

[data]
file = "curve.csv"
)";

// Good for both kinds: every column.
constexpr std::string_view kCurve = R"(# drop 3, logged at 10 kHz
time [ms], displacement [mm], force [kN]
0, 0, 0

0.1, 0.25, 1.5
0.2, 12.5, 3
)";

std::string removed(std::string_view text, std::string_view line) { return replaced(text, line, ""); }

// ---------------------------------------------------------------------------------------------
// Valid experiments

TEST(Experiment, QuasiStaticReadsEveryField) {
  const TempDir dir;
  const std::string csv = dir.write("curve.csv", kCurve);
  const std::string file = dir.file("bend.toml");
  const ExperimentSpec e = parse_experiment(std::string(kQuasiStatic), file);
  EXPECT_EQ(e.file, file);
  EXPECT_EQ(e.where.file, file);
  EXPECT_EQ(e.name, "bend-07");
  EXPECT_EQ(e.kind, ExperimentKind::QuasiStatic);
  EXPECT_EQ(e.weight, 2.5);
  EXPECT_EQ(e.species, "Picea abies");
  EXPECT_EQ(e.moisture_content, 0.85);
  EXPECT_EQ(e.notes, "knot near mid-span");
  EXPECT_EQ(e.length, 1.2);
  EXPECT_FALSE(e.diameter);
  EXPECT_EQ(e.base_diameter, 0.045);
  EXPECT_EQ(e.top_diameter, 0.035);
  EXPECT_DOUBLE_EQ(e.mean_diameter(), 0.04);
  EXPECT_EQ(e.density, 950.0);
  EXPECT_EQ(e.span, 1.0);
  EXPECT_EQ(e.support_radius, 0.015);
  EXPECT_EQ(e.load_position, 0.4);
  EXPECT_EQ(e.nose_radius, 0.02);
  EXPECT_EQ(e.rate, 0.0001);
  // The impact fields keep their defaults.
  EXPECT_EQ(e.impactor_mass, 0.0);
  EXPECT_EQ(e.impactor_length, 0.0);
  EXPECT_FALSE(e.drop_height);
  EXPECT_FALSE(e.impact_velocity);
  // The curve, in SI units.
  EXPECT_EQ(e.curve.file, csv);
  ASSERT_EQ(e.curve.size(), 3U);
  EXPECT_EQ(e.curve.time, (std::vector<double>{0.0, 0.0001, 0.0002}));
  EXPECT_EQ(e.curve.displacement, (std::vector<double>{0.0, 0.00025, 0.0125}));
  EXPECT_EQ(e.curve.force, (std::vector<double>{0.0, 1500.0, 3000.0}));
}

TEST(Experiment, ImpactReadsEveryField) {
  const TempDir dir;
  dir.write("curve.csv", kCurve);
  const ExperimentSpec e = parse_experiment(std::string(kImpact), dir.file("drop.toml"));
  EXPECT_EQ(e.name, "drop-03");
  EXPECT_EQ(e.kind, ExperimentKind::Impact);
  EXPECT_EQ(e.weight, 0.5);
  EXPECT_EQ(e.species, "Pinus sylvestris");
  EXPECT_EQ(e.moisture_content, 1.1);
  EXPECT_EQ(e.notes, "second drop");
  EXPECT_EQ(e.length, 1.5);
  EXPECT_EQ(e.diameter, 0.05);
  EXPECT_FALSE(e.base_diameter);
  EXPECT_FALSE(e.top_diameter);
  EXPECT_EQ(e.mean_diameter(), 0.05);
  EXPECT_EQ(e.density, 880.0);
  EXPECT_EQ(e.span, 1.2);
  EXPECT_EQ(e.support_radius, 0.02);
  EXPECT_EQ(e.load_position, 0.45);
  EXPECT_EQ(e.impactor_mass, 12.5);
  EXPECT_EQ(e.impactor_shape, ImpactorShape::Cylinder);
  EXPECT_EQ(e.impactor_radius, 0.025);
  EXPECT_EQ(e.impactor_length, 0.2);
  EXPECT_EQ(e.drop_height, 0.8);
  EXPECT_FALSE(e.impact_velocity);
  EXPECT_EQ(e.nose_radius, 0.0);
  EXPECT_EQ(e.rate, 0.0);
  EXPECT_EQ(e.curve.force, (std::vector<double>{0.0, 1500.0, 3000.0}));
}

TEST(Experiment, QuasiStaticDefaults) {
  const TempDir dir;
  dir.write("curve.csv", "displacement [mm], force [kN]\n0, 0\n1, 0.5\n");
  const ExperimentSpec e = parse_experiment(R"([experiment]
kind = "quasi_static"
[stem]
length = 1
diameter = 0.04
[setup]
span = 0.8
support_radius = 0.01
nose_radius = 0.015
rate = 1e-4
[data]
file = "curve.csv"
)",
                                            dir.file("run_12.toml"));
  EXPECT_EQ(e.name, "run_12");  // the file name without folder and extension
  EXPECT_EQ(e.weight, 1.0);
  EXPECT_EQ(e.species, "");
  EXPECT_FALSE(e.moisture_content);
  EXPECT_EQ(e.notes, "");
  EXPECT_EQ(e.density, 900.0);
  EXPECT_EQ(e.load_position, 0.5);
  EXPECT_TRUE(e.curve.time.empty());  // optional column, absent
  EXPECT_EQ(e.curve.displacement, (std::vector<double>{0.0, 0.001}));
  EXPECT_EQ(e.curve.force, (std::vector<double>{0.0, 500.0}));
}

TEST(Experiment, ImpactDefaults) {
  const TempDir dir;
  dir.write("curve.csv", "time [ms], force [kN]\n0, 0\n1, 0.5\n");
  const std::string minimal = R"([experiment]
kind = "impact"
[stem]
length = 1
base_diameter = 0.05
top_diameter = 0.03
[setup]
span = 0.8
support_radius = 0.01
impactor_mass = 5
impactor_radius = 0.02
impact_velocity = 3.5
[data]
file = "curve.csv"
)";
  const ExperimentSpec e = parse_experiment(minimal, dir.file("drop.toml"));
  EXPECT_EQ(e.impactor_shape, ImpactorShape::Cylinder);
  EXPECT_DOUBLE_EQ(e.impactor_length, 3 * 0.04);  // 3 mean diameters of the stem
  EXPECT_FALSE(e.drop_height);
  EXPECT_EQ(e.impact_velocity, 3.5);
  EXPECT_TRUE(e.curve.displacement.empty());
  EXPECT_EQ(e.curve.time, (std::vector<double>{0.0, 0.001}));

  const ExperimentSpec sphere = parse_experiment(
      replaced(minimal, "impactor_radius", "impactor_shape = \"sphere\"\nimpactor_radius"),
      dir.file("drop.toml"));
  EXPECT_EQ(sphere.impactor_shape, ImpactorShape::Sphere);
  EXPECT_EQ(sphere.impactor_length, 0.0);  // a sphere has none

  const ExperimentSpec dropped = parse_experiment(
      replaced(minimal, "impact_velocity = 3.5", "drop_height = 0"), dir.file("drop.toml"));
  EXPECT_EQ(dropped.drop_height, 0.0);  // >= 0
  EXPECT_FALSE(dropped.impact_velocity);
}

// The names of experiment.kind, as the file writes them and calibration.json prints them.
TEST(Experiment, KindNamesAreTheFilesKeywords) {
  EXPECT_EQ(kind_name(ExperimentKind::QuasiStatic), "quasi_static");
  EXPECT_EQ(kind_name(ExperimentKind::Impact), "impact");
  EXPECT_EQ(value_of(kExperimentKindNames, "impact"), ExperimentKind::Impact);
  EXPECT_EQ(value_of(kImpactorShapeNames, "sphere"), ImpactorShape::Sphere);
  EXPECT_EQ(name_of(kImpactorShapeNames, ImpactorShape::Cylinder), "cylinder");
}

// ---------------------------------------------------------------------------------------------
// Files: data.file is relative to the experiment file's folder.

TEST(ExperimentFile, CsvIsFoundNextToTheExperimentFile) {
  const TempDir dir;
  const std::string toml =
      dir.write("tests/bend.toml", replaced(kQuasiStatic, "\"curve.csv\"", "\"data/run 7.csv\""));
  const std::string csv = dir.write("tests/data/run 7.csv", kCurve);
  const ExperimentSpec e = parse_experiment_file(toml);
  EXPECT_EQ(e.file, toml);
  EXPECT_EQ(e.curve.file, csv);
  EXPECT_EQ(e.curve.size(), 3U);
}

TEST(ExperimentFile, AbsoluteCsvPathIsTakenAsIs) {
  const TempDir dir;
  const std::string csv = dir.write("elsewhere/curve.csv", kCurve);
  const std::string toml =
      dir.write("exp/drop.toml", replaced(kImpact, "\"curve.csv\"", "\"" + csv + "\""));
  EXPECT_EQ(parse_experiment_file(toml).curve.file, csv);
}

TEST(ExperimentFile, MissingCsvNamesTheKeyThePathAndTheReason) {
  const TempDir dir;
  const std::string text = replaced(kQuasiStatic, "\"curve.csv\"", "\"curves/nope.csv\"");
  const std::string toml = dir.write("bend.toml", text);
  const InputError e = error_of([&] { parse_experiment_file(toml); });
  const std::string tried = dir.file("curves/nope.csv");
  EXPECT_EQ(e.where().file, toml);
  EXPECT_EQ(e.where().line, line_of(text, "file ="));
  EXPECT_EQ(e.key(), "data.file");
  EXPECT_THAT(e.what(), StartsWith(toml + ":" + std::to_string(line_of(text, "file =")) + ":"));
  EXPECT_THAT(e.what(), HasSubstr("key 'data.file': cannot read CSV file '" + tried + "'"));
  EXPECT_THAT(e.what(), HasSubstr("No such file or directory"));
}

// A path of any length is quoted with its first 200 bytes at most (twice other text: users may
// well have long paths), found by the fuzz test.
TEST(ExperimentFile, AVeryLongCsvPathIsQuotedShortened) {
  const std::string text = replaced(kQuasiStatic, "\"curve.csv\"", "\"" + std::string(5000, 'p') + "\"");
  const InputError e = error_of([&] { parse_experiment(text, "bend.toml"); });
  const std::string message = e.what();
  EXPECT_THAT(message, HasSubstr("key 'data.file': cannot read CSV file '" + std::string(200, 'p') + "...': "));
  EXPECT_LT(message.size(), 300u) << message;
}

TEST(ExperimentFile, CsvThatIsAFolderIsRejected) {
  const TempDir dir;
  const std::string toml = dir.write("bend.toml", replaced(kQuasiStatic, "\"curve.csv\"", "\".\""));
  const InputError e = error_of([&] { parse_experiment_file(toml); });
  EXPECT_EQ(e.key(), "data.file");
  EXPECT_THAT(e.what(), HasSubstr("it is a directory, expected a CSV file"));
}

TEST(ExperimentFile, ErrorsInTheCsvNameTheCsvFileAndLine) {
  const TempDir dir;
  const std::string csv = dir.write("curve.csv", replaced(kCurve, "0.2, 12.5, 3", "0.2, 12.5, x"));
  const std::string toml = dir.write("bend.toml", kQuasiStatic);
  const InputError e = error_of([&] { parse_experiment_file(toml); });
  EXPECT_EQ(e.where().file, csv);
  EXPECT_EQ(e.where().line, 6);
  EXPECT_THAT(e.what(),
              StartsWith(csv + ":6:12: key 'force [kN]': got \"x\", expected a number [kN]"));
}

TEST(ExperimentFile, MissingExperimentFile) {
  const TempDir dir;
  const std::string path = dir.file("nope.toml");
  const InputError e = error_of([&] { parse_experiment_file(path); });
  EXPECT_EQ(e.where().file, path);
  EXPECT_THAT(e.what(), HasSubstr("cannot read experiment file '" + path + "'"));
  EXPECT_THAT(e.what(), HasSubstr("No such file"));
  EXPECT_THROW(parse_experiment_file(""), InputError);
}

TEST(ExperimentFile, ReadCurveCsv) {
  const TempDir dir;
  const std::string csv = dir.write("c.csv", kCurve);
  const MeasuredCurve c = read_curve_csv(csv, ExperimentKind::Impact);
  EXPECT_EQ(c.file, csv);
  EXPECT_EQ(c.time.size(), 3U);
  const InputError e =
      error_of([&] { read_curve_csv(dir.file("none.csv"), ExperimentKind::Impact); });
  EXPECT_THAT(e.what(), HasSubstr("cannot read CSV file '" + dir.file("none.csv") + "'"));
}

// ---------------------------------------------------------------------------------------------
// Units

struct UnitCase {
  std::string column;
  std::string unit;
  std::optional<double> factor;
};

void PrintTo(const UnitCase& c, std::ostream* os) { *os << c.column << " [" << c.unit << "]"; }

class SiFactor : public ::testing::TestWithParam<UnitCase> {};

TEST_P(SiFactor, IsThePowerOfTen) {
  const UnitCase& c = GetParam();
  EXPECT_EQ(si_factor(c.column, c.unit), c.factor);
}

INSTANTIATE_TEST_SUITE_P(
    Experiment, SiFactor,
    ::testing::Values(
        UnitCase{"time", "s", 1.0}, UnitCase{"time", "ms", 1e-3}, UnitCase{"time", "us", 1e-6},
        UnitCase{"time", "\u00B5s", 1e-6}, UnitCase{"time", "\u03BCs", 1e-6},
        UnitCase{"displacement", "m", 1.0}, UnitCase{"displacement", "cm", 1e-2},
        UnitCase{"displacement", "mm", 1e-3}, UnitCase{"displacement", "um", 1e-6},
        UnitCase{"displacement", "\u00B5m", 1e-6}, UnitCase{"force", "N", 1.0},
        UnitCase{"force", "kN", 1e3}, UnitCase{"force", "MN", 1e6},
        // Not known (units are case-sensitive: mN is not MN)
        UnitCase{"force", "mN", std::nullopt}, UnitCase{"force", "kn", std::nullopt},
        UnitCase{"force", "m", std::nullopt}, UnitCase{"time", "min", std::nullopt},
        UnitCase{"time", "S", std::nullopt}, UnitCase{"displacement", "in", std::nullopt},
        UnitCase{"displacement", "", std::nullopt}, UnitCase{"pressure", "Pa", std::nullopt}));

// One value in one column, converted: the result is the double nearest to the SI value.
struct ConversionCase {
  std::string header;
  std::string cell;
  double si;
};

void PrintTo(const ConversionCase& c, std::ostream* os) { *os << c.cell << " " << c.header; }

class Conversion : public ::testing::TestWithParam<ConversionCase> {};

TEST_P(Conversion, IsExact) {
  const ConversionCase& c = GetParam();
  // The column under test replaces its SI namesake; the first row is all zeros.
  std::string header = "time [s], displacement [m], force [N]";
  const std::string name = c.header.substr(0, c.header.find(' '));
  std::string row = "1, 1, 1";
  if (name == "time") {
    header.replace(0, 8, c.header);
    row = c.cell + ", 1, 1";
  } else if (name == "displacement") {
    header.replace(10, 16, c.header);
    row = "1, " + c.cell + ", 1";
  } else {
    header.replace(28, 9, c.header);
    row = "1, 1, " + c.cell;
  }
  const MeasuredCurve curve =
      parse_curve_csv(header + "\n0, 0, 0\n" + row + "\n", "c.csv", ExperimentKind::QuasiStatic);
  ASSERT_EQ(curve.size(), 2U);
  const std::vector<double>& column = name == "time"           ? curve.time
                                      : name == "displacement" ? curve.displacement
                                                               : curve.force;
  EXPECT_EQ(column[1], c.si);
}

INSTANTIATE_TEST_SUITE_P(Experiment, Conversion,
                         ::testing::Values(ConversionCase{"time [s]", "2", 2.0},
                                           ConversionCase{"time [ms]", "2", 0.002},
                                           ConversionCase{"time [ms]", "0.1", 0.0001},
                                           ConversionCase{"time [us]", "250", 0.00025},
                                           ConversionCase{"time [\u00B5s]", "250", 0.00025},
                                           ConversionCase{"time [\u03BCs]", "7.5", 7.5e-6},
                                           ConversionCase{"displacement [m]", "0.3", 0.3},
                                           ConversionCase{"displacement [cm]", "1.5", 0.015},
                                           ConversionCase{"displacement [mm]", "12.5", 0.0125},
                                           ConversionCase{"displacement [mm]", "0.1", 0.0001},
                                           ConversionCase{"displacement [mm]", "-2.5E+1", -0.025},
                                           ConversionCase{"displacement [mm]", "+4", 0.004},
                                           ConversionCase{"displacement [um]", "12.5", 12.5e-6},
                                           ConversionCase{"displacement [\u00B5m]", "3", 3e-6},
                                           ConversionCase{"force [N]", "3", 3.0},
                                           ConversionCase{"force [kN]", "3", 3000.0},
                                           ConversionCase{"force [kN]", "1.5e-3", 1.5},
                                           ConversionCase{"force [kN]", "0.0012", 1.2},
                                           ConversionCase{"force [MN]", "0.5", 500000.0},
                                           ConversionCase{"force [kN]", "0e99999999999", 0.0}));

// ---------------------------------------------------------------------------------------------
// CSV layout

TEST(CurveCsv, CommentsBlankLinesSpacesAndAnyColumnOrder) {
  const MeasuredCurve c = parse_curve_csv(
      "\xEF\xBB\xBF# exported by the test machine\r\n"
      "\r\n"
      "  force [kN] ,\tdisplacement[mm]\r\n"
      "# preload\r\n"
      "  0.5 ,\t0 \r\n"
      "   \r\n"
      "1,2",
      "c.csv", ExperimentKind::QuasiStatic);
  EXPECT_EQ(c.file, "c.csv");
  EXPECT_EQ(c.force, (std::vector<double>{500.0, 1000.0}));
  EXPECT_EQ(c.displacement, (std::vector<double>{0.0, 0.002}));
  EXPECT_TRUE(c.time.empty());
}

// Issue 16 §4: column names in any case (units keep theirs: [MN] is mega, not milli).
TEST(CurveCsv, ColumnNamesAreReadInAnyCase) {
  const MeasuredCurve c = parse_curve_csv("Time [ms], DISPLACEMENT [mm], Force [MN]\n0, 0, 0\n1, 2, 0.5\n",
                                          "c.csv", ExperimentKind::QuasiStatic);
  EXPECT_EQ(c.time, (std::vector<double>{0.0, 0.001}));
  EXPECT_EQ(c.displacement, (std::vector<double>{0.0, 0.002}));
  EXPECT_EQ(c.force, (std::vector<double>{0.0, 500000.0}));
  EXPECT_EQ(si_factor("Force", "kN"), std::optional<double>(1000.0));
  EXPECT_EQ(si_factor("force", "KN"), std::nullopt);
}

// A cell of a damaged file is quoted with its first 100 bytes at most.
TEST(CurveCsv, AVeryLongCellIsQuotedShortened) {
  const std::string huge = "9" + std::string(5000, '9');  // beyond the range of a double
  const InputError e = error_of([&] {
    parse_curve_csv("displacement [mm], force [N]\n0, 0\n1, " + huge + "\n", "c.csv",
                    ExperimentKind::QuasiStatic);
  });
  const std::string message = e.what();
  EXPECT_THAT(message, HasSubstr("c.csv:3:4: key 'force [N]': got " + std::string(100, '9') +
                                 "..., expected a number [N] within the range of a double"));
  EXPECT_LT(message.size(), 250u) << message;
}

TEST(CurveCsv, TimeIsCheckedInQuasiStaticCurvesToo) {
  EXPECT_THROW(parse_curve_csv("time [s], displacement [m], force [N]\n1, 0, 0\n1, 1, 1\n", "c.csv",
                               ExperimentKind::QuasiStatic),
               InputError);
}

// ---------------------------------------------------------------------------------------------
// Invalid experiment files: one case per rule. `line` is where the message must point: the
// offending value, or for a missing key the table that should hold it.

std::vector<BadInput> bad_experiments() {
  const std::string qs(kQuasiStatic);
  const std::string im(kImpact);
  const std::string sphere = replaced(im, "\"cylinder\"", "\"sphere\"");
  return {
      // Structure
      bad("UnknownSectionSuggested", replaced(qs, "[setup]", "[set_up]"),
          {"key 'set_up'", "unknown key 'set_up'; did you mean 'setup'?"}, "[set_up]"),
      bad("UnknownSectionListsValid", qs + "[plots]\nx = 1\n",
          {"key 'plots'", "unknown key 'plots'; valid keys here: experiment, stem, setup, data"},
          "[plots]"),
      bad("SectionNotATable",
          "data = \"curve.csv\"\n" + removed(qs, "[data]\nfile = \"curve.csv\"\n"),
          {"key 'data'", "got a string \"curve.csv\", expected a table [data]"}, "data ="),
      bad("MissingExperimentSection",
          removed(qs,
                  "[experiment]\nname = \"bend-07\"\nkind = \"quasi_static\"\nweight = 2.5\n"
                  "species = \"Picea abies\"\nmoisture_content = 0.85\n"
                  "notes = \"knot near mid-span\"\n"),
          {"key 'experiment'", "missing required section [experiment] (with at least 'kind')"},
          "# a three-point"),
      bad("MissingDataSection", removed(qs, "[data]\nfile = \"curve.csv\"\n"),
          {"key 'data'",
           "missing required section [data] (with 'file', the CSV of the measured "
           "curve)"},
          "# a three-point"),
      bad("MissingSetupSection",
          removed(qs,
                  "[setup]\nspan = 1.0\nsupport_radius = 0.015\nload_position = 0.4\n"
                  "nose_radius = 0.02\nrate = 0.0001\n"),
          {"key 'setup'",
           "missing required section [setup] (with 'span', 'support_radius', "
           "'nose_radius' and 'rate')"},
          "# a three-point"),
      bad("TomlSyntaxError", replaced(qs, "span = 1.0", "span = = 1.0"), {"TOML syntax error"},
          "span ="),
      // [experiment]
      bad("UnknownExperimentKey", replaced(qs, "species =", "specie ="),
          {"key 'experiment.specie'", "unknown key 'specie'; did you mean 'species'?"}, "specie"),
      bad("MissingKind", removed(qs, "kind = \"quasi_static\"\n"),
          {"key 'experiment.kind'",
           "missing required key 'kind', expected one of \"quasi_static\", \"impact\""},
          "[experiment]"),
      bad("UnknownKindSuggested", replaced(qs, "\"quasi_static\"", "\"quasistatic\""),
          {"key 'experiment.kind'",
           "got \"quasistatic\", expected one of \"quasi_static\", \"impact\"; did you mean "
           "\"quasi_static\"?"},
          "kind ="),
      bad("KindNotAString", replaced(qs, "\"quasi_static\"", "1"),
          {"key 'experiment.kind'", "got 1, expected one of \"quasi_static\", \"impact\""},
          "kind ="),
      bad("EmptyName", replaced(qs, "\"bend-07\"", "\"\""),
          {"key 'experiment.name'", "got an empty string, expected a non-empty experiment name"},
          "name ="),
      bad("WeightZero", replaced(qs, "weight = 2.5", "weight = 0"),
          {"key 'experiment.weight'", "got 0, expected a number > 0"}, "weight ="),
      bad("WeightNotANumber", replaced(qs, "weight = 2.5", "weight = \"high\""),
          {"key 'experiment.weight'", "got a string \"high\", expected a number > 0"}, "weight ="),
      bad("MoistureNegative", replaced(qs, "moisture_content = 0.85", "moisture_content = -0.1"),
          {"key 'experiment.moisture_content'", "got -0.1, expected a number >= 0"}, "moisture"),
      bad("MoistureNan", replaced(qs, "moisture_content = 0.85", "moisture_content = nan"),
          {"key 'experiment.moisture_content'", "got nan, expected a finite number"}, "moisture"),
      bad("SpeciesNotAString", replaced(qs, "\"Picea abies\"", "3"),
          {"key 'experiment.species'", "got 3, expected a string"}, "species ="),
      bad("NotesNotAString", replaced(qs, "\"knot near mid-span\"", "[1]"),
          {"key 'experiment.notes'", "got an array [1], expected a string"}, "notes ="),
      // [stem]
      bad("UnknownStemKeySuggested", replaced(qs, "density = 950", "densty = 950"),
          {"key 'stem.densty'", "did you mean 'density'?"}, "densty"),
      bad("UnknownStemKeyListsValid", replaced(qs, "density = 950", "colour = 950"),
          {"key 'stem.colour'",
           "valid keys here: length, diameter, base_diameter, top_diameter, density"},
          "colour"),
      bad("MissingLength", removed(qs, "length = 1.2\n"),
          {"key 'stem.length'", "missing required key 'length' [m], expected a number > 0"},
          "[stem]"),
      bad("NegativeLength", replaced(qs, "length = 1.2", "length = -1.2"),
          {"key 'stem.length'", "got -1.2, expected a number > 0 [m]"}, "length ="),
      bad("LengthWithUnitText", replaced(qs, "length = 1.2", "length = \"1.2 m\""),
          {"key 'stem.length'", "got a string \"1.2 m\", expected a number > 0 [m]"}, "length ="),
      bad("DiameterAndTaper", replaced(qs, "density = 950", "diameter = 0.041"),
          {"key 'stem.diameter'",
           "got both diameter = 0.041 and base_diameter = 0.045, expected only one of them"},
          "diameter = 0.041"),
      bad("NoDiameter", removed(removed(qs, "base_diameter = 0.045\n"), "top_diameter = 0.035\n"),
          {"key 'stem.diameter'",
           "missing required key 'diameter' [m] (or 'base_diameter' and 'top_diameter')"},
          "[stem]"),
      bad("TopWithoutBase", removed(qs, "base_diameter = 0.045\n"),
          {"key 'stem.base_diameter'", "'top_diameter' needs it"}, "[stem]"),
      bad("BaseWithoutTop", removed(qs, "top_diameter = 0.035\n"),
          {"key 'stem.top_diameter'", "'base_diameter' needs it"}, "[stem]"),
      bad("ZeroDiameter", replaced(im, "diameter = 0.05", "diameter = 0"),
          {"key 'stem.diameter'", "got 0, expected a number > 0 [m]"}, "diameter ="),
      bad("ZeroDensity", replaced(qs, "density = 950", "density = 0"),
          {"key 'stem.density'", "got 0, expected a number > 0 [kg/m^3]"}, "density ="),
      // [setup], both kinds
      bad("UnknownSetupKeySuggested", replaced(qs, "support_radius", "suport_radius"),
          {"key 'setup.suport_radius'", "did you mean 'support_radius'?"}, "suport"),
      bad("MissingSpan", removed(qs, "span = 1.0\n"),
          {"key 'setup.span'", "missing required key 'span' [m], expected a number > 0"},
          "[setup]"),
      bad("SpanLongerThanStem", replaced(qs, "span = 1.0", "span = 1.3"),
          {"key 'setup.span'",
           "got 1.3, expected a span shorter than the stem: span = 1.3 must be < stem.length = "
           "1.2 [m]"},
          "span ="),
      bad("SpanAsLongAsStem", replaced(qs, "span = 1.0", "span = 1.2"),
          {"key 'setup.span'", "span = 1.2 must be < stem.length = 1.2 [m]"}, "span ="),
      bad("MissingSupportRadius", removed(qs, "support_radius = 0.015\n"),
          {"key 'setup.support_radius'", "missing required key 'support_radius' [m]"}, "[setup]"),
      bad("LoadPositionOne", replaced(qs, "load_position = 0.4", "load_position = 1"),
          {"key 'setup.load_position'",
           "got 1, expected a number in (0, 1): load_position = 1 must be < 1"},
          "load_position"),
      bad("LoadPositionZero", replaced(qs, "load_position = 0.4", "load_position = 0"),
          {"key 'setup.load_position'", "load_position = 0 must be > 0"}, "load_position"),
      // quasi-static
      bad("QuasiStaticWithoutNose", removed(qs, "nose_radius = 0.02\n"),
          {"key 'setup.nose_radius'",
           "missing required key 'nose_radius' [m], expected a number > 0 (the radius of the "
           "loading nose) for a \"quasi_static\" experiment"},
          "[setup]"),
      bad("QuasiStaticWithoutRate", removed(qs, "rate = 0.0001\n"),
          {"key 'setup.rate'", "missing required key 'rate' [m/s]",
           "for a \"quasi_static\" experiment"},
          "[setup]"),
      bad("ZeroRate", replaced(qs, "rate = 0.0001", "rate = 0"),
          {"key 'setup.rate'", "got 0, expected a number > 0 [m/s]"}, "rate ="),
      bad("QuasiStaticWithImpactorMass",
          replaced(qs, "rate = 0.0001", "rate = 0.0001\nimpactor_mass = 10"),
          {"key 'setup.impactor_mass'",
           "got 10, expected no 'impactor_mass' for a \"quasi_static\" experiment "
           "(experiment.kind): 'impactor_mass' is only for \"impact\" experiments"},
          "impactor_mass"),
      bad("QuasiStaticWithDropHeight", replaced(qs, "span = 1.0", "drop_height = 1\nspan = 1.0"),
          {"key 'setup.drop_height'", "expected no 'drop_height' for a \"quasi_static\""},
          "drop_height"),
      // impact
      bad("ImpactWithRate", replaced(im, "drop_height = 0.8", "drop_height = 0.8\nrate = 0.001"),
          {"key 'setup.rate'",
           "got 0.001, expected no 'rate' for an \"impact\" experiment (experiment.kind): 'rate' "
           "is only for \"quasi_static\" experiments"},
          "rate ="),
      bad("ImpactWithNoseFirstInFile",
          replaced(im, "span = 1.2", "nose_radius = 0.01\nspan = 1.2\nrate = 1"),
          {"key 'setup.nose_radius'", "expected no 'nose_radius' for an \"impact\" experiment"},
          "nose_radius"),
      bad("ImpactWithoutMass", removed(im, "impactor_mass = 12.5\n"),
          {"key 'setup.impactor_mass'",
           "missing required key 'impactor_mass' [kg], expected a number > 0 (the falling mass) "
           "for an \"impact\" experiment"},
          "[setup]"),
      bad("NegativeMass", replaced(im, "impactor_mass = 12.5", "impactor_mass = -12.5"),
          {"key 'setup.impactor_mass'", "got -12.5, expected a number > 0 [kg]"}, "impactor_mass"),
      bad("ImpactWithoutRadius", removed(im, "impactor_radius = 0.025\n"),
          {"key 'setup.impactor_radius'", "missing required key 'impactor_radius' [m]"}, "[setup]"),
      bad("UnknownShapeSuggested", replaced(im, "\"cylinder\"", "\"cilinder\""),
          {"key 'setup.impactor_shape'",
           "got \"cilinder\", expected one of \"cylinder\", \"sphere\"; did you mean "
           "\"cylinder\"?"},
          "impactor_shape"),
      bad("UnknownShape", replaced(im, "\"cylinder\"", "\"cube\""),
          {"key 'setup.impactor_shape'", "got \"cube\", expected one of \"cylinder\", \"sphere\""},
          "impactor_shape"),
      bad("SphereWithLength", sphere,
          {"key 'setup.impactor_length'",
           "got 0.2, expected no 'impactor_length' for a \"sphere\" impactor"},
          "impactor_length"),
      bad("ZeroImpactorLength", replaced(im, "impactor_length = 0.2", "impactor_length = 0"),
          {"key 'setup.impactor_length'", "got 0, expected a number > 0 [m]"}, "impactor_length"),
      bad("DropHeightAndVelocity",
          replaced(im, "drop_height = 0.8", "drop_height = 0.8\nimpact_velocity = 3"),
          {"key 'setup.impact_velocity'",
           "got both drop_height = 0.8 and impact_velocity = 3, expected only one of them"},
          "impact_velocity"),
      bad("NeitherDropHeightNorVelocity", removed(im, "drop_height = 0.8\n"),
          {"key 'setup.drop_height'", "missing required key 'drop_height' or 'impact_velocity'"},
          "[setup]"),
      bad("NegativeDropHeight", replaced(im, "drop_height = 0.8", "drop_height = -0.8"),
          {"key 'setup.drop_height'", "got -0.8, expected a number >= 0 [m]"}, "drop_height"),
      bad("ZeroImpactVelocity", replaced(im, "drop_height = 0.8", "impact_velocity = 0"),
          {"key 'setup.impact_velocity'", "got 0, expected a number > 0 [m/s]"}, "impact_velocity"),
      // [data]
      bad("UnknownDataKeySuggested", replaced(qs, "file =", "fil ="),
          {"key 'data.fil'", "did you mean 'file'?"}, "fil ="),
      bad("MissingDataFile", replaced(qs, "file = \"curve.csv\"", "# none"),
          {"key 'data.file'", "missing required key 'file', expected the path of the CSV file"},
          "[data]"),
      bad("DataFileNotAString", replaced(qs, "\"curve.csv\"", "3"),
          {"key 'data.file'", "got 3, expected a string (the path of the CSV file)"}, "file ="),
      bad("DataFileEmpty", replaced(qs, "\"curve.csv\"", "\"\""),
          {"key 'data.file'", "got an empty string, expected a non-empty path of the CSV file"},
          "file ="),
      bad("DataFileMissing", replaced(qs, "\"curve.csv\"", "\"missing.csv\""),
          {"key 'data.file'", "cannot read CSV file '", "missing.csv': No such file or directory"},
          "file ="),
  };
}

class BadExperimentFile : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadExperimentFile, ReportsFileLineKeyAndValue) {
  const BadInput& c = GetParam();
  const TempDir dir;
  dir.write("curve.csv", kCurve);
  const std::string file = dir.file("bad.toml");
  const InputError e = error_of([&] { parse_experiment(c.toml, file); });
  const std::string message = e.what();
  EXPECT_EQ(e.where().file, file);
  EXPECT_EQ(e.where().line, c.line) << message;
  EXPECT_THAT(message, StartsWith(file + ":" + std::to_string(c.line) + ":"));
  for (const auto& part : c.expected) EXPECT_THAT(message, HasSubstr(part));
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line";
}

INSTANTIATE_TEST_SUITE_P(Experiment, BadExperimentFile, ::testing::ValuesIn(bad_experiments()),
                         [](const ::testing::TestParamInfo<BadInput>& param) {
                           return param.param.name;
                         });

// ---------------------------------------------------------------------------------------------
// Invalid CSV: one case per rule, with the line and column the message must name (0: none).

struct BadCsv {
  std::string name;
  std::string csv;
  ExperimentKind kind;
  int line;
  int column;
  std::string key;
  std::vector<std::string> expected;
};

void PrintTo(const BadCsv& c, std::ostream* os) { *os << c.name; }

BadCsv bad_csv(std::string name, std::string csv, ExperimentKind kind, int line, int column,
               std::string key, std::vector<std::string> expected) {
  return {std::move(name), std::move(csv), kind, line, column, std::move(key), std::move(expected)};
}

constexpr ExperimentKind kQs = ExperimentKind::QuasiStatic;
constexpr ExperimentKind kIm = ExperimentKind::Impact;
const std::string kHeader = "displacement [mm], force [kN]\n";

std::vector<BadCsv> bad_csvs() {
  return {
      // Size
      bad_csv(
          "Empty", "", kQs, 0, 0, "",
          {"empty file, expected a header line such as \"displacement [mm], force [kN]\" and at "
           "least 2 rows of numbers"}),
      bad_csv("OnlyBlankLines", "\n  \r\n\n", kIm, 0, 0, "",
              {"empty file, expected a header line such as \"time [ms], force [kN]\""}),
      bad_csv("OnlyComments", "# one\n\n# two\n", kQs, 3, 0, "",
              {"got only comments and blank lines, expected a header line"}),
      bad_csv("HeaderOnly", "# c\n" + kHeader, kQs, 2, 0, "",
              {"got a header but no data rows, expected at least 2 rows of numbers"}),
      bad_csv("HeaderAndComments", kHeader + "# 1, 2\n\n", kQs, 1, 0, "",
              {"got a header but no data rows"}),
      bad_csv(
          "NoHeader", "# data\n  0, 0\n1, 2\n", kQs, 2, 3, "",
          {"got the number 0 where the header should be, expected a header line first, naming the "
           "columns with their units, such as \"displacement [mm], force [kN]\""}),
      bad_csv("OneRow", kHeader + "\n1, 2\n", kQs, 3, 0, "",
              {"got 1 data row (line 3), expected at least 2 rows of numbers"}),
      // Header
      bad_csv("NoUnit", "displacement [mm], force\n", kQs, 1, 20, "force",
              {"got \"force\" without a unit, expected a column header \"name [unit]\" such as "
               "\"force [kN]\""}),
      bad_csv("NoUnitTime", "time, force [kN]\n", kIm, 1, 1, "time",
              {"got \"time\" without a unit", "such as \"time [ms]\""}),
      bad_csv("EmptyUnit", "displacement [mm], force []\n", kQs, 1, 20, "force []",
              {"got no unit for column \"force\", expected one of N, kN, MN"}),
      bad_csv("UnknownForceUnit", "displacement [mm], force [kg]\n", kQs, 1, 20, "force [kg]",
              {"unknown unit \"kg\" for column \"force\", expected one of N, kN, MN"}),
      bad_csv("UnitsAreCaseSensitive", "displacement [mm], force [mN]\n", kQs, 1, 20, "force [mN]",
              {"unknown unit \"mN\" for column \"force\", expected one of N, kN, MN"}),
      bad_csv("UnknownTimeUnit", "time [min], force [kN]\n", kIm, 1, 1, "time [min]",
              {"unknown unit \"min\" for column \"time\", expected one of s, ms, us, \u00B5s"}),
      bad_csv("ForceUnitOnDisplacement", "displacement [N], force [kN]\n", kQs, 1, 1,
              "displacement [N]",
              {"unknown unit \"N\" for column \"displacement\", expected one of m, cm, mm, um, "
               "\u00B5m"}),
      bad_csv("UnknownColumnSuggested", "displacement [mm], forse [kN]\n", kQs, 1, 20, "forse [kN]",
              {"unknown column \"forse\"; did you mean \"force\"?"}),
      bad_csv("ColumnNamesInAnyCaseAreTheSameColumn", "Force [kN], displacement [mm], force [N]\n",
              kQs, 1, 32, "force [N]",
              {"got a second \"force\" column (the first is \"Force [kN]\", cell 1), expected "
               "each column once"}),
      bad_csv("UnknownColumnInUpperCaseSuggested", "DISPLACEMENT [mm], FORSE [kN]\n", kQs, 1, 20,
              "FORSE [kN]", {"unknown column \"FORSE\""}),
      bad_csv(
          "UnknownColumnListed", "displacement [mm], force [kN], pressure [Pa]\n", kQs, 1, 32,
          "pressure [Pa]",
          {"unknown column \"pressure\"; the columns are \"time\", \"displacement\", \"force\""}),
      bad_csv("DuplicateColumn", "force [kN], displacement [mm], force [N]\n", kQs, 1, 32,
              "force [N]",
              {"got a second \"force\" column (the first is \"force [kN]\", cell 1), expected each "
               "column once"}),
      bad_csv("TextAfterUnit", "displacement [mm], force [kN] total\n", kQs, 1, 20,
              "force [kN] total",
              {"got \"force [kN] total\", expected a column header \"name [unit]\""}),
      bad_csv("NoName", "displacement [mm], [kN]\n", kQs, 1, 20, "[kN]",
              {"got \"[kN]\" without a column name"}),
      bad_csv("EmptyHeaderCell", "displacement [mm],, force [kN]\n", kQs, 1, 19, "",
              {"got an empty header cell (cell 2), expected a column header \"name [unit]\""}),
      bad_csv("SemicolonSeparated", "displacement [mm];force [kN]\n1;2\n3;4\n", kQs, 1, 1,
              "displacement [mm];force [kN]",
              {"cells are separated by commas, not by semicolons or tabs"}),
      bad_csv("MissingForce", "time [s], displacement [mm]\n", kQs, 1, 0, "force",
              {"missing required column \"force\" for a \"quasi_static\" experiment (which needs "
               "displacement and force)",
               "the header has \"time [s]\", \"displacement [mm]\""}),
      bad_csv("MissingDisplacement", "time [s], force [kN]\n0, 0\n1, 1\n", kQs, 1, 0,
              "displacement",
              {"missing required column \"displacement\" for a \"quasi_static\" experiment",
               "expected a header cell such as \"displacement [mm]\""}),
      bad_csv(
          "MissingTime", kHeader + "0, 0\n1, 1\n", kIm, 1, 0, "time",
          {"missing required column \"time\" for an \"impact\" experiment (which needs time and "
           "force)"}),
      // Rows
      bad_csv("TooFewCells", kHeader + "0, 0\n1\n", kQs, 3, 0, "",
              {"got 1 cell, expected 2 (one for each column of the header at line 1: "
               "\"displacement [mm]\", \"force [kN]\")"}),
      bad_csv("TooManyCellsDecimalComma", "# x\n" + kHeader + "0, 0\n1,5, 2\n", kQs, 4, 0, "",
              {"got 3 cells, expected 2", "header at line 2",
               "if that is a decimal comma, write 1.5, not 1,5"}),
      bad_csv("NotANumber", kHeader + "0, 0\n1, abc\n", kQs, 3, 4, "force [kN]",
              {"got \"abc\", expected a number [kN]"}),
      bad_csv("NumberWithUnit", kHeader + "0, 0\n1mm, 2\n", kQs, 3, 1, "displacement [mm]",
              {"got \"1mm\", expected a number [mm]"}),
      bad_csv("HexNumber", kHeader + "0, 0\n0x10, 2\n", kQs, 3, 1, "displacement [mm]",
              {"got \"0x10\", expected a number [mm]"}),
      bad_csv("EmptyCell", kHeader + "0, 0\n1,  \n", kQs, 3, 3, "force [kN]",
              {"got an empty cell, expected a number [kN]"}),
      bad_csv("NaN", kHeader + "0, 0\n1, nan\n", kQs, 3, 4, "force [kN]",
              {"got nan, expected a finite number [kN] (nan and inf are not allowed)"}),
      bad_csv("Inf", kHeader + "0, 0\n-inf, 1\n", kQs, 3, 1, "displacement [mm]",
              {"got -inf, expected a finite number [mm]"}),
      bad_csv("Infinity", kHeader + "0, 0\n1, infinity\n", kQs, 3, 4, "force [kN]",
              {"got infinity, expected a finite number [kN]"}),
      bad_csv("OutOfDoubleRange", kHeader + "0, 0\n1, 1e400\n", kQs, 3, 4, "force [kN]",
              {"got 1e400, expected a number [kN] within the range of a double"}),
      bad_csv(
          "OutOfRangeInSi", kHeader + "0, 0\n1, 1e306\n", kQs, 3, 4, "force [kN]",
          {"got 1e306, expected a number [kN] whose value in N is within the range of a double"}),
      bad_csv("TimeRepeated", "time [ms], force [kN]\n0, 0\n1.5, 1\n1.50, 2\n", kIm, 4, 1,
              "time [ms]",
              {"got 1.50 ms after 1.5 ms at line 3, expected strictly increasing times"}),
      bad_csv("TimeDecreasingAfterComments",
              "# t\ntime [us], force [N]\n0, 0\n# gap\n\n20, 1\n  10, 2\n", kIm, 7, 3, "time [us]",
              {"got 10 us after 20 us at line 6, expected strictly increasing times"}),
  };
}

class BadCurveCsv : public ::testing::TestWithParam<BadCsv> {};

TEST_P(BadCurveCsv, ReportsFileLineColumnAndValue) {
  const BadCsv& c = GetParam();
  const InputError e = error_of([&] { parse_curve_csv(c.csv, "run.csv", c.kind); });
  const std::string message = e.what();
  EXPECT_EQ(e.where().file, "run.csv");
  EXPECT_EQ(e.where().line, c.line) << message;
  EXPECT_EQ(e.where().column, c.column) << message;
  EXPECT_EQ(e.key(), c.key) << message;
  std::string prefix = "run.csv";
  if (c.line > 0) prefix += ":" + std::to_string(c.line);
  if (c.line > 0 && c.column > 0) prefix += ":" + std::to_string(c.column);
  prefix += c.key.empty() ? ": " : ": key '" + c.key + "': ";
  EXPECT_THAT(message, StartsWith(prefix));
  for (const auto& part : c.expected) EXPECT_THAT(message, HasSubstr(part));
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line";
}

INSTANTIATE_TEST_SUITE_P(Experiment, BadCurveCsv, ::testing::ValuesIn(bad_csvs()),
                         [](const ::testing::TestParamInfo<BadCsv>& param) {
                           return param.param.name;
                         });

// ---------------------------------------------------------------------------------------------
// Robustness: whatever the bytes, the readers return or throw InputError, nothing else.

void csv_or_input_error(const std::string& text) {
  for (const ExperimentKind kind : {kQs, kIm}) {
    try {
      parse_curve_csv(text, "fuzz.csv", kind);
    } catch (const InputError& e) {
      EXPECT_NE(std::string_view(e.what()), "");
    }
  }
}

TEST(ExperimentRobustness, EveryPrefixAndMutationOfACsv) {
  const std::string text(kCurve);
  for (std::size_t n = 0; n <= text.size(); ++n) csv_or_input_error(text.substr(0, n));
  for (std::size_t i = 0; i < text.size(); ++i) {
    for (const char c : {'\0', ',', '\n', '#', '[', ']', 'e', '-', '.', ' ', '\xB5', '\xC2'}) {
      std::string mutated = text;
      mutated[i] = c;
      csv_or_input_error(mutated);
    }
  }
}

TEST(ExperimentRobustness, EveryPrefixAndMutationOfAnExperimentFile) {
  const TempDir dir;
  dir.write("curve.csv", kCurve);
  const std::string file = dir.file("fuzz.toml");
  auto parse_or_input_error = [&](const std::string& text) {
    try {
      parse_experiment(text, file);
    } catch (const InputError& e) {
      EXPECT_NE(std::string_view(e.what()), "");
    }
  };
  const std::string text(kImpact);
  for (std::size_t n = 0; n <= text.size(); ++n) parse_or_input_error(text.substr(0, n));
  for (std::size_t i = 0; i < text.size(); ++i) {
    for (const char c : {'\0', '=', '\n', '"', '[', '.', '0'}) {
      std::string mutated = text;
      mutated[i] = c;
      parse_or_input_error(mutated);
    }
  }
}

TEST(ExperimentRobustness, DeepNestingIsRejected) {
  std::string deep = "a = ";
  for (int i = 0; i < 100; ++i) deep += "[";
  const InputError e = error_of([&] { parse_experiment(deep, "deep.toml"); });
  EXPECT_THAT(e.what(),
              HasSubstr("nested more than 64 levels deep (an experiment file needs at most 2)"));
}

}  // namespace
}  // namespace stemdem
