#pragma once
// ParaView output: VTK XML PolyData files (.vtp), one per output step, and a ParaView data
// collection (.pvd) per kind of object that lists them with their simulated time.
//
// Layout of a run folder DIR:
//   DIR/paraview/stems.pvd            the collection: open this one in ParaView
//   DIR/paraview/stems_000000.vtp     one file per output step (t = 0, every interval, last step)
//
// Format (VTK XML, version 1.0): inline DataArrays, either base64 ("binary": every array is one
// base64 stream of a UInt32 byte count followed by the raw little-endian values) or ASCII.
// Float64 for reals, Int32 / UInt8 for ids and flags, Int64 for connectivity and offsets.
//
// The writer is built from pieces so that more kinds of objects can be added: a function per kind
// returns a VtpPiece (stem_piece below; rigid bodies and contacts can follow as, e.g.,
// sphere_piece, surface_piece, contact_piece), and VtkSeries::write writes one file series per
// kind (stems_*.vtp + stems.pvd, bodies_*.vtp + bodies.pvd, ...). All pieces of one file must carry
// the same arrays (ParaView takes the list of arrays from the first piece).
#include <cstdint>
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

// A PolyData document of the pieces; `time` [s] is stored as the TimeValue field.
std::string vtp_document(const std::vector<VtpPiece>& pieces, double time, VtkFormat format);

struct PvdEntry {
  double time = 0.0;  // [s]
  std::string file;   // relative to the .pvd
};
// A ParaView data collection: one DataSet per entry, timestep = time.
std::string pvd_document(const std::vector<PvdEntry>& entries);
// The entries of a collection written by pvd_document (empty if the text has none).
std::vector<PvdEntry> parse_pvd(const std::string& text);

// base64 (RFC 4648, with '=' padding).
std::string base64_encode(const std::uint8_t* data, std::size_t size);

// The file series of a run: VtkSeries::sample, called after every step, writes a frame at t = 0
// (the constructor), at every `interval` and at the last step; finish() writes the .pvd
// collections. The .pvd is also rewritten during the run (after every frame while there are few,
// then each time the list grew by an eighth), so that a running or killed run can be opened.
// Files are written atomically. Writing allocates (it is not part of a step).
class VtkSeries {
 public:
  // Creates OUTPUT_DIR/paraview, removes the frames an earlier run left there and writes the
  // frame of `initial`. A resumed run (initial.step > 0)
  // instead keeps the frames of an existing .pvd up to initial.time and numbers on from them (the
  // output is then the same as that of the run without the interruption).
  VtkSeries(const std::string& output_dir, double interval, VtkFormat format, const Model& model,
            const State& initial);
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
  const std::vector<PvdEntry>& stem_entries() const { return stems_.entries; }

 private:
  struct Series {
    std::string kind;  // file stem: "stems" -> stems_000000.vtp, stems.pvd
    std::vector<PvdEntry> entries;
    std::size_t entries_in_pvd = 0;  // entries when the .pvd was last written
  };
  void write_frame(Series& series, const std::vector<VtpPiece>& pieces, double time);
  void write_pvd(Series& series);
  void continue_series(Series& series, double before_time);
  void remove_frames(const Series& series);

  std::string folder_;
  double interval_;
  VtkFormat format_;
  double next_time_;
  double last_time_ = -1.0;  // time of the last frame written
  Series stems_{"stems", {}, 0};
  bool finished_ = false;
};

}  // namespace stemdem
