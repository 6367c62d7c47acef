#include "io/vtk.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "io/csv.hpp"

namespace stemdem {

std::size_t VtkArray::tuple_count() const {
  const std::size_t n = std::visit([](const auto& v) { return v.size(); }, values);
  return components > 0 ? n / static_cast<std::size_t>(components) : 0;
}

void VtkCells::add(std::initializer_list<std::int64_t> point_indices) {
  connectivity.insert(connectivity.end(), point_indices.begin(), point_indices.end());
  offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
}

// ---------------------------------------------------------------------------------------------
// Stems

VtpPiece stem_piece(const Model& m, const State& s) {
  const auto nodes = static_cast<std::size_t>(m.node_count());
  const auto bonds = static_cast<std::size_t>(m.bond_count());
  VtpPiece p;
  p.points.assign(s.position.begin(), s.position.begin() + static_cast<std::ptrdiff_t>(nodes));

  std::vector<double> radius(nodes), displacement(3 * nodes), velocity(3 * nodes),
      angular_velocity(3 * nodes);
  std::vector<std::int32_t> node_stem(nodes);
  for (std::size_t n = 0; n < nodes; ++n) {
    radius[n] = m.node_radius[n];
    const Vec3 d = s.position[n] - m.node_initial_position[n];
    for (std::size_t k = 0; k < 3; ++k) {
      const auto c = static_cast<Eigen::Index>(k);
      displacement[3 * n + k] = d(c);
      velocity[3 * n + k] = s.velocity[n](c);
      angular_velocity[3 * n + k] = s.angular_velocity[n](c);
    }
    node_stem[n] = m.node_stem[n];
  }
  p.point_data.push_back({"radius", 1, std::move(radius)});
  p.point_data.push_back({"displacement", 3, std::move(displacement)});
  p.point_data.push_back({"velocity", 3, std::move(velocity)});
  p.point_data.push_back({"angular_velocity", 3, std::move(angular_velocity)});
  p.point_data.push_back({"stem", 1, std::move(node_stem)});

  std::vector<double> normal(bonds), shear(bonds), moment(bonds), utilisation(bonds),
      plastic(bonds);
  std::vector<std::uint8_t> yielded(bonds), broken(bonds);
  std::vector<std::int32_t> bond_stem(bonds), bond_index(bonds);
  for (std::size_t b = 0; b < bonds; ++b) {
    const BondParams& bp = m.bonds[b];
    const BondState& bs = s.bonds[b];
    p.lines.add({bp.node_i, bp.node_j});
    normal[b] = bs.normal_force;
    shear[b] = bs.shear_force.norm();
    moment[b] = bs.bending.moment.norm();
    utilisation[b] = moment[b] / bp.bending.m_rupt;
    yielded[b] = bs.bending.yielded ? 1 : 0;
    broken[b] = bs.bending.broken ? 1 : 0;
    plastic[b] = bs.bending.plastic_work;
    bond_stem[b] = m.node_stem[static_cast<std::size_t>(bp.node_i)];
    bond_index[b] = static_cast<std::int32_t>(b);
  }
  p.cell_data.push_back({"normal_force", 1, std::move(normal)});
  p.cell_data.push_back({"shear_force", 1, std::move(shear)});
  p.cell_data.push_back({"bending_moment", 1, std::move(moment)});
  p.cell_data.push_back({"utilisation", 1, std::move(utilisation)});
  p.cell_data.push_back({"yielded", 1, std::move(yielded)});
  p.cell_data.push_back({"broken", 1, std::move(broken)});
  p.cell_data.push_back({"plastic_work", 1, std::move(plastic)});
  p.cell_data.push_back({"stem", 1, std::move(bond_stem)});
  p.cell_data.push_back({"bond", 1, std::move(bond_index)});
  return p;
}

// ---------------------------------------------------------------------------------------------
// Encoding

std::string base64_encode(const std::uint8_t* data, std::size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    const std::uint32_t v = (std::uint32_t{data[i]} << 16) | (std::uint32_t{data[i + 1]} << 8) |
                            std::uint32_t{data[i + 2]};
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    const bool two = i + 1 < size;
    const std::uint32_t v =
        (std::uint32_t{data[i]} << 16) | (two ? std::uint32_t{data[i + 1]} << 8 : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

template <typename T>
constexpr const char* vtk_type_name() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
  if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "UInt8";
}

// Appends the little-endian bytes of v (independent of the host's byte order).
template <typename T>
void append_le(std::vector<std::uint8_t>& bytes, T v) {
  using U = std::make_unsigned_t<std::conditional_t<std::is_floating_point_v<T>, std::int64_t, T>>;
  static_assert(sizeof(U) == sizeof(T));
  const U u = std::bit_cast<U>(v);
  for (std::size_t k = 0; k < sizeof(U); ++k)
    bytes.push_back(static_cast<std::uint8_t>((u >> (8 * k)) & 0xFFu));
}

// The text of a DataArray: base64 of (UInt32 byte count, values), or the values in ASCII, one
// tuple per line.
template <typename T>
std::string encode(const std::vector<T>& values, int components, VtkFormat format) {
  if (format == VtkFormat::Binary) {
    const std::size_t size = values.size() * sizeof(T);
    if (size > std::numeric_limits<std::uint32_t>::max())
      throw std::runtime_error(fmt::format(
          "a VTK data array of {} bytes does not fit the UInt32 header of the binary format; use "
          "vtk_format = \"ascii\"",
          size));
    std::vector<std::uint8_t> bytes;
    bytes.reserve(4 + size);
    append_le(bytes, static_cast<std::uint32_t>(size));
    for (const T v : values) append_le(bytes, v);
    return base64_encode(bytes.data(), bytes.size());
  }
  std::string out;
  const auto per_line = static_cast<std::size_t>(std::max(components, 1));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const char sep = i == 0 ? '\0' : (i % per_line == 0 ? '\n' : ' ');
    if (sep != '\0') out += sep;
    if constexpr (std::is_same_v<T, std::uint8_t>)
      fmt::format_to(std::back_inserter(out), "{}", static_cast<int>(values[i]));
    else
      fmt::format_to(std::back_inserter(out), "{}", values[i]);
  }
  return out;
}

std::string xml_escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const char* format_name(VtkFormat f) { return f == VtkFormat::Binary ? "binary" : "ascii"; }

template <typename T>
void data_array(std::string& out, std::string_view indent, std::string_view name, int components,
                const std::vector<T>& values, VtkFormat format) {
  fmt::format_to(std::back_inserter(out), "{}<DataArray type=\"{}\" Name=\"{}\"", indent,
                 vtk_type_name<T>(), xml_escape(name));
  if (components != 1)
    fmt::format_to(std::back_inserter(out), " NumberOfComponents=\"{}\"", components);
  fmt::format_to(std::back_inserter(out), " format=\"{}\">\n{}\n{}</DataArray>\n",
                 format_name(format), encode(values, components, format), indent);
}

void arrays(std::string& out, const char* element, const std::vector<VtkArray>& list,
            std::size_t tuples, VtkFormat format) {
  if (list.empty()) return;
  fmt::format_to(std::back_inserter(out), "      <{}>\n", element);
  for (const VtkArray& a : list) {
    if (a.components < 1 || a.tuple_count() != tuples ||
        std::visit([](const auto& v) { return v.size(); }, a.values) !=
            tuples * static_cast<std::size_t>(a.components))
      throw std::logic_error(fmt::format("VTK {} array '{}' has {} tuples, expected {}", element,
                                         a.name, a.tuple_count(), tuples));
    std::visit([&](const auto& v) { data_array(out, "        ", a.name, a.components, v, format); },
               a.values);
  }
  fmt::format_to(std::back_inserter(out), "      </{}>\n", element);
}

void cells(std::string& out, const char* element, const VtkCells& c, std::size_t points,
           VtkFormat format) {
  if (c.count() == 0) return;
  for (const std::int64_t i : c.connectivity)
    if (i < 0 || static_cast<std::size_t>(i) >= points)
      throw std::logic_error(
          fmt::format("VTK {}: point index {} of {} points", element, i, points));
  fmt::format_to(std::back_inserter(out), "      <{}>\n", element);
  data_array(out, "        ", "connectivity", 1, c.connectivity, format);
  data_array(out, "        ", "offsets", 1, c.offsets, format);
  fmt::format_to(std::back_inserter(out), "      </{}>\n", element);
}

}  // namespace

std::string vtp_document(const std::vector<VtpPiece>& pieces, double time, VtkFormat format) {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt32\">\n"
      "  <PolyData>\n"
      "    <FieldData>\n";
  fmt::format_to(std::back_inserter(out),
                 "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
                 "format=\"ascii\">{}</DataArray>\n",
                 time);
  out += "    </FieldData>\n";
  for (const VtpPiece& p : pieces) {
    fmt::format_to(std::back_inserter(out),
                   "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" "
                   "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
                   p.points.size(), p.verts.count(), p.lines.count(), p.polys.count());
    arrays(out, "PointData", p.point_data, p.points.size(), format);
    arrays(out, "CellData", p.cell_data, p.cell_count(), format);
    std::vector<double> xyz;
    xyz.reserve(3 * p.points.size());
    for (const Vec3& x : p.points) xyz.insert(xyz.end(), {x.x(), x.y(), x.z()});
    out += "      <Points>\n";
    data_array(out, "        ", "Points", 3, xyz, format);
    out += "      </Points>\n";
    cells(out, "Verts", p.verts, p.points.size(), format);
    cells(out, "Lines", p.lines, p.points.size(), format);
    cells(out, "Polys", p.polys, p.points.size(), format);
    out += "    </Piece>\n";
  }
  out += "  </PolyData>\n</VTKFile>\n";
  return out;
}

std::string pvd_document(const std::vector<PvdEntry>& entries) {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const PvdEntry& e : entries)
    fmt::format_to(std::back_inserter(out),
                   "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", e.time,
                   xml_escape(e.file));
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

std::vector<PvdEntry> parse_pvd(const std::string& text) {
  // Enough XML for what pvd_document writes: one <DataSet .../> per entry.
  auto attribute = [](std::string_view element,
                      std::string_view name) -> std::optional<std::string> {
    const std::string key = fmt::format(" {}=\"", name);
    const std::size_t at = element.find(key);
    if (at == std::string_view::npos) return std::nullopt;
    const std::size_t begin = at + key.size();
    const std::size_t end = element.find('"', begin);
    if (end == std::string_view::npos) return std::nullopt;
    return std::string(element.substr(begin, end - begin));
  };
  std::vector<PvdEntry> out;
  for (std::size_t at = text.find("<DataSet"); at != std::string::npos;
       at = text.find("<DataSet", at + 1)) {
    const std::size_t end = text.find('>', at);
    if (end == std::string::npos) break;
    const std::string_view element(text.data() + at, end - at);
    const auto time = attribute(element, "timestep");
    const auto file = attribute(element, "file");
    if (!time || !file || file->find('&') != std::string::npos) continue;
    char* stop = nullptr;
    const double t = std::strtod(time->c_str(), &stop);
    if (stop == time->c_str() || !std::isfinite(t)) continue;
    out.push_back({t, *file});
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The series of a run

VtkSeries::VtkSeries(const std::string& output_dir, double interval, VtkFormat format,
                     const Model& model, const State& initial)
    : folder_((std::filesystem::path(output_dir) / "paraview").string()),
      interval_(interval),
      format_(format),
      next_time_(interval) {
  if (!(interval > 0.0)) throw std::invalid_argument("VtkSeries: interval must be > 0");
  std::error_code ec;
  std::filesystem::create_directories(folder_, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output folder '{}': {}", folder_, ec.message()));
  next_time_ = (std::floor(initial.time / interval_ + 1e-12) + 1.0) * interval_;
  if (initial.step > 0)
    continue_series(stems_, initial.time);
  else
    remove_frames(stems_);
  if (stems_.entries.empty()) {
    write(model, initial);
  } else {
    last_time_ = stems_.entries.back().time;
  }
}

void VtkSeries::remove_frames(const Series& series) {
  // The frames of an earlier run in the same folder (a longer one would leave some behind).
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder_, ec)) {
    const std::string name = e.path().filename().string();
    const std::size_t prefix = series.kind.size() + 1;
    if (name.size() != prefix + 6 + 4 || name.compare(0, prefix, series.kind + "_") != 0 ||
        name.compare(prefix + 6, 4, ".vtp") != 0 ||
        name.find_first_not_of("0123456789", prefix) != prefix + 6 || !e.is_regular_file(ec))
      continue;
    std::filesystem::remove(e.path(), ec);
  }
}

void VtkSeries::continue_series(Series& series, double before_time) {
  const std::filesystem::path pvd = std::filesystem::path(folder_) / (series.kind + ".pvd");
  std::ifstream in(pvd, std::ios::binary);
  if (!in) return;
  std::ostringstream text;
  text << in.rdbuf();
  for (PvdEntry& e : parse_pvd(text.str())) {
    // Only the numbered frames of this series, in order, up to the resumed time (a frame at that
    // time was written from the same state).
    if (e.time > before_time ||
        e.file != fmt::format("{}_{:06d}.vtp", series.kind, series.entries.size()))
      break;
    series.entries.push_back(std::move(e));
  }
  series.entries_in_pvd = series.entries.size();
}

VtkSeries::~VtkSeries() {
  if (finished_) return;
  try {
    finish();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

void VtkSeries::sample(const Model& model, const State& state, bool last) {
  const double tolerance = 1e-12 * interval_;
  if (state.time >= next_time_ - tolerance || (last && state.time != last_time_)) {
    if (state.time != last_time_) write(model, state);
    // The next output time: the first multiple of the interval after this one (counted, not
    // summed, so that it does not drift).
    const double k = std::floor((state.time + tolerance) / interval_) + 1.0;
    next_time_ = k * interval_;
  }
}

void VtkSeries::write(const Model& model, const State& state) {
  write_frame(stems_, {stem_piece(model, state)}, state.time);
  // Rigid bodies and contacts: further series here, e.g.
  //   write_frame(bodies_, {sphere_piece(model, state)}, state.time);
  last_time_ = state.time;
  finished_ = false;
}

void VtkSeries::write_frame(Series& series, const std::vector<VtpPiece>& pieces, double time) {
  const std::string file = fmt::format("{}_{:06d}.vtp", series.kind, series.entries.size());
  write_file_atomically((std::filesystem::path(folder_) / file).string(),
                        vtp_document(pieces, time, format_));
  series.entries.push_back({time, file});
  if (series.entries.size() - series.entries_in_pvd >=
      std::max<std::size_t>(1, series.entries_in_pvd / 8))
    write_pvd(series);
}

void VtkSeries::write_pvd(Series& series) {
  write_file_atomically((std::filesystem::path(folder_) / (series.kind + ".pvd")).string(),
                        pvd_document(series.entries));
  series.entries_in_pvd = series.entries.size();
}

void VtkSeries::finish() {
  for (Series* series : {&stems_}) write_pvd(*series);
  finished_ = true;
}

}  // namespace stemdem
