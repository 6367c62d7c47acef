#pragma once
// ParaView output: VTK XML PolyData files (.vtp), one per output step, and a ParaView data
// collection (.pvd) per kind of object that lists them with their simulated time.
//
// Layout of a run folder DIR:
//   DIR/paraview/stems.pvd            the collection: open this one in ParaView
//   DIR/paraview/stems_000000.vtp     one file per output step (t = 0, every interval, last step)
//   DIR/paraview/bodies.pvd, bodies_*.vtp      the rigid bodies (scenarios with bodies)
//   DIR/paraview/contacts.pvd, contacts_*.vtp  the active contacts (scenarios with contact laws)
//   DIR/paraview/anchors.pvd, anchors_*.vtp    the root anchors (scenarios with [[anchors]])
//   DIR/paraview/cables.pvd, cables_*.vtp      the cables (scenarios with [[cables]])
//
// Format (VTK XML, version 1.0): inline DataArrays, either base64 ("binary": every array is one
// base64 stream of a UInt32 byte count followed by the raw little-endian values) or ASCII.
// Float64 for reals, Int32 / UInt8 for ids and flags, Int64 for connectivity and offsets.
//
// The writer is built from pieces: a function per kind of object returns a VtpPiece (stem_piece,
// body_piece, contact_piece, anchor_piece, cable_piece), and VtkSeries::write writes one file series per kind. All pieces of
// one file must carry the same arrays (ParaView takes the list of arrays from the first piece).
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "physics/model.hpp"
#include "physics/state.hpp"
#include "scenario/spec.hpp"

namespace stemdem {

// A named data array: `components` values per tuple (point or cell), tuple after tuple.
struct VtkArray {
  using Values = std::variant<std::vector<double>, std::vector<std::int32_t>,
                              std::vector<std::uint8_t>>;  // Float64, Int32, UInt8
  std::string name;
  int components = 1;
  Values values;
  std::size_t tuple_count() const;
};

// Cells of one kind (vertices, lines or polygons): the point indices of every cell, one cell
// after the other, and the end of each cell in `connectivity` (VTK's offsets).
struct VtkCells {
  std::vector<std::int64_t> connectivity;
  std::vector<std::int64_t> offsets;
  std::size_t count() const { return offsets.size(); }
  void add(std::initializer_list<std::int64_t> point_indices);
};

// One <Piece> of a PolyData file. cell_data has one tuple per cell, in VTK's cell order: all
// vertices, then all lines, then all polygons.
struct VtpPiece {
  std::vector<Vec3> points;  // [m]
  std::vector<VtkArray> point_data;
  VtkCells verts, lines, polys;
  std::vector<VtkArray> cell_data;
  std::size_t cell_count() const { return verts.count() + lines.count() + polys.count(); }
};

// The stems: every node a point, every bond (segment) a line from node_i to node_j, broken bonds
// included (broken = 1). Point data: radius [m], displacement from the initial position [m],
// velocity [m/s], angular_velocity [rad/s], stem (index). Cell data: normal_force [N] (tension
// positive), shear_force [N] (magnitude), bending_moment [N*m] (|M|), utilisation [-]
// (|M|/M_Rupt), yielded (0/1), broken (0/1), plastic_work [J], stem (index), bond (index in
// Model::bonds = row of bonds.csv).
VtpPiece stem_piece(const Model& model, const State& state);

// The rigid bodies, in one piece: a sphere is a vertex at its centre (in ParaView: Glyph filter,
// glyph type Sphere, scale array `radius`, scale factor 2, since the unit glyph has radius 0.5);
// a plane is a square quad of side
// `plane_size` [m] centred on the point of the plane nearest to the stems' centre; a cylinder is a
// closed prism of kCylinderSides faces. Point data: radius [m] (0 on planes), velocity [m/s],
// body (index in Model::bodies). Cell data: body (index), shape (0 sphere, 1 plane, 2 cylinder),
// free (0/1), contact_force [N] (the sum of the contact forces on the body).
inline constexpr int kCylinderSides = 24;
VtpPiece body_piece(const Model& model, const State& state, double plane_size);
// The side of the squares that show planes: twice the largest extent of the stems' initial
// positions, at least 1 m.
double plane_display_size(const Model& model);

// The active contacts: a vertex at each contact point (midway in the overlap). Point data:
// force [N] (vector, on the first collider, `a`), normal [-] (unit, from b to a), normal_force [N]
// (force·normal), tangential_force [N] (magnitude), overlap [m], collider_a, collider_b (ids as in
// physics/contact_state.hpp: segments [0, B), nodes B + node, bodies B + N + body).
VtpPiece contact_piece(const Model& model, const State& state);
// The root-soil anchors (physics/anchor.hpp): a vertex per anchor at its node's position (it
// follows the node after a release). Point data: moment [N*m] (|M| of the overturning moment),
// rotation [rad] (|phi_o|, elastic + plastic), plastic_rotation [rad] (|phi_p|), utilisation [-]
// (|M| / M_y), reaction_force [N] (vector: what holds the node, 0 once released), yielded (0/1),
// released (0/1), stem (index), node (index in the model), anchor (index in Model::anchors).
VtpPiece anchor_piece(const Model& model, const State& state);
// The cables: a line per cable from its node to the other end (a node, or its fixed point), two
// points of its own per cable. Cell data: tension [N] (0 when slack or broken), peak_tension [N],
// extension [m] (length - rest length, negative when slack), broken (0/1), cable (index in
// Model::cables). Point data: cable (index).
VtpPiece cable_piece(const Model& model, const State& state);
// The surface of a terrain: its grid's vertices and triangles (holes left out), point data height.
VtpPiece terrain_piece(const HeightGrid& grid);

// A PolyData document of the pieces; `time` [s] is stored as the TimeValue field.
std::string vtp_document(std::span<const VtpPiece> pieces, double time, VtkFormat format);
inline std::string vtp_document(const VtpPiece& piece, double time, VtkFormat format) {
  return vtp_document(std::span<const VtpPiece>(&piece, 1), time, format);
}

struct PvdEntry {
  double time = 0.0;  // [s]
  std::string file;   // relative to the .pvd
};
// A ParaView data collection: one DataSet per entry, timestep = time.
std::string pvd_document(const std::vector<PvdEntry>& entries);

// base64 (RFC 4648, with '=' padding).
std::string base64_encode(const std::uint8_t* data, std::size_t size);

// The file series of a run: VtkSeries::sample, called after every step, writes a frame at t = 0
// (the constructor), at every `interval` and at the last step; finish() writes the .pvd
// collections. The .pvd is also rewritten during the run (after every frame while there are few,
// then each time the list grew by an eighth), so that a running or killed run can be opened.
// Files are written atomically. Writing allocates (it is not part of a step).
//
// Resuming: the times of the frames written so far are part of a run's checkpoint
// (RunProgress::vtk_frame_times, from frame_times()). A series built with them numbers on from
// them, rewrites the collections with exactly those frames and removes the later frames a killed
// run left behind, so that the folder ends up byte for byte that of the uninterrupted run.
class VtkSeries {
 public:
  // Creates OUTPUT_DIR/paraview. With no `earlier_frame_times` (a new run): removes the frames an
  // earlier run left there and writes the frame of `initial`. Otherwise (a resumed run) continues
  // the series whose frames were at `earlier_frame_times`.
  VtkSeries(const std::string& output_dir, double interval, VtkFormat format, const Model& model,
            const State& initial, const std::vector<double>& earlier_frame_times = {});
  VtkSeries(const VtkSeries&) = delete;
  VtkSeries& operator=(const VtkSeries&) = delete;
  // Writes the collections if finish() was not called (a run that threw: what was written so far
  // can still be opened); errors are ignored there.
  ~VtkSeries();

  // Writes a frame when the state's time reached the next output time, or when `last`.
  void sample(const Model& model, const State& state, bool last);
  // Writes a frame of the state now.
  void write(const Model& model, const State& state);
  // Writes the .pvd collections (again: callable more than once).
  void finish();

  const std::string& folder() const { return folder_; }  // OUTPUT_DIR/paraview
  const std::vector<PvdEntry>& stem_entries() const { return series_.front().entries; }
  // The simulated times of the frames written so far [s] (the same for every series).
  const std::vector<double>& frame_times() const { return frame_times_; }
  // The .pvd files written, relative to output_dir ("paraview/stems.pvd", ...).
  std::vector<std::string> collections() const;

 private:
  enum class Objects { Stems, Bodies, Contacts, Anchors, Cables };
  struct Series {
    Objects objects = Objects::Stems;
    std::vector<PvdEntry> entries;
    std::size_t entries_in_pvd = 0;  // entries when the .pvd was last written
    // The file stem: "stems" -> stems_000000.vtp, stems.pvd.
    std::string kind() const;
    std::string frame_file(std::size_t index) const;  // "stems_000012.vtp"
  };
  void write_frame(Series& series, const VtpPiece& piece, double time);
  void write_pvd(Series& series);
  // Removes the frames of `series` numbered `first` and above (left by an earlier run).
  void remove_frames(const Series& series, std::size_t first);

  std::string folder_;
  double interval_;
  VtkFormat format_;
  double plane_size_;  // [m]
  bool has_terrain_ = false;  // paraview/terrain.vtp written
  double next_time_;
  double last_time_ = -1.0;  // time of the last frame written
  // Stems, then bodies, contacts, anchors and cables when the model has them (in that order, so
  // that the collections of a scenario without anchors or cables are those it always had).
  std::vector<Series> series_;
  std::vector<double> frame_times_;
  bool finished_ = false;
};

}  // namespace stemdem
