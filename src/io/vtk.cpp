#include "io/vtk.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
#include <numbers>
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
// Rigid bodies and contacts

namespace {

// Two unit vectors that make (u, v, n) a right-handed frame.
std::pair<Vec3, Vec3> tangent_frame(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = n.cross(helper).normalized();
  return {u, n.cross(u)};
}

void push3(std::vector<double>& out, const Vec3& v) { out.insert(out.end(), {v.x(), v.y(), v.z()}); }

}  // namespace

double plane_display_size(const Model& m) {
  if (m.node_initial_position.empty()) return 1.0;
  Vec3 lower = m.node_initial_position.front(), upper = lower;
  for (const Vec3& x : m.node_initial_position) {
    lower = lower.cwiseMin(x);
    upper = upper.cwiseMax(x);
  }
  return std::max(1.0, 2.0 * (upper - lower).maxCoeff());
}

VtpPiece body_piece(const Model& m, const State& s, double plane_size) {
  VtpPiece p;
  std::vector<double> radius, velocity;
  std::vector<std::int32_t> point_body;
  auto add_point = [&](const Vec3& x, double r, std::size_t body) {
    p.points.push_back(x);
    radius.push_back(r);
    push3(velocity, s.body_velocity[body]);
    point_body.push_back(static_cast<std::int32_t>(body));
    return static_cast<std::int64_t>(p.points.size() - 1);
  };
  // Cell data in VTK's cell order: the vertices (spheres) first, then the polygons.
  struct CellRows {
    std::vector<std::int32_t> body;
    std::vector<std::uint8_t> shape, free;
    std::vector<double> contact_force;
    void add(std::size_t b, const BodyParams& bp, const Vec3& f) {
      body.push_back(static_cast<std::int32_t>(b));
      shape.push_back(static_cast<std::uint8_t>(bp.shape));
      free.push_back(bp.free ? 1 : 0);
      push3(contact_force, f);
    }
  } vert_rows, poly_rows;

  Vec3 stems_centre = Vec3::Zero();
  for (const Vec3& x : m.node_initial_position) stems_centre += x;
  if (!m.node_initial_position.empty())
    stems_centre /= static_cast<double>(m.node_initial_position.size());

  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    const BodyParams& bp = m.bodies[b];
    const Vec3& x = s.body_position[b];
    const Vec3& f = s.body_contact_force[b];
    switch (bp.shape) {
      case BodyShape::Sphere: {
        p.verts.add({add_point(x, bp.radius, b)});
        vert_rows.add(b, bp, f);
        break;
      }
      case BodyShape::Clump: {  // every sphere, a vertex of its radius (Glyph: Sphere, Scale by radius)
        for (std::int32_t k = 0; k < bp.sphere_count; ++k) {
          const auto i = static_cast<std::size_t>(bp.first_sphere + k);
          p.verts.add({add_point(x + s.body_orientation[b] * m.body_sphere_offset[i],
                                 m.body_sphere_radius[i], b)});
          vert_rows.add(b, bp, f);
        }
        break;
      }
      case BodyShape::Terrain: break;  // written once, paraview/terrain.vtp (terrain_piece)
      case BodyShape::Plane: {
        const Vec3& n = bp.axis;
        const Vec3 centre = m.node_initial_position.empty()
                                ? x
                                : Vec3(stems_centre - (stems_centre - x).dot(n) * n);
        const auto [u, v] = tangent_frame(n);
        const double h = 0.5 * plane_size;
        const std::int64_t first = add_point(centre - h * u - h * v, 0.0, b);
        add_point(centre + h * u - h * v, 0.0, b);
        add_point(centre + h * u + h * v, 0.0, b);
        add_point(centre - h * u + h * v, 0.0, b);
        p.polys.add({first, first + 1, first + 2, first + 3});  // counter-clockwise about n
        poly_rows.add(b, bp, f);
        break;
      }
      case BodyShape::Cylinder: {
        const Vec3& a = bp.axis;
        const auto [u, v] = tangent_frame(a);
        const Vec3 half = 0.5 * bp.length * a;
        const auto first = static_cast<std::int64_t>(p.points.size());
        for (const double side : {-1.0, 1.0})
          for (int k = 0; k < kCylinderSides; ++k) {
            const double phi = 2.0 * std::numbers::pi * k / kCylinderSides;
            add_point(x + side * half + bp.radius * (std::cos(phi) * u + std::sin(phi) * v),
                      bp.radius, b);
          }
        const std::int64_t n = kCylinderSides;
        // The end caps (outward normals: -a at the bottom, +a at the top), then the sides.
        p.polys.connectivity.reserve(p.polys.connectivity.size() + 2 * n + 4 * n);
        for (std::int64_t k = n - 1; k >= 0; --k) p.polys.connectivity.push_back(first + k);
        p.polys.offsets.push_back(static_cast<std::int64_t>(p.polys.connectivity.size()));
        for (std::int64_t k = 0; k < n; ++k) p.polys.connectivity.push_back(first + n + k);
        p.polys.offsets.push_back(static_cast<std::int64_t>(p.polys.connectivity.size()));
        for (std::int64_t k = 0; k < n; ++k) {
          const std::int64_t next = (k + 1) % n;
          p.polys.add({first + k, first + next, first + n + next, first + n + k});
        }
        for (std::int64_t k = 0; k < n + 2; ++k) poly_rows.add(b, bp, f);
        break;
      }
    }
  }
  p.point_data.push_back({"radius", 1, std::move(radius)});
  p.point_data.push_back({"velocity", 3, std::move(velocity)});
  p.point_data.push_back({"body", 1, std::move(point_body)});

  auto joined = [](auto first, const auto& second) {
    first.insert(first.end(), second.begin(), second.end());
    return first;
  };
  p.cell_data.push_back({"body", 1, joined(std::move(vert_rows.body), poly_rows.body)});
  p.cell_data.push_back({"shape", 1, joined(std::move(vert_rows.shape), poly_rows.shape)});
  p.cell_data.push_back({"free", 1, joined(std::move(vert_rows.free), poly_rows.free)});
  p.cell_data.push_back(
      {"contact_force", 3, joined(std::move(vert_rows.contact_force), poly_rows.contact_force)});
  return p;
}

VtpPiece terrain_piece(const HeightGrid& grid) {
  VtpPiece p;
  std::vector<double> height;
  for (int j = 0; j < grid.rows; ++j)
    for (int i = 0; i < grid.columns; ++i) {
      const double z = grid.height_of(i, j);
      p.points.push_back(Vec3(grid.x0 + i * grid.spacing, grid.y0 + j * grid.spacing,
                              std::isnan(z) ? 0.0 : z));
      height.push_back(std::isnan(z) ? 0.0 : z);
    }
  auto id = [&](int i, int j) { return static_cast<std::int64_t>(j) * grid.columns + i; };
  Vec3 a, b, c;
  for (std::int32_t t = 0; t < grid.triangle_count(); ++t) {
    if (!triangle_corners(grid, t, a, b, c)) continue;  // a hole of the grid
    const int cell = t / 2, i = cell % grid.cell_columns(), j = cell / grid.cell_columns();
    if (t % 2 == 0) p.polys.add({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
    else p.polys.add({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
  }
  p.point_data.push_back({"height", 1, std::move(height)});
  return p;
}

VtpPiece contact_piece(const Model& /*model*/, const State& s) {
  const std::vector<Contact>& contacts = s.contacts.active;
  const std::size_t n = contacts.size();
  VtpPiece p;
  p.points.reserve(n);
  std::vector<double> force, normal, normal_force(n), tangential_force(n), overlap(n);
  force.reserve(3 * n);
  normal.reserve(3 * n);
  std::vector<std::int32_t> collider_a(n), collider_b(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Contact& c = contacts[k];
    p.points.push_back(c.point);
    p.verts.add({static_cast<std::int64_t>(k)});
    push3(force, c.force);
    push3(normal, c.normal);
    normal_force[k] = c.force.dot(c.normal);
    tangential_force[k] = (c.force - normal_force[k] * c.normal).norm();
    overlap[k] = c.overlap;
    collider_a[k] = static_cast<std::int32_t>(c.a);
    collider_b[k] = static_cast<std::int32_t>(c.b);
  }
  p.point_data.push_back({"force", 3, std::move(force)});
  p.point_data.push_back({"normal", 3, std::move(normal)});
  p.point_data.push_back({"normal_force", 1, std::move(normal_force)});
  p.point_data.push_back({"tangential_force", 1, std::move(tangential_force)});
  p.point_data.push_back({"overlap", 1, std::move(overlap)});
  p.point_data.push_back({"collider_a", 1, std::move(collider_a)});
  p.point_data.push_back({"collider_b", 1, std::move(collider_b)});
  return p;
}

// ---------------------------------------------------------------------------------------------
// Anchors and cables

VtpPiece anchor_piece(const Model& m, const State& s) {
  const std::size_t n = m.anchors.size();
  VtpPiece p;
  p.points.reserve(n);
  std::vector<double> moment(n), rotation(n), plastic_rotation(n), utilisation(n), reaction;
  reaction.reserve(3 * n);
  std::vector<std::uint8_t> yielded(n), released(n);
  std::vector<std::int32_t> stem(n), node(n), anchor(n);
  for (std::size_t k = 0; k < n; ++k) {
    const AnchorParams& a = m.anchors[k];
    const AnchorState& st = s.anchors[k];
    const auto i = static_cast<std::size_t>(a.node);
    p.points.push_back(s.position[i]);
    p.verts.add({static_cast<std::int64_t>(k)});
    moment[k] = st.law.moment.norm();
    rotation[k] = st.law.rotation.norm();
    plastic_rotation[k] = st.law.plastic_rotation.norm();
    utilisation[k] = moment[k] / a.law.yield_moment;
    push3(reaction, st.reaction_force);
    yielded[k] = st.law.yielded ? 1 : 0;
    released[k] = st.law.released ? 1 : 0;
    stem[k] = m.node_stem[i];
    node[k] = a.node;
    anchor[k] = static_cast<std::int32_t>(k);
  }
  p.point_data.push_back({"moment", 1, std::move(moment)});
  p.point_data.push_back({"rotation", 1, std::move(rotation)});
  p.point_data.push_back({"plastic_rotation", 1, std::move(plastic_rotation)});
  p.point_data.push_back({"utilisation", 1, std::move(utilisation)});
  p.point_data.push_back({"reaction_force", 3, std::move(reaction)});
  p.point_data.push_back({"yielded", 1, std::move(yielded)});
  p.point_data.push_back({"released", 1, std::move(released)});
  p.point_data.push_back({"stem", 1, std::move(stem)});
  p.point_data.push_back({"node", 1, std::move(node)});
  p.point_data.push_back({"anchor", 1, std::move(anchor)});
  return p;
}

VtpPiece cable_piece(const Model& m, const State& s) {
  const std::size_t n = m.cables.size();
  VtpPiece p;
  p.points.reserve(2 * n);
  std::vector<double> tension(n), peak(n), extension(n);
  std::vector<std::uint8_t> broken(n);
  std::vector<std::int32_t> cell_cable(n), point_cable(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const CableParams& c = m.cables[k];
    const CableState& st = s.cables[k];
    const Vec3& a = s.position[static_cast<std::size_t>(c.node)];
    const Vec3 b = c.to_node >= 0 ? s.position[static_cast<std::size_t>(c.to_node)] : c.anchor_point;
    p.points.push_back(a);
    p.points.push_back(b);
    p.lines.add({static_cast<std::int64_t>(2 * k), static_cast<std::int64_t>(2 * k + 1)});
    tension[k] = st.force;
    peak[k] = st.peak_force;
    extension[k] = (b - a).norm() - c.rest_length;
    broken[k] = st.broken ? 1 : 0;
    cell_cable[k] = static_cast<std::int32_t>(k);
    point_cable[2 * k] = point_cable[2 * k + 1] = static_cast<std::int32_t>(k);
  }
  p.point_data.push_back({"cable", 1, std::move(point_cable)});
  p.cell_data.push_back({"tension", 1, std::move(tension)});
  p.cell_data.push_back({"peak_tension", 1, std::move(peak)});
  p.cell_data.push_back({"extension", 1, std::move(extension)});
  p.cell_data.push_back({"broken", 1, std::move(broken)});
  p.cell_data.push_back({"cable", 1, std::move(cell_cable)});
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

std::string_view format_name(VtkFormat f) { return name_of(kVtkFormatNames, f); }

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

std::string vtp_document(std::span<const VtpPiece> pieces, double time, VtkFormat format) {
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

// ---------------------------------------------------------------------------------------------
// The series of a run

std::string VtkSeries::Series::kind() const {
  switch (objects) {
    case Objects::Stems:
      return "stems";
    case Objects::Bodies:
      return "bodies";
    case Objects::Contacts:
      return "contacts";
    case Objects::Anchors:
      return "anchors";
    case Objects::Cables:
      return "cables";
  }
  return "stems";
}

std::string VtkSeries::Series::frame_file(std::size_t index) const {
  return fmt::format("{}_{:06d}.vtp", kind(), index);
}

VtkSeries::VtkSeries(const std::string& output_dir, double interval, VtkFormat format,
                     const Model& model, const State& initial,
                     const std::vector<double>& earlier_frame_times)
    : folder_((std::filesystem::path(output_dir) / "paraview").string()),
      interval_(interval),
      format_(format),
      plane_size_(plane_display_size(model)),
      next_time_(interval) {
  if (!(interval > 0.0)) throw std::invalid_argument("VtkSeries: interval must be > 0");
  std::error_code ec;
  std::filesystem::create_directories(folder_, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output folder '{}': {}", folder_, ec.message()));
  if (model.node_count() > 0) series_.push_back({Objects::Stems, {}, 0});
  if (model.body_count() > 0) series_.push_back({Objects::Bodies, {}, 0});
  if (!model.contact_laws.empty()) series_.push_back({Objects::Contacts, {}, 0});
  if (!model.anchors.empty()) series_.push_back({Objects::Anchors, {}, 0});
  if (!model.cables.empty()) series_.push_back({Objects::Cables, {}, 0});
  next_time_ = (std::floor(initial.time / interval_ + 1e-12) + 1.0) * interval_;
  remove_interrupted_writes(folder_);
  frame_times_ = earlier_frame_times;
  for (Series& series : series_) {
    for (const double t : frame_times_)
      series.entries.push_back({t, series.frame_file(series.entries.size())});
    remove_frames(series, series.entries.size());
  }
  // The terrain does not move: one file, written at every start (it is the grid's surface).
  for (const HeightGrid& grid : model.terrains) {
    write_file_atomically((std::filesystem::path(folder_) / "terrain.vtp").string(),
                          vtp_document(terrain_piece(grid), 0.0, format_));
    has_terrain_ = true;
  }
  if (frame_times_.empty()) {
    write(model, initial);
  } else {
    last_time_ = frame_times_.back();
    for (Series& series : series_) write_pvd(series);
  }
}

std::vector<std::string> VtkSeries::collections() const {
  std::vector<std::string> out;
  for (const Series& series : series_) out.push_back("paraview/" + series.kind() + ".pvd");
  if (has_terrain_) out.push_back("paraview/terrain.vtp");
  return out;
}

void VtkSeries::remove_frames(const Series& series, std::size_t first) {
  // The frames of an earlier run in the same folder (a longer one would leave some behind).
  std::error_code ec;
  std::vector<std::filesystem::path> doomed;
  for (const auto& e : std::filesystem::directory_iterator(folder_, ec)) {
    const std::string name = e.path().filename().string();
    const std::size_t prefix = series.kind().size() + 1;
    if (name.size() != prefix + 6 + 4 || name.compare(0, prefix, series.kind() + "_") != 0 ||
        name.compare(prefix + 6, 4, ".vtp") != 0 ||
        name.find_first_not_of("0123456789", prefix) != prefix + 6 || !e.is_regular_file(ec))
      continue;
    if (std::stoul(name.substr(prefix, 6)) >= first) doomed.push_back(e.path());
  }
  for (const auto& path : doomed) std::filesystem::remove(path, ec);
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
  for (Series& series : series_) {
    switch (series.objects) {
      case Objects::Stems:
        write_frame(series, stem_piece(model, state), state.time);
        break;
      case Objects::Bodies:
        write_frame(series, body_piece(model, state, plane_size_), state.time);
        break;
      case Objects::Contacts:
        write_frame(series, contact_piece(model, state), state.time);
        break;
      case Objects::Anchors:
        write_frame(series, anchor_piece(model, state), state.time);
        break;
      case Objects::Cables:
        write_frame(series, cable_piece(model, state), state.time);
        break;
    }
  }
  frame_times_.push_back(state.time);
  last_time_ = state.time;
  finished_ = false;
}

void VtkSeries::write_frame(Series& series, const VtpPiece& piece, double time) {
  const std::string file = series.frame_file(series.entries.size());
  write_file_atomically((std::filesystem::path(folder_) / file).string(),
                        vtp_document(piece, time, format_));
  series.entries.push_back({time, file});
  if (series.entries.size() - series.entries_in_pvd >=
      std::max<std::size_t>(1, series.entries_in_pvd / 8))
    write_pvd(series);
}

void VtkSeries::write_pvd(Series& series) {
  write_file_atomically((std::filesystem::path(folder_) / (series.kind() + ".pvd")).string(),
                        pvd_document(series.entries));
  series.entries_in_pvd = series.entries.size();
}

void VtkSeries::finish() {
  for (Series& series : series_) write_pvd(series);
  finished_ = true;
}

}  // namespace stemdem
