// The ESRI ASCII grid reader: small hand-written grids to their exact vertices (the corner and
// centre forms of the origin, NODATA, the rows from the north, wrapped rows, CRLF, keys in any
// case and order), every error with the file, line and what was expected, and the example
// terrain of the rockfall examples against the slope its generator (scripts/make_terrain.py)
// describes.
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "scenario/esri_grid.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using test::error_of;
using test::line_of;

// 3 columns, 2 rows, cells of 2 m with their lower-left corner at (100, 200): the cell centres,
// the vertices, are x = 101, 103, 105 and y = 201 (the south row, the last) and 203 (north).
constexpr const char* kCornerGrid =
    "ncols 3\n"
    "nrows 2\n"
    "xllcorner 100\n"
    "yllcorner 200\n"
    "cellsize 2\n"
    "NODATA_value -9999\n"
    "1.5 2 3\n"
    "4 5 6.25\n";

void expect_small_grid(const HeightGrid& g) {
  ASSERT_EQ(g.columns, 3);
  ASSERT_EQ(g.rows, 2);
  EXPECT_EQ(g.x0, 101.0);
  EXPECT_EQ(g.y0, 201.0);
  EXPECT_EQ(g.spacing, 2.0);
  ASSERT_EQ(g.height.size(), 6u);
  // The first row of values is the north one, j = 1.
  EXPECT_EQ(g.vertex(0, 1), Vec3(101.0, 203.0, 1.5));
  EXPECT_EQ(g.vertex(1, 1), Vec3(103.0, 203.0, 2.0));
  EXPECT_EQ(g.vertex(2, 1), Vec3(105.0, 203.0, 3.0));
  EXPECT_EQ(g.vertex(0, 0), Vec3(101.0, 201.0, 4.0));
  EXPECT_EQ(g.vertex(1, 0), Vec3(103.0, 201.0, 5.0));
  EXPECT_EQ(g.vertex(2, 0), Vec3(105.0, 201.0, 6.25));
  EXPECT_EQ(g.x_max(), 105.0);
  EXPECT_EQ(g.y_max(), 203.0);
}

TEST(EsriGrid, CornerOriginIsHalfACellFromTheFirstVertex) {
  expect_small_grid(parse_esri_grid(kCornerGrid, "small.asc"));
}

TEST(EsriGrid, CentreOriginIsTheFirstVertex) {
  const std::string text =
      test::replaced(test::replaced(kCornerGrid, "xllcorner 100", "xllcenter 101"), "yllcorner 200",
                     "yllcenter 201");
  expect_small_grid(parse_esri_grid(text, "small.asc"));
  // One of each pair is enough: a corner x with a centre y.
  expect_small_grid(
      parse_esri_grid(test::replaced(kCornerGrid, "yllcorner 200", "yllcenter 201"), "small.asc"));
}

// Keys in other cases and another order (as GIS tools write them), CRLF line ends, blanks at
// the ends of lines, blank lines, rows wrapped over lines, a '+' sign and an exponent.
TEST(EsriGrid, AcceptsTheWaysToolsWriteTheFile) {
  const std::string text =
      "NCOLS         3\r\n"
      "NROWS 2  \r\n"
      "CellSize\t2\r\n"
      "YLLCORNER 200\r\n"
      "xllCorner 1e2 \r\n"
      "nodata_value  -9999\r\n"
      "\r\n"
      "1.5 2\r\n"
      "+3 4 5\t\r\n"
      "  625e-2   \r\n"
      "\r\n";
  expect_small_grid(parse_esri_grid(text, "tools.asc"));
}

TEST(EsriGrid, NoDataValuesAreHoles) {
  const std::string text = test::replaced(test::replaced(kCornerGrid, "1.5 2 3", "1.5 -9999 3"),
                                          "4 5 6.25", "-9999.0 5 6.25");
  const HeightGrid g = parse_esri_grid(text, "holes.asc");
  EXPECT_TRUE(std::isnan(g.height_of(1, 1)));  // row 1 from the top, column 2
  EXPECT_TRUE(std::isnan(g.height_of(0, 0)));  // the last row is j = 0
  EXPECT_EQ(g.height_of(0, 1), 1.5);
  EXPECT_EQ(g.height_of(2, 1), 3.0);
  EXPECT_EQ(g.height_of(1, 0), 5.0);
  EXPECT_EQ(g.height_of(2, 0), 6.25);
  // Without a NODATA_value, -9999 is a height like any other.
  const HeightGrid plain =
      parse_esri_grid(test::replaced(text, "NODATA_value -9999\n", ""), "plain.asc");
  EXPECT_EQ(plain.height_of(1, 1), -9999.0);
  EXPECT_EQ(plain.height_of(0, 0), -9999.0);
}

// Four rows: the first read is the northernmost, j = 3.
TEST(EsriGrid, RowsRunFromNorthToSouth) {
  const HeightGrid g = parse_esri_grid(
      "ncols 2\nnrows 4\nxllcenter 0\nyllcenter 0\ncellsize 1\n"
      "30 31\n20 21\n10 11\n0 1\n",
      "rows.asc");
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 2; ++i)
      EXPECT_EQ(g.vertex(i, j), Vec3(i, j, 10.0 * j + i)) << i << ", " << j;
}

TEST(EsriGrid, ReadsAFile) {
  test::TempDir dir;
  const std::string path = dir.write("grid.asc", kCornerGrid);
  expect_small_grid(read_esri_grid(path));
}

// A bad grid and its error: where (line and, when not 0, column) and pieces of the message.
struct BadGrid {
  std::string name;
  std::string text;
  int line;
  int column;  // 0: not checked
  std::string key;
  std::vector<std::string> expected;
};
void PrintTo(const BadGrid& c, std::ostream* os) { *os << c.name; }

// kCornerGrid with `from` replaced by `to`.
std::string edited(std::string_view from, std::string_view to) {
  return test::replaced(kCornerGrid, from, to);
}

std::vector<BadGrid> bad_grids() {
  std::vector<BadGrid> out;
  const auto add = [&](std::string name, std::string text, std::string_view marker, int column,
                       std::string key, std::vector<std::string> expected) {
    const int line = line_of(text, marker);
    out.push_back(
        {std::move(name), std::move(text), line, column, std::move(key), std::move(expected)});
  };
  // Missing keys are reported on the first line of values.
  add("MissingNcols", edited("ncols 3\n", ""), "1.5 2 3", 0, "ncols",
      {"missing header key 'ncols'",
       "expected the header keys ncols, nrows, xllcorner or xllcenter"});
  add("MissingCellsize", edited("cellsize 2\n", ""), "1.5 2 3", 0, "cellsize",
      {"missing header key 'cellsize'"});
  add("MissingXll", edited("xllcorner 100\n", ""), "1.5 2 3", 0, "xllcorner",
      {"missing header key 'xllcorner' or 'xllcenter'"});
  add("MissingYll", edited("yllcorner 200\n", ""), "1.5 2 3", 0, "yllcorner",
      {"missing header key 'yllcorner' or 'yllcenter'"});
  add("MissingWithoutValues", "ncols 3\nnrows 2\n", "nrows", 0, "xllcorner",
      {"missing header key 'xllcorner' or 'xllcenter'"});
  add("Duplicate", edited("cellsize 2\n", "cellsize 2\nNROWS 2\n"), "NROWS", 1, "nrows",
      {"duplicate header key 'NROWS' (first given on line 2)", "expected each header key once"});
  add("Unknown", edited("cellsize 2\n", "dx 2\n"), "dx 2", 1, "dx",
      {"unknown header key 'dx'", "expected one of ncols, nrows, xllcorner or xllcenter"});
  add("CornerAndCentre", edited("yllcorner 200\n", "yllcorner 200\nxllcenter 101\n"), "xllcenter",
      1, "xllcenter", {"both 'xllcorner' (line 3) and 'xllcenter' given", "expected one of them"});
  add("NoHeaderValue", edited("cellsize 2", "cellsize"), "cellsize", 1, "cellsize",
      {"header key 'cellsize' has no value", "expected a number > 0"});
  add("TwoHeaderValues", edited("cellsize 2", "cellsize 2 2"), "cellsize", 12, "cellsize",
      {"'2' after the value of 'cellsize'", "expected one value"});
  add("NcolsOne", edited("ncols 3", "ncols 1"), "ncols", 7, "ncols",
      {"'ncols' = '1'", "expected a whole number >= 2"});
  add("NcolsFraction", edited("ncols 3", "ncols 2.5"), "ncols", 7, "ncols",
      {"'ncols' = '2.5'", "expected a whole number >= 2"});
  add("NrowsText", edited("nrows 2", "nrows two"), "nrows", 7, "nrows",
      {"'nrows' = 'two'", "expected a whole number >= 2"});
  add("NrowsNegative", edited("nrows 2", "nrows -2"), "nrows", 7, "nrows",
      {"'nrows' = '-2'", "expected a whole number >= 2"});
  add("NcolsHuge", edited("ncols 3", "ncols 99999999999"), "ncols", 7, "ncols",
      {"'ncols' = '99999999999'", "expected at most 2^30"});
  add("GridTooLarge", edited("ncols 3\nnrows 2", "ncols 100000\nnrows 100000"), "nrows", 0, "nrows",
      {"ncols x nrows = 100000 x 100000 is too large", "2^31 - 1 triangles"});
  add("CellsizeZero", edited("cellsize 2", "cellsize 0"), "cellsize", 10, "cellsize",
      {"'cellsize' = '0'", "expected a number > 0 [m]"});
  add("CellsizeNegative", edited("cellsize 2", "cellsize -1.5"), "cellsize", 10, "cellsize",
      {"'cellsize' = '-1.5'", "expected a number > 0 [m]"});
  add("CornerNotANumber", edited("xllcorner 100", "xllcorner 1OO"), "xllcorner", 11, "xllcorner",
      {"'xllcorner' = '1OO'", "expected a number [m]"});
  add("NoDataNotANumber", edited("NODATA_value -9999", "NODATA_value none"), "NODATA", 14,
      "NODATA_value", {"'NODATA_value' = 'none'", "expected a number"});
  add("ValueNotANumber", edited("4 5 6.25", "4 5,5 6.25"), "4 5,5", 3, "",
      {"value '5,5' (row 2 from the top, column 2) is not a number",
       "expected a height [m] or the NODATA_value"});
  add("ValueInfinite", edited("1.5 2 3", "1.5 inf 3"), "1.5 inf", 5, "",
      {"value 'inf' (row 1 from the top, column 2) is not a number"});
  add("TooFewValues", edited("4 5 6.25\n", "4 5\n"), "4 5", 0, "",
      {"found 5 values, expected nrows x ncols = 2 x 3 = 6", "the values end on line 8"});
  add("NoValues", edited("1.5 2 3\n4 5 6.25\n", ""), "NODATA", 0, "",
      {"found 0 values, expected nrows x ncols = 2 x 3 = 6"});
  add("TooManyValues", edited("4 5 6.25\n", "4 5 6.25\n7\n8 9\n"), "7\n", 1, "",
      {"found 9 values, expected nrows x ncols = 2 x 3 = 6",
       "the extra ones start here, with '7'"});
  add("TooManyOnALine", edited("4 5 6.25", "4 5 6.25 7.5"), "4 5", 10, "",
      {"found 7 values, expected nrows x ncols = 2 x 3 = 6", "with '7.5'"});
  add("Empty", "", "", 0, "ncols", {"missing header key 'ncols'"});
  // A word of a damaged file is quoted with its first 100 bytes at most.
  add("LongValueShortened", edited("4 5 6.25", "4 " + std::string(5000, 'x') + " 6.25"), "4 xx", 3, "",
      {"value '" + std::string(100, 'x') + "...' (row 2 from the top, column 2) is not a number"});
  add("LongKeyShortened", edited("cellsize 2\n", std::string(5000, 'k') + " 2\n"), "kkk", 1,
      std::string(100, 'k') + "...", {"unknown header key '" + std::string(100, 'k') + "...': expected"});
  return out;
}

class BadEsriGrid : public ::testing::TestWithParam<BadGrid> {};

TEST_P(BadEsriGrid, ErrorNamesTheFileLineAndExpectation) {
  const BadGrid& c = GetParam();
  const InputError e = error_of([&] { parse_esri_grid(c.text, "bad/terrain.asc"); }, c.text);
  const std::string message = e.what();
  EXPECT_EQ(e.where().file, "bad/terrain.asc");
  EXPECT_EQ(e.where().line, c.line) << message;
  if (c.column != 0) {
    EXPECT_EQ(e.where().column, c.column) << message;
  }
  EXPECT_EQ(e.key(), c.key) << message;
  EXPECT_NE(message.find("bad/terrain.asc:" + std::to_string(c.line) + ":"), std::string::npos)
      << message;
  for (const std::string& piece : c.expected)
    EXPECT_NE(message.find(piece), std::string::npos) << "'" << piece << "' not in: " << message;
}

INSTANTIATE_TEST_SUITE_P(Cases, BadEsriGrid, ::testing::ValuesIn(bad_grids()),
                         [](const ::testing::TestParamInfo<BadGrid>& param) {
                           return param.param.name;
                         });

TEST(EsriGrid, UnreadableFileGivesThePathAndTheReason) {
  test::TempDir dir;
  const std::string missing = dir.file("no_such_grid.asc");
  const InputError e = error_of([&] { read_esri_grid(missing); });
  EXPECT_EQ(e.where().file, missing);
  EXPECT_NE(std::string(e.what()).find("'" + missing + "'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find(std::strerror(ENOENT)), std::string::npos) << e.what();
  // A folder opens, and then cannot be read.
  const InputError folder = error_of([&] { read_esri_grid(dir.path().string()); });
  EXPECT_NE(std::string(folder.what()).find(std::strerror(EISDIR)), std::string::npos)
      << folder.what();
}

// The terrain of the rockfall examples, as scripts/make_terrain.py describes it: 40 x 16 cells of
// 1 m from (0, 0), no holes, a 35 degree slope falling towards +x down to x = 28 m and a 10 degree
// run-out over the last 8 m, with bumps of at most 0.15 m. Over a run of L metres the bumps
// change the mean gradient by at most 0.3 m / L.
TEST(EsriGrid, ExampleRockfallTerrain) {
  const HeightGrid g = read_esri_grid(test::example_path("rockfall/terrain.asc").string());
  ASSERT_EQ(g.columns, 40);
  ASSERT_EQ(g.rows, 16);
  EXPECT_EQ(g.x0, 0.5);
  EXPECT_EQ(g.y0, 0.5);
  EXPECT_EQ(g.spacing, 1.0);
  for (double z : g.height) EXPECT_TRUE(std::isfinite(z));
  const auto degrees = [](double gradient) { return std::atan(gradient) * 180.0 / M_PI; };
  for (int j = 0; j < g.rows; ++j) {
    // x = 0.5 ... 27.5 m: 27 m at 35 degrees.
    const double steep = (g.height_of(0, j) - g.height_of(27, j)) / 27.0;
    EXPECT_GT(steep, std::tan(35.0 * M_PI / 180.0) - 0.3 / 27.0) << j;
    EXPECT_LT(steep, std::tan(35.0 * M_PI / 180.0) + 0.3 / 27.0) << j;
    EXPECT_NEAR(degrees(steep), 35.0, 0.5) << j;
    // x = 32.5 ... 39.5 m: 7 m at 10 degrees.
    const double gentle = (g.height_of(32, j) - g.height_of(39, j)) / 7.0;
    EXPECT_GT(gentle, std::tan(10.0 * M_PI / 180.0) - 0.3 / 7.0) << j;
    EXPECT_LT(gentle, std::tan(10.0 * M_PI / 180.0) + 0.3 / 7.0) << j;
    // Downhill everywhere along x.
    for (int i = 0; i + 1 < g.columns; ++i)
      EXPECT_GT(g.height_of(i, j), g.height_of(i + 1, j)) << i << ", " << j;
  }
}

}  // namespace
}  // namespace stemdem
