// Tests of the ParaView output (io/vtk.hpp): the files are read back with an XML parser
// (tinyxml2) and an independent base64 decoder, and their counts, array names, types and values
// are compared with the Model and State they were written from, in binary and in ASCII; a run with
// [output] vtk_interval writes a .pvd that lists every frame with increasing times. Anchors and
// cables are checked against their laws: the rotation from the node's orientation, M = k |phi_o|
// below the yield, F = k (d - L0) of a stretched cable, nothing once broken or released.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <fmt/format.h>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "io/vtk.hpp"
#include "io/vtk_recorder.hpp"
#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

namespace fs = std::filesystem;
using test::breaking_bond;
using test::clamped_beam;
using test::read_text;
using test::TempDir;

// --- Reading the files back -------------------------------------------------------------------

// RFC 4648 base64 decoding, written for the test (whitespace skipped, '=' ends the data).
std::vector<std::uint8_t> base64_decode(const std::string& text) {
  std::vector<std::uint8_t> out;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (const char c : text) {
    int v = -1;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else if (c == '=')
      break;
    else if (std::isspace(static_cast<unsigned char>(c)))
      continue;
    else
      ADD_FAILURE() << "not a base64 character: " << c;
    if (v < 0) continue;
    buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((buffer >> bits) & 0xFFu));
    }
  }
  return out;
}

// The unsigned little-endian integer of n bytes at p.
std::uint64_t read_le(const std::uint8_t* p, std::size_t n) {
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < n; ++k) u |= std::uint64_t{p[k]} << (8 * k);
  return u;
}

// The values of a DataArray as doubles, whatever its type and format. Checks the binary header.
std::vector<double> values_of(const tinyxml2::XMLElement* array) {
  const std::string type = array->Attribute("type");
  const std::string format = array->Attribute("format");
  const char* text = array->GetText();
  const std::string body = text ? text : "";
  std::vector<double> out;
  if (format == "ascii") {
    std::istringstream in(body);
    for (std::string word; in >> word;) out.push_back(std::strtod(word.c_str(), nullptr));
    return out;
  }
  EXPECT_EQ(format, "binary");
  const std::vector<std::uint8_t> bytes = base64_decode(body);
  EXPECT_GE(bytes.size(), 4u);
  if (bytes.size() < 4) return out;
  const std::uint64_t size = read_le(bytes.data(), 4);
  EXPECT_EQ(size, bytes.size() - 4) << "UInt32 header = byte count of the data";
  const std::size_t width = type == "Float64" || type == "Int64" ? 8 : type == "Int32" ? 4 : 1;
  EXPECT_EQ(size % width, 0u);
  for (std::size_t i = 4; i + width <= bytes.size(); i += width) {
    const std::uint8_t* p = bytes.data() + i;
    const std::uint64_t u = read_le(p, width);
    if (type == "Float64")
      out.push_back(std::bit_cast<double>(u));
    else if (type == "Int64")
      out.push_back(static_cast<double>(static_cast<std::int64_t>(u)));
    else if (type == "Int32")
      out.push_back(static_cast<std::int32_t>(static_cast<std::uint32_t>(u)));
    else if (type == "UInt8")
      out.push_back(p[0]);
    else
      ADD_FAILURE() << "unexpected type " << type;
  }
  return out;
}

struct Array {
  std::string type;
  int components = 1;
  std::vector<double> values;
};

std::map<std::string, Array> arrays_in(const tinyxml2::XMLElement* parent) {
  std::map<std::string, Array> out;
  if (parent == nullptr) return out;
  for (auto* a = parent->FirstChildElement("DataArray"); a;
       a = a->NextSiblingElement("DataArray")) {
    Array x;
    x.type = a->Attribute("type");
    x.components = a->IntAttribute("NumberOfComponents", 1);
    x.values = values_of(a);
    out[a->Attribute("Name")] = x;
  }
  return out;
}

// One .vtp file as read back.
struct Vtp {
  std::string file_type, version, byte_order, header_type;
  double time = -1.0;
  int pieces = 0;
  long points = -1, lines = -1, verts = -1, polys = -1;
  std::map<std::string, Array> point_data, cell_data, geometry, line_cells, vert_cells, poly_cells;
};

Vtp read_vtp(const std::string& text) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.Parse(text.c_str(), text.size()), tinyxml2::XML_SUCCESS) << doc.ErrorStr();
  Vtp v;
  const auto* root = doc.FirstChildElement("VTKFile");
  if (root == nullptr) {
    ADD_FAILURE() << "no VTKFile element";
    return v;
  }
  v.file_type = root->Attribute("type");
  v.version = root->Attribute("version");
  v.byte_order = root->Attribute("byte_order");
  v.header_type = root->Attribute("header_type") ? root->Attribute("header_type") : "";
  const auto* poly = root->FirstChildElement("PolyData");
  const auto field = arrays_in(poly->FirstChildElement("FieldData"));
  if (field.count("TimeValue")) v.time = field.at("TimeValue").values.at(0);
  for (auto* p = poly->FirstChildElement("Piece"); p; p = p->NextSiblingElement("Piece"))
    ++v.pieces;
  const auto* piece = poly->FirstChildElement("Piece");
  v.points = piece->Int64Attribute("NumberOfPoints", -1);
  v.lines = piece->Int64Attribute("NumberOfLines", -1);
  v.verts = piece->Int64Attribute("NumberOfVerts", -1);
  v.polys = piece->Int64Attribute("NumberOfPolys", -1);
  v.point_data = arrays_in(piece->FirstChildElement("PointData"));
  v.cell_data = arrays_in(piece->FirstChildElement("CellData"));
  v.geometry = arrays_in(piece->FirstChildElement("Points"));
  v.line_cells = arrays_in(piece->FirstChildElement("Lines"));
  v.vert_cells = arrays_in(piece->FirstChildElement("Verts"));
  v.poly_cells = arrays_in(piece->FirstChildElement("Polys"));
  return v;
}

struct PvdItem {
  double time;
  std::string file;
};

std::vector<PvdItem> read_pvd(const fs::path& path) {
  const std::string text = read_text(path);
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.Parse(text.c_str(), text.size()), tinyxml2::XML_SUCCESS) << path;
  std::vector<PvdItem> out;
  const auto* root = doc.FirstChildElement("VTKFile");
  if (root == nullptr) return out;
  EXPECT_STREQ(root->Attribute("type"), "Collection");
  const auto* collection = root->FirstChildElement("Collection");
  for (auto* d = collection->FirstChildElement("DataSet"); d; d = d->NextSiblingElement("DataSet"))
    out.push_back({d->DoubleAttribute("timestep", -1.0), d->Attribute("file")});
  return out;
}

// --- Scenarios ----------------------------------------------------------------------------------

// A clamped 1 m cantilever of 10 segments with a tip force that bends it past yield.
ScenarioSpec cantilever(double duration) {
  ScenarioSpec spec = clamped_beam(10, duration);
  LoadSpec load;
  load.node = node_of("beam", -1);
  load.force = Vec3(0.0, 2000.0, -8000.0);
  spec.loads.push_back(load);
  return spec;
}

// Checks every array of a stem file against the model and the state it was written from.
void expect_matches_state(const Vtp& v, const Model& m, const State& s) {
  const auto nodes = static_cast<std::size_t>(m.node_count());
  const auto bonds = static_cast<std::size_t>(m.bond_count());
  EXPECT_EQ(v.file_type, "PolyData");
  EXPECT_EQ(v.version, "1.0");
  EXPECT_EQ(v.byte_order, "LittleEndian");
  EXPECT_EQ(v.header_type, "UInt32");
  EXPECT_EQ(v.pieces, 1);
  EXPECT_EQ(v.points, m.node_count());
  EXPECT_EQ(v.lines, m.bond_count());
  EXPECT_EQ(v.verts, 0);
  EXPECT_EQ(v.polys, 0);
  EXPECT_EQ(v.time, s.time);

  const std::vector<std::string> point_names = {"radius", "displacement", "velocity",
                                                "angular_velocity", "stem"};
  const std::vector<std::string> cell_names = {"normal_force", "shear_force", "bending_moment",
                                               "utilisation",  "yielded",     "broken",
                                               "plastic_work", "stem",        "bond"};
  for (const auto& n : point_names) ASSERT_TRUE(v.point_data.count(n)) << n;
  for (const auto& n : cell_names) ASSERT_TRUE(v.cell_data.count(n)) << n;
  EXPECT_EQ(v.point_data.size(), point_names.size());
  EXPECT_EQ(v.cell_data.size(), cell_names.size());
  for (const auto& n : {"radius", "displacement", "velocity", "angular_velocity"})
    EXPECT_EQ(v.point_data.at(n).type, "Float64") << n;
  for (const auto& n :
       {"normal_force", "shear_force", "bending_moment", "utilisation", "plastic_work"})
    EXPECT_EQ(v.cell_data.at(n).type, "Float64") << n;
  EXPECT_EQ(v.cell_data.at("yielded").type, "UInt8");
  EXPECT_EQ(v.cell_data.at("broken").type, "UInt8");
  EXPECT_EQ(v.cell_data.at("bond").type, "Int32");

  // Points and point data.
  const Array& xyz = v.geometry.at("Points");
  EXPECT_EQ(xyz.type, "Float64");
  EXPECT_EQ(xyz.components, 3);
  ASSERT_EQ(xyz.values.size(), 3 * nodes);
  for (const auto& n : {"displacement", "velocity", "angular_velocity"}) {
    EXPECT_EQ(v.point_data.at(n).components, 3) << n;
    ASSERT_EQ(v.point_data.at(n).values.size(), 3 * nodes) << n;
  }
  ASSERT_EQ(v.point_data.at("radius").values.size(), nodes);
  for (std::size_t n = 0; n < nodes; ++n) {
    EXPECT_EQ(v.point_data.at("radius").values[n], m.node_radius[n]);
    EXPECT_EQ(v.point_data.at("stem").values[n], m.node_stem[n]);
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = 3 * n + static_cast<std::size_t>(k);
      EXPECT_EQ(xyz.values[i], s.position[n](k)) << "node " << n;
      EXPECT_EQ(v.point_data.at("displacement").values[i],
                s.position[n](k) - m.node_initial_position[n](k))
          << "node " << n;
      EXPECT_EQ(v.point_data.at("velocity").values[i], s.velocity[n](k)) << "node " << n;
      EXPECT_EQ(v.point_data.at("angular_velocity").values[i], s.angular_velocity[n](k));
    }
  }

  // Lines: connectivity node_i, node_j per bond; offsets 2, 4, ...
  const Array& conn = v.line_cells.at("connectivity");
  const Array& offsets = v.line_cells.at("offsets");
  EXPECT_EQ(conn.type, "Int64");
  EXPECT_EQ(offsets.type, "Int64");
  ASSERT_EQ(conn.values.size(), 2 * bonds);
  ASSERT_EQ(offsets.values.size(), bonds);
  for (std::size_t b = 0; b < bonds; ++b) {
    EXPECT_EQ(conn.values[2 * b], m.bonds[b].node_i);
    EXPECT_EQ(conn.values[2 * b + 1], m.bonds[b].node_j);
    EXPECT_EQ(offsets.values[b], static_cast<double>(2 * (b + 1)));
  }

  // Cell data, one tuple per bond.
  for (const auto& n : cell_names) ASSERT_EQ(v.cell_data.at(n).values.size(), bonds) << n;
  for (std::size_t b = 0; b < bonds; ++b) {
    const BondState& st = s.bonds[b];
    const double moment = st.bending.moment.norm();
    EXPECT_EQ(v.cell_data.at("normal_force").values[b], st.normal_force);
    EXPECT_EQ(v.cell_data.at("shear_force").values[b], st.shear_force.norm());
    EXPECT_EQ(v.cell_data.at("bending_moment").values[b], moment);
    EXPECT_EQ(v.cell_data.at("utilisation").values[b], moment / m.bonds[b].bending.m_rupt);
    EXPECT_EQ(v.cell_data.at("yielded").values[b], st.bending.yielded ? 1.0 : 0.0);
    EXPECT_EQ(v.cell_data.at("broken").values[b], st.bending.broken ? 1.0 : 0.0);
    EXPECT_EQ(v.cell_data.at("plastic_work").values[b], st.bending.plastic_work);
    EXPECT_EQ(v.cell_data.at("bond").values[b], static_cast<double>(b));
    EXPECT_EQ(v.cell_data.at("stem").values[b],
              m.node_stem[static_cast<std::size_t>(m.bonds[b].node_i)]);
  }
}

// --- base64 -------------------------------------------------------------------------------------

TEST(Base64, EncodesTheTestVectorsOfRfc4648) {
  auto enc = [](const std::string& s) {
    return base64_encode(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foob"), "Zm9vYg==");
  EXPECT_EQ(enc("fooba"), "Zm9vYmE=");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
}

TEST(Base64, RoundTripsEveryByteValue) {
  std::vector<std::uint8_t> bytes(256 * 3 + 1);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 7 + 3);
  EXPECT_EQ(base64_decode(base64_encode(bytes.data(), bytes.size())), bytes);
}

// --- One file -----------------------------------------------------------------------------------

class VtpFormat : public ::testing::TestWithParam<VtkFormat> {};

TEST_P(VtpFormat, StemFileHoldsEveryNodeAndBondOfTheState) {
  const CompiledScenario sc = compile(cantilever(1.0));
  State s = sc.initial_state;
  for (int k = 0; k < 3000; ++k) step(sc.model, s);  // bent, moving, past yield near the clamp
  bool any_yielded = false;
  for (const BondState& b : s.bonds) any_yielded = any_yielded || b.bending.yielded;
  ASSERT_TRUE(any_yielded) << "the test wants both values of the yielded flag";
  ASSERT_GT(s.velocity.back().norm(), 0.0);
  const std::string text = vtp_document(stem_piece(sc.model, s), s.time, GetParam());
  expect_matches_state(read_vtp(text), sc.model, s);
}

TEST_P(VtpFormat, BrokenBondsStayAsLinesFlaggedBroken) {
  const CompiledScenario sc = compile(breaking_bond(0.02));
  State s = sc.initial_state;
  while (s.failures.empty() && s.step < sc.step_count) step(sc.model, s);
  ASSERT_TRUE(s.bonds[0].bending.broken);
  const Vtp v = read_vtp(vtp_document(stem_piece(sc.model, s), s.time, GetParam()));
  EXPECT_EQ(v.lines, 1);
  EXPECT_EQ(v.cell_data.at("broken").values, std::vector<double>{1.0});
  expect_matches_state(v, sc.model, s);
}

INSTANTIATE_TEST_SUITE_P(Vtk, VtpFormat, ::testing::Values(VtkFormat::Binary, VtkFormat::Ascii),
                         [](const ::testing::TestParamInfo<VtkFormat>& p) {
                           return p.param == VtkFormat::Binary ? "Binary" : "Ascii";
                         });

TEST(Vtp, FormatAttributeOfEveryArrayIsTheOneAsked) {
  const CompiledScenario sc = compile(cantilever(1.0));
  for (const VtkFormat f : {VtkFormat::Binary, VtkFormat::Ascii}) {
    const std::string text = vtp_document(stem_piece(sc.model, sc.initial_state), 0.0, f);
    tinyxml2::XMLDocument doc;
    ASSERT_EQ(doc.Parse(text.c_str(), text.size()), tinyxml2::XML_SUCCESS);
    const auto* piece =
        doc.FirstChildElement("VTKFile")->FirstChildElement("PolyData")->FirstChildElement("Piece");
    int count = 0;
    for (const char* group : {"PointData", "CellData", "Points", "Lines"})
      for (auto* a = piece->FirstChildElement(group)->FirstChildElement("DataArray"); a;
           a = a->NextSiblingElement("DataArray")) {
        EXPECT_STREQ(a->Attribute("format"), f == VtkFormat::Binary ? "binary" : "ascii");
        ++count;
      }
    EXPECT_EQ(count, 5 + 9 + 1 + 2);
  }
}

TEST(Vtp, ArraysOfTheWrongLengthAreRefused) {
  VtpPiece p;
  p.points = {Vec3::Zero(), Vec3::UnitX()};
  p.point_data.push_back({"radius", 1, std::vector<double>{1.0}});
  EXPECT_THROW(vtp_document({p}, 0.0, VtkFormat::Binary), std::logic_error);
  p.point_data.clear();
  p.lines.add({0, 2});  // no point 2
  EXPECT_THROW(vtp_document({p}, 0.0, VtkFormat::Ascii), std::logic_error);
}

// --- The series of a run ------------------------------------------------------------------------

struct SeriesRun {
  CompiledScenario sc;
  RunResult result;
};

SeriesRun run_with_vtk(const TempDir& dir, double interval, VtkFormat format) {
  ScenarioSpec spec = breaking_bond(0.02);
  spec.output.vtk_interval = interval;
  spec.output.vtk_format = format;
  SeriesRun r{compile(spec), {}};
  RunOptions options;
  r.result = run_with_paraview(r.sc, dir.path().string(), options);
  return r;
}

TEST(VtkSeries, PvdListsOneFramePerIntervalWithIncreasingTimesUpToTheLastStep) {
  const TempDir dir;
  const double interval = 2.5e-3;
  const SeriesRun r = run_with_vtk(dir, interval, VtkFormat::Binary);
  const double dt = r.sc.model.time_step;
  ASSERT_EQ(r.result.final_state.failures.size(), 1u);
  const fs::path folder = dir.path() / "paraview";
  const std::vector<PvdItem> items = read_pvd(folder / "stems.pvd");

  // Every .vtp of the folder is listed, once.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(folder)) files += e.path().extension() == ".vtp";
  EXPECT_EQ(items.size(), files);
  ASSERT_GE(items.size(), 3u);

  // t = 0, then the first step at or after each multiple of the interval, then the last step.
  EXPECT_EQ(items.front().time, 0.0);
  EXPECT_DOUBLE_EQ(items.back().time, r.result.end_time);
  for (std::size_t k = 1; k < items.size(); ++k) {
    EXPECT_GT(items[k].time, items[k - 1].time) << "frame " << k;
    if (k + 1 < items.size()) {
      EXPECT_GE(items[k].time, static_cast<double>(k) * interval * (1 - 1e-9)) << "frame " << k;
      EXPECT_LT(items[k].time, static_cast<double>(k) * interval + dt * (1 + 1e-9))
          << "frame " << k;
    }
  }
  const auto multiples = static_cast<std::size_t>(std::floor(r.result.end_time / interval + 1e-9));
  EXPECT_GE(items.size(), multiples + 1);
  EXPECT_LE(items.size(), multiples + 2);

  // Each frame: its file, its time, the bond intact before the failure and broken after it.
  const double failure = r.result.final_state.failures.front().time;
  for (const PvdItem& item : items) {
    ASSERT_TRUE(fs::is_regular_file(folder / item.file)) << item.file;
    const Vtp v = read_vtp(read_text(folder / item.file));
    EXPECT_EQ(v.time, item.time) << item.file;
    EXPECT_EQ(v.points, 2);
    EXPECT_EQ(v.lines, 1) << "a broken bond stays as a line";
    EXPECT_EQ(v.cell_data.at("broken").values.at(0), item.time >= failure ? 1.0 : 0.0) << item.file;
  }
  // The last frame is the final state.
  expect_matches_state(read_vtp(read_text(folder / items.back().file)), r.sc.model,
                       r.result.final_state);
}

// stems_NNNNNN.vtp, six digits.
bool is_frame_name(const std::string& name) {
  if (name.size() != 16 || name.rfind("stems_", 0) != 0 || name.substr(12) != ".vtp") return false;
  return name.substr(6, 6).find_first_not_of("0123456789") == std::string::npos;
}

TEST(VtkSeries, AFreshRunRemovesTheFramesOfAnEarlierRunInTheFolder) {
  const TempDir dir;
  fs::create_directories(dir.path() / "paraview");
  for (const char* name : {"stems_000099.vtp", "stems_1.vtp", "mine.vtp", "stems_00009x.vtp"})
    std::ofstream(dir.path() / "paraview" / name) << "x";
  const SeriesRun r = run_with_vtk(dir, 5e-3, VtkFormat::Binary);
  EXPECT_FALSE(fs::exists(dir.path() / "paraview" / "stems_000099.vtp"));
  for (const char* name : {"stems_1.vtp", "mine.vtp", "stems_00009x.vtp"})
    EXPECT_TRUE(fs::exists(dir.path() / "paraview" / name)) << name << " is not a frame";
  std::size_t frames = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "paraview"))
    frames += is_frame_name(e.path().filename().string());
  EXPECT_EQ(frames, read_pvd(dir.path() / "paraview" / "stems.pvd").size());
}

TEST(VtkSeries, AsciiFramesHoldTheSameState) {
  const TempDir dir;
  const SeriesRun r = run_with_vtk(dir, 5e-3, VtkFormat::Ascii);
  const fs::path folder = dir.path() / "paraview";
  const std::vector<PvdItem> items = read_pvd(folder / "stems.pvd");
  ASSERT_GE(items.size(), 2u);
  const std::string text = read_text(folder / items.back().file);
  EXPECT_EQ(text.find("format=\"binary\""), std::string::npos);
  expect_matches_state(read_vtp(text), r.sc.model, r.result.final_state);
}

TEST(VtkSeries, NothingIsWrittenWithoutAnIntervalOrWithoutAFolder) {
  const TempDir dir;
  RunOptions options;
  run_with_paraview(compile(breaking_bond(0.005)), dir.path().string(), options);  // no vtk_interval
  EXPECT_FALSE(fs::exists(dir.path() / "paraview"));

  ScenarioSpec spec = breaking_bond(0.005);
  spec.output.vtk_interval = 1e-3;
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  run(compile(spec));  // no output_dir
  fs::current_path(cwd);
  EXPECT_FALSE(fs::exists(dir.path() / "paraview"));
}

TEST(VtkSeries, CollectionIsWrittenEvenWhenFinishIsNotCalled) {
  const TempDir dir;
  const CompiledScenario sc = compile(breaking_bond(0.005));
  State s = sc.initial_state;
  {
    VtkSeries series(dir.path().string(), 1e-4, VtkFormat::Binary, sc.model, s);
    for (int k = 0; k < 25; ++k) {
      step(sc.model, s);
      series.sample(sc.model, s, false);
    }
    // leaves the scope as a run that threw would
  }
  const std::vector<PvdItem> items = read_pvd(dir.path() / "paraview" / "stems.pvd");
  EXPECT_EQ(items.size(), 3u) << "t = 0, 1e-4, 2e-4 with dt = 1e-5";
}

TEST(Pvd, AnXmlReaderReadsBackWhatItWrites) {
  const TempDir dir;
  const std::vector<PvdEntry> entries = {{0.0, "stems_000000.vtp"},
                                         {0.1 + 1e-17, "stems_000001.vtp"},
                                         {1.0 / 3.0, "stems_000002.vtp"}};
  test::write_text(dir.path() / "stems.pvd", pvd_document(entries));
  const std::vector<PvdItem> back = read_pvd(dir.path() / "stems.pvd");
  ASSERT_EQ(back.size(), entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    EXPECT_EQ(back[k].time, entries[k].time) << "times round-trip exactly";
    EXPECT_EQ(back[k].file, entries[k].file);
  }
}

TEST(VtkSeries, CollectionIsUpToDateDuringTheRun) {
  const TempDir dir;
  const CompiledScenario sc = compile(breaking_bond(0.005));
  State s = sc.initial_state;
  VtkSeries series(dir.path().string(), 1e-4, VtkFormat::Binary, sc.model, s);
  for (int k = 0; k < 100; ++k) {
    step(sc.model, s);
    series.sample(sc.model, s, false);
    const auto listed = read_pvd(dir.path() / "paraview" / "stems.pvd").size();
    const auto written = series.stem_entries().size();
    ASSERT_LE(listed, written);
    EXPECT_GE(listed, written - written / 8 - 1) << "at most an eighth behind";
  }
  series.finish();
  EXPECT_EQ(read_pvd(dir.path() / "paraview" / "stems.pvd").size(), 11u);
}

// Resumed from a checkpoint between two frames (6 ms) and at the time of a frame (5 ms).
// --- Bodies and contacts -----------------------------------------------------------------------

// A sphere dropped on a stem that lies on two cylinder supports, above a ground plane.
constexpr const char* kBodiesScenario = R"([simulation]
duration = 0.004
gravity = [0, 0, -9.81]

[materials.wood]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 51e6
elastic_limit_ratio = 0.6

[[stems]]
name = "stem"
material = "wood"
start = [0, 0, 0]
end = [1.2, 0, 0]
diameter = 0.08
segments = 12

[[bodies]]
name = "left"
shape = "cylinder"
material = "steel"
position = [0.1, 0, -0.06]
radius = 0.02
axis = [0, 1, 0]
length = 0.2

[[bodies]]
name = "right"
shape = "cylinder"
material = "steel"
position = [1.1, 0, -0.06]
radius = 0.02
axis = [0, 1, 0]
length = 0.2

[[bodies]]
name = "ground"
shape = "plane"
material = "steel"
position = [0, 0, -0.5]
normal = [0, 0, 1]

[[bodies]]
name = "ball"
shape = "sphere"
material = "steel"
position = [0.6, 0, 0.1]
radius = 0.05
motion = "free"
density = 7800
velocity = [0, 0, -3]

[[contact_laws]]
materials = ["steel", "wood"]
law = "linear"
stiffness = 2e7
restitution = 0.5
friction = 0.3

[output]
vtk_interval = 1e-3
)";

CompiledScenario bodies_scenario() { return compile(parse_scenario(kBodiesScenario, "bodies.toml")); }

// The state of the bodies scenario once the ball has hit the stem.
State bodies_state_in_contact(const CompiledScenario& sc) {
  State s = sc.initial_state;
  while (s.time < 0.02 && s.contacts.active.size() < 3) step(sc.model, s);
  return s;
}

TEST_P(VtpFormat, BodyFileHasASphereVertexAPlaneQuadAndCylinderPrisms) {
  const CompiledScenario sc = bodies_scenario();
  const Model& m = sc.model;
  const State s = bodies_state_in_contact(sc);
  ASSERT_EQ(m.body_count(), 4);
  const Vtp v = read_vtp(vtp_document(body_piece(m, s, 3.0), s.time, GetParam()));
  const long prism_points = 2 * kCylinderSides, prism_faces = kCylinderSides + 2;
  EXPECT_EQ(v.points, 2 * prism_points + 4 + 1);
  EXPECT_EQ(v.verts, 1);
  EXPECT_EQ(v.polys, 2 * prism_faces + 1);
  EXPECT_EQ(v.lines, 0);
  const Array& xyz = v.geometry.at("Points");
  const Array& radius = v.point_data.at("radius");
  const Array& point_body = v.point_data.at("body");
  ASSERT_EQ(xyz.values.size(), 3 * static_cast<std::size_t>(v.points));
  ASSERT_EQ(radius.values.size(), static_cast<std::size_t>(v.points));
  ASSERT_EQ(v.point_data.at("velocity").values.size(), 3 * static_cast<std::size_t>(v.points));
  auto point = [&](std::size_t i) { return Vec3(xyz.values[3 * i], xyz.values[3 * i + 1], xyz.values[3 * i + 2]); };
  for (std::size_t i = 0; i < radius.values.size(); ++i) {
    const auto b = static_cast<std::size_t>(point_body.values[i]);
    ASSERT_LT(b, m.bodies.size());
    const BodyParams& bp = m.bodies[b];
    const Vec3 x = point(i), c = s.body_position[b];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(v.point_data.at("velocity").values[3 * i + k], s.body_velocity[b](k));
    switch (bp.shape) {
      case BodyShape::Sphere:  // the centre
        EXPECT_EQ(radius.values[i], bp.radius);
        EXPECT_EQ(x, c);
        break;
      case BodyShape::Plane:  // on the plane, a corner of a 3 m square
        EXPECT_EQ(radius.values[i], 0.0);
        EXPECT_NEAR((x - c).dot(bp.axis), 0.0, 1e-12);
        EXPECT_NEAR(((x - c) - (x - c).dot(bp.axis) * bp.axis - Vec3(0.6, 0, 0)).norm(), 1.5 * std::sqrt(2.0), 1e-12);
        break;
      case BodyShape::Cylinder: {  // on the mantle, at an end
        EXPECT_EQ(radius.values[i], bp.radius);
        const double along = (x - c).dot(bp.axis);
        EXPECT_NEAR(std::abs(along), 0.5 * bp.length, 1e-12);
        EXPECT_NEAR((x - c - along * bp.axis).norm(), bp.radius, 1e-12);
        break;
      }
      case BodyShape::Clump: {  // the centre of one of its spheres, with that sphere's radius
        bool found = false;
        for (std::int32_t k = 0; k < bp.sphere_count; ++k) {
          const auto j = static_cast<std::size_t>(bp.first_sphere + k);
          found = found || ((c + s.body_orientation[b] * m.body_sphere_offset[j] - x).norm() < 1e-12 &&
                            radius.values[i] == m.body_sphere_radius[j]);
        }
        EXPECT_TRUE(found) << "point " << i;
        break;
      }
      case BodyShape::Terrain: ADD_FAILURE() << "a terrain is not in the bodies' frames"; break;
    }
  }
  // The sphere's vertex cell comes first; every cell carries its body's contact force.
  EXPECT_EQ(v.vert_cells.at("connectivity").values.size(), 1u);
  const Array& polys = v.poly_cells.at("connectivity");
  const Array& offsets = v.poly_cells.at("offsets");
  ASSERT_EQ(offsets.values.size(), static_cast<std::size_t>(v.polys));
  EXPECT_EQ(offsets.values.back(), static_cast<double>(polys.values.size()));
  EXPECT_EQ(polys.values.size(), 4u + 2 * (2 * kCylinderSides + 4 * kCylinderSides));
  const Array& cell_body = v.cell_data.at("body");
  ASSERT_EQ(cell_body.values.size(), static_cast<std::size_t>(v.verts + v.polys));
  EXPECT_EQ(m.bodies[static_cast<std::size_t>(cell_body.values[0])].shape, BodyShape::Sphere);
  bool any_force = false;
  for (std::size_t c = 0; c < cell_body.values.size(); ++c) {
    const auto b = static_cast<std::size_t>(cell_body.values[c]);
    EXPECT_EQ(v.cell_data.at("shape").values[c], static_cast<double>(m.bodies[b].shape));
    EXPECT_EQ(v.cell_data.at("free").values[c], m.bodies[b].free ? 1.0 : 0.0);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(v.cell_data.at("contact_force").values[3 * c + k], s.body_contact_force[b](k));
    any_force = any_force || s.body_contact_force[b].norm() > 0.0;
  }
  EXPECT_TRUE(any_force) << "the ball and the supports carry the stem";
  // The first prism: its two caps (the plane quad comes after both prisms, in body order), then
  // its sides, each a quad of two neighbouring mantle points at each end.
  EXPECT_EQ(offsets.values[0], kCylinderSides);
  EXPECT_EQ(offsets.values[1] - offsets.values[0], kCylinderSides);
  const auto side = static_cast<std::size_t>(offsets.values[1]);
  EXPECT_EQ(offsets.values[2] - offsets.values[1], 4.0);
  const Vec3 a0 = point(static_cast<std::size_t>(polys.values[side])), a1 = point(static_cast<std::size_t>(polys.values[side + 1]));
  const Vec3 b1 = point(static_cast<std::size_t>(polys.values[side + 2]));
  EXPECT_NEAR((a1 - a0).norm(), 2 * 0.02 * std::sin(std::numbers::pi / kCylinderSides), 1e-12);
  EXPECT_NEAR((b1 - a1).norm(), 0.2, 1e-12);
}

TEST_P(VtpFormat, ContactFileHasAVertexWithItsForcesPerActiveContact) {
  const CompiledScenario sc = bodies_scenario();
  const State s = bodies_state_in_contact(sc);
  const std::vector<Contact>& active = s.contacts.active;
  ASSERT_GE(active.size(), 3u) << "ball on the stem, stem on both supports";
  const Vtp v = read_vtp(vtp_document(contact_piece(sc.model, s), s.time, GetParam()));
  const std::size_t n = active.size();
  EXPECT_EQ(v.points, static_cast<long>(n));
  EXPECT_EQ(v.verts, static_cast<long>(n));
  for (const char* name : {"force", "normal"}) {
    EXPECT_EQ(v.point_data.at(name).components, 3);
    ASSERT_EQ(v.point_data.at(name).values.size(), 3 * n);
  }
  for (const char* name : {"normal_force", "tangential_force", "overlap", "collider_a", "collider_b"})
    ASSERT_EQ(v.point_data.at(name).values.size(), n) << name;
  double normal_sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Contact& c = active[k];
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(v.geometry.at("Points").values[3 * k + d], c.point(d));
      EXPECT_EQ(v.point_data.at("force").values[3 * k + d], c.force(d));
      EXPECT_EQ(v.point_data.at("normal").values[3 * k + d], c.normal(d));
    }
    // The split into normal and tangential parts puts the force back together.
    const double fn = v.point_data.at("normal_force").values[k];
    const double ft = v.point_data.at("tangential_force").values[k];
    EXPECT_NEAR(std::hypot(fn, ft), c.force.norm(), 1e-9 * c.force.norm());
    EXPECT_GT(fn, 0.0) << "contacts push";
    EXPECT_EQ(v.point_data.at("overlap").values[k], c.overlap);
    EXPECT_EQ(v.point_data.at("collider_a").values[k], c.a);
    EXPECT_EQ(v.point_data.at("collider_b").values[k], c.b);
    normal_sum += fn;
  }
  EXPECT_GT(normal_sum, 0.0);
}

TEST(VtkSeriesFiles, AScenarioWithBodiesAndContactsWritesThreeCollectionsOfTheSameFrames) {
  const TempDir dir;
  const CompiledScenario sc = bodies_scenario();
  RunOptions options;
  const RunResult r = run_with_paraview(sc, dir.path().string(), options);
  EXPECT_EQ(r.paraview_collections,
            (std::vector<std::string>{"paraview/stems.pvd", "paraview/bodies.pvd", "paraview/contacts.pvd"}));
  EXPECT_EQ(r.paraview_frames, 5u) << "t = 0, 1, 2, 3, 4 ms";
  std::vector<double> times;
  for (const std::string kind : {"stems", "bodies", "contacts"}) {
    const std::vector<PvdItem> items = read_pvd(dir.path() / "paraview" / (kind + ".pvd"));
    ASSERT_EQ(items.size(), r.paraview_frames) << kind;
    for (std::size_t k = 0; k < items.size(); ++k) {
      EXPECT_EQ(items[k].file, fmt::format("{}_{:06d}.vtp", kind, k));
      const Vtp v = read_vtp(read_text(dir.path() / "paraview" / items[k].file));
      EXPECT_EQ(v.time, items[k].time);
      if (kind == "stems") {
        times.push_back(items[k].time);
      } else {
        EXPECT_EQ(items[k].time, times.at(k)) << kind << " frame " << k;
      }
      if (kind == "contacts" && k == 1) {
        EXPECT_GE(v.points, 2) << "the stem rests on both supports at t = 1 ms";
      }
    }
  }
  const Vtp last = read_vtp(read_text(dir.path() / "paraview" / "contacts_000004.vtp"));
  EXPECT_EQ(last.points, static_cast<long>(r.final_state.contacts.active.size()));
}

TEST(VtkSeriesFiles, AStemOnlyScenarioWritesNoBodyOrContactCollections) {
  const TempDir dir;
  ScenarioSpec spec = cantilever(0.002);
  spec.output.vtk_interval = 1e-3;
  RunOptions options;
  const RunResult r = run_with_paraview(compile(spec), dir.path().string(), options);
  EXPECT_EQ(r.paraview_collections, (std::vector<std::string>{"paraview/stems.pvd"}));
  EXPECT_FALSE(fs::exists(dir.path() / "paraview" / "bodies.pvd"));
  EXPECT_FALSE(fs::exists(dir.path() / "paraview" / "contacts.pvd"));
  EXPECT_FALSE(fs::exists(dir.path() / "paraview" / "anchors.pvd"));
  EXPECT_FALSE(fs::exists(dir.path() / "paraview" / "cables.pvd"));
}

// --- Anchors and cables ------------------------------------------------------------------------

// Two stumps anchored at their base, their tops tied by a cable that breaks; the second top also
// tied to a fixed point by a cable that stays slack. A load pushes the first stump away from the
// second: the cable between them stretches and breaks, then the first anchor yields and lets go.
// A ground plane with a contact law gives the run the bodies and contacts collections too.
constexpr const char* kStructuresScenario = R"([simulation]
duration = 0.22

[materials.spruce]
youngs_modulus = 13e9
density = 900
modulus_of_rupture = 50e6
elastic_limit_ratio = 0.6

[[stems]]
name = "a"
material = "spruce"
start = [0, 0, 0.15]
end = [0, 0, 1.65]
diameter = 0.3
segments = 3

[[stems]]
name = "b"
material = "spruce"
start = [2, 0, 0.15]
end = [2, 0, 1.65]
diameter = 0.3
segments = 3

[[anchors]]
stem = "a"
node = 0
stiffness = 2e6
yield_moment = 1e4
plastic_stiffness = 2e5
failure_rotation = 0.03

[[anchors]]
stem = "b"
node = 0
stiffness = 3e6
yield_moment = 2e4
failure_rotation = 0.05

[[cables]]
stem = "a"
node = -1
to_stem = "b"
to_node = -1
stiffness = 2e5
breaking_force = 1e3

[[cables]]
stem = "b"
node = -1
anchor_point = [4, 0, 1.65]
stiffness = 1e5
breaking_force = 1e5
rest_length = 3

[[loads]]
stem = "a"
node = -1
force = [-3e4, 0, 0]
ramp = { times = [0, 0.5], values = [0, 1] }

[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0, 0, 1]

[[contact_laws]]
materials = ["spruce", "soil"]
law = "linear"
stiffness = 1e6
restitution = 0.2
friction = 0.6

[output]
vtk_interval = 0.05
)";

CompiledScenario structures_scenario() {
  return compile(parse_scenario(kStructuresScenario, "structures.toml"));
}

// The overturning rotation |phi_o| of a node from its initial orientation, computed here from the
// angle and axis of q0^-1 q (physics/anchor.hpp: phi = log(q0^-1 q), phi_o its body y, z part).
double overturning_rotation(const Model& m, const State& s, NodeIndex node) {
  const auto i = static_cast<std::size_t>(node);
  const Eigen::AngleAxisd turn(m.node_initial_orientation[i].conjugate() * s.orientation[i]);
  const Vec3 phi = turn.angle() * turn.axis();
  return std::hypot(phi.y(), phi.z());
}

// Checks an anchors file: a vertex per anchor at its node, with the law's state.
void expect_anchors_match(const Vtp& v, const Model& m, const State& s) {
  const std::size_t n = m.anchors.size();
  EXPECT_EQ(v.points, static_cast<long>(n));
  EXPECT_EQ(v.verts, static_cast<long>(n));
  EXPECT_EQ(v.lines, 0);
  EXPECT_EQ(v.polys, 0);
  EXPECT_EQ(v.time, s.time);
  const std::vector<std::string> names = {"moment", "rotation", "plastic_rotation", "utilisation",
                                          "reaction_force", "yielded", "released", "stem", "node",
                                          "anchor"};
  for (const auto& name : names) ASSERT_TRUE(v.point_data.count(name)) << name;
  EXPECT_EQ(v.point_data.size(), names.size());
  EXPECT_EQ(v.point_data.at("released").type, "UInt8");
  EXPECT_EQ(v.point_data.at("yielded").type, "UInt8");
  EXPECT_EQ(v.point_data.at("moment").type, "Float64");
  EXPECT_EQ(v.point_data.at("anchor").type, "Int32");
  EXPECT_EQ(v.point_data.at("reaction_force").components, 3);
  ASSERT_EQ(v.vert_cells.at("connectivity").values.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    const AnchorParams& a = m.anchors[k];
    const AnchorState& st = s.anchors[k];
    const auto node = static_cast<std::size_t>(a.node);
    EXPECT_EQ(v.vert_cells.at("connectivity").values[k], static_cast<double>(k));
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(v.geometry.at("Points").values[3 * k + static_cast<std::size_t>(d)], s.position[node](d));
      EXPECT_EQ(v.point_data.at("reaction_force").values[3 * k + static_cast<std::size_t>(d)],
                st.reaction_force(d));
    }
    const double moment = v.point_data.at("moment").values[k];
    EXPECT_EQ(moment, st.law.moment.norm());
    EXPECT_EQ(v.point_data.at("utilisation").values[k], moment / a.law.yield_moment);
    EXPECT_EQ(v.point_data.at("plastic_rotation").values[k], st.law.plastic_rotation.norm());
    EXPECT_EQ(v.point_data.at("yielded").values[k], st.law.yielded ? 1.0 : 0.0);
    EXPECT_EQ(v.point_data.at("released").values[k], st.law.released ? 1.0 : 0.0);
    EXPECT_EQ(v.point_data.at("stem").values[k], m.node_stem[node]);
    EXPECT_EQ(v.point_data.at("node").values[k], a.node);
    EXPECT_EQ(v.point_data.at("anchor").values[k], static_cast<double>(k));
    if (!st.law.released) {  // the rotation the anchor last measured is the node's own
      EXPECT_NEAR(v.point_data.at("rotation").values[k], overturning_rotation(m, s, a.node), 1e-12);
    }
  }
}

// Checks a cables file: a line of two points of its own per cable, from its node to its other end.
void expect_cables_match(const Vtp& v, const Model& m, const State& s) {
  const std::size_t n = m.cables.size();
  EXPECT_EQ(v.points, static_cast<long>(2 * n));
  EXPECT_EQ(v.lines, static_cast<long>(n));
  EXPECT_EQ(v.verts, 0);
  EXPECT_EQ(v.time, s.time);
  const std::vector<std::string> cell_names = {"tension", "peak_tension", "extension", "broken",
                                               "cable"};
  for (const auto& name : cell_names) ASSERT_TRUE(v.cell_data.count(name)) << name;
  EXPECT_EQ(v.cell_data.size(), cell_names.size());
  EXPECT_EQ(v.cell_data.at("broken").type, "UInt8");
  EXPECT_EQ(v.cell_data.at("tension").type, "Float64");
  ASSERT_EQ(v.point_data.at("cable").values.size(), 2 * n);
  const Array& conn = v.line_cells.at("connectivity");
  ASSERT_EQ(conn.values.size(), 2 * n);
  const Array& xyz = v.geometry.at("Points");
  auto point = [&](std::size_t i) {
    return Vec3(xyz.values[3 * i], xyz.values[3 * i + 1], xyz.values[3 * i + 2]);
  };
  for (std::size_t k = 0; k < n; ++k) {
    const CableParams& c = m.cables[k];
    const CableState& st = s.cables[k];
    const Vec3 a = point(static_cast<std::size_t>(conn.values[2 * k]));
    const Vec3 b = point(static_cast<std::size_t>(conn.values[2 * k + 1]));
    EXPECT_EQ(a, s.position[static_cast<std::size_t>(c.node)]);
    EXPECT_EQ(b, c.to_node >= 0 ? s.position[static_cast<std::size_t>(c.to_node)] : c.anchor_point);
    EXPECT_EQ(v.point_data.at("cable").values[2 * k], static_cast<double>(k));
    EXPECT_EQ(v.point_data.at("cable").values[2 * k + 1], static_cast<double>(k));
    const double extension = v.cell_data.at("extension").values[k];
    EXPECT_NEAR(extension, (b - a).norm() - c.rest_length, 1e-12);
    EXPECT_EQ(v.cell_data.at("broken").values[k], st.broken ? 1.0 : 0.0);
    EXPECT_EQ(v.cell_data.at("peak_tension").values[k], st.peak_force);
    EXPECT_EQ(v.cell_data.at("cable").values[k], static_cast<double>(k));
    // F = k (d - L0) when stretched, nothing when slack or broken (the cable's law).
    const double tension = v.cell_data.at("tension").values[k];
    if (st.broken || extension <= 0.0)
      EXPECT_EQ(tension, 0.0) << "cable " << k;
    else
      EXPECT_NEAR(tension, c.stiffness * extension, 1e-9 * c.stiffness * extension) << "cable " << k;
  }
}

TEST_P(VtpFormat, AnchorAndCableFilesFollowTheLawsThroughTheBreakAndTheRelease) {
  const CompiledScenario sc = structures_scenario();
  const Model& m = sc.model;
  ASSERT_EQ(m.anchors.size(), 2u);
  ASSERT_EQ(m.cables.size(), 2u);
  // The rest lengths: the initial distance of the tied tops, the given 3 m of the slack one.
  EXPECT_NEAR(m.cables[0].rest_length, 2.0, 1e-12);
  EXPECT_EQ(m.cables[1].rest_length, 3.0);
  State s = sc.initial_state;
  // Elastic: the first cable taut, the second slack, both anchors below their yield.
  while (s.cables[0].force < 200.0) step(m, s);
  ASSERT_FALSE(s.anchors[0].law.yielded);
  {
    const Vtp anchors = read_vtp(vtp_document(anchor_piece(m, s), s.time, GetParam()));
    expect_anchors_match(anchors, m, s);
    for (std::size_t k = 0; k < 2; ++k) {  // M = k_root |phi_o| below the yield
      EXPECT_GT(anchors.point_data.at("rotation").values[k], 0.0);
      EXPECT_NEAR(anchors.point_data.at("moment").values[k],
                  m.anchors[k].law.stiffness * overturning_rotation(m, s, m.anchors[k].node),
                  1e-6 * anchors.point_data.at("moment").values[k]);
      EXPECT_EQ(anchors.point_data.at("released").values[k], 0.0);
    }
    const Vtp cables = read_vtp(vtp_document(cable_piece(m, s), s.time, GetParam()));
    expect_cables_match(cables, m, s);
    EXPECT_GT(cables.cell_data.at("tension").values[0], 0.0);
    EXPECT_LT(cables.cell_data.at("extension").values[1], -0.5) << "about 1 m slack";
    EXPECT_EQ(cables.cell_data.at("broken").values[0], 0.0);
  }
  // The first cable breaks, then the first anchor yields and lets go.
  while (!s.anchors[0].law.released && s.time < 0.5) step(m, s);
  ASSERT_TRUE(s.cables[0].broken);
  ASSERT_TRUE(s.anchors[0].law.released);
  ASSERT_FALSE(s.anchors[1].law.released);
  {
    const Vtp anchors = read_vtp(vtp_document(anchor_piece(m, s), s.time, GetParam()));
    expect_anchors_match(anchors, m, s);
    EXPECT_EQ(anchors.point_data.at("released").values[0], 1.0);
    EXPECT_EQ(anchors.point_data.at("yielded").values[0], 1.0);
    EXPECT_EQ(anchors.point_data.at("moment").values[0], 0.0) << "a released anchor holds nothing";
    for (int d = 0; d < 3; ++d) EXPECT_EQ(anchors.point_data.at("reaction_force").values[static_cast<std::size_t>(d)], 0.0);
    EXPECT_GT(anchors.point_data.at("plastic_rotation").values[0], 0.0);
    const Vtp cables = read_vtp(vtp_document(cable_piece(m, s), s.time, GetParam()));
    expect_cables_match(cables, m, s);
    EXPECT_EQ(cables.cell_data.at("broken").values[0], 1.0);
    EXPECT_EQ(cables.cell_data.at("tension").values[0], 0.0);
    EXPECT_GE(cables.cell_data.at("peak_tension").values[0], 1e3) << "it broke at its strength";
  }
}

TEST(VtkSeriesFiles, AScenarioWithAnchorsAndCablesAddsTheirCollectionsAfterTheOthers) {
  const TempDir dir;
  const CompiledScenario sc = structures_scenario();
  const RunResult r = run_with_paraview(sc, dir.path().string(), RunOptions{});
  EXPECT_EQ(r.paraview_collections,
            (std::vector<std::string>{"paraview/stems.pvd", "paraview/bodies.pvd",
                                      "paraview/contacts.pvd", "paraview/anchors.pvd",
                                      "paraview/cables.pvd"}));
  const std::vector<PvdItem> stems = read_pvd(dir.path() / "paraview" / "stems.pvd");
  ASSERT_GE(stems.size(), 5u) << "t = 0, every 50 ms, the last step";
  for (const std::string kind : {"anchors", "cables"}) {
    const std::vector<PvdItem> items = read_pvd(dir.path() / "paraview" / (kind + ".pvd"));
    ASSERT_EQ(items.size(), stems.size()) << kind;
    for (std::size_t k = 0; k < items.size(); ++k) {
      EXPECT_EQ(items[k].file, fmt::format("{}_{:06d}.vtp", kind, k));
      EXPECT_EQ(items[k].time, stems[k].time) << kind << " frame " << k;
      EXPECT_EQ(read_vtp(read_text(dir.path() / "paraview" / items[k].file)).time, items[k].time);
    }
  }
  // The last frames are the final state's.
  expect_anchors_match(read_vtp(read_text(dir.path() / "paraview" /
                                          read_pvd(dir.path() / "paraview" / "anchors.pvd").back().file)),
                       sc.model, r.final_state);
  expect_cables_match(read_vtp(read_text(dir.path() / "paraview" /
                                         read_pvd(dir.path() / "paraview" / "cables.pvd").back().file)),
                      sc.model, r.final_state);
}

class VtkResume : public ::testing::TestWithParam<double> {};

TEST_P(VtkResume, AResumedRunKeepsTheEarlierFramesAndNumbersOn) {
  const TempDir dir;
  ScenarioSpec spec = breaking_bond(0.02);
  spec.output.vtk_interval = 2.5e-3;
  const CompiledScenario sc = compile(spec);
  // The whole run, keeping the snapshot of the first checkpoint to resume from.
  std::optional<RunSnapshot> snapshot;
  RunOptions options;
  options.checkpoint_interval = GetParam();
  options.on_checkpoint = [&](const RunSnapshot& at) {
    if (!snapshot) snapshot = at;
  };
  const RunResult whole = run_with_paraview(sc, dir.path().string(), options);
  const fs::path pvd = dir.path() / "paraview" / "stems.pvd";
  const std::vector<PvdItem> before = read_pvd(pvd);
  ASSERT_TRUE(snapshot);
  ASSERT_GT(snapshot->state.step, 0);

  // Resume from the checkpoint into the same folder: the collection comes out the same.
  options.on_checkpoint = {};
  const RunResult resumed = run_with_paraview(sc, dir.path().string(), *snapshot, options);
  const std::vector<PvdItem> after = read_pvd(pvd);
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t k = 0; k < after.size(); ++k) {
    EXPECT_EQ(after[k].time, before[k].time) << k;
    EXPECT_EQ(after[k].file, before[k].file) << k;
  }
  expect_matches_state(read_vtp(read_text(dir.path() / "paraview" / after.back().file)), sc.model,
                       resumed.final_state);
  EXPECT_EQ(resumed.end_time, whole.end_time);
}

INSTANTIATE_TEST_SUITE_P(Vtk, VtkResume, ::testing::Values(6e-3, 5e-3),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return p.param == 6e-3 ? "BetweenFrames" : "AtAFrame";
                         });

}  // namespace
}  // namespace stemdem
