// The files of a modal analysis (io/mode_outputs.hpp).
#include "io/mode_outputs.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "io/csv.hpp"
#include "io/vtk.hpp"
#include "run/runner.hpp"

namespace stemdem {

std::string modes_csv(const ModalResult& r) {
  std::string out =
      "mode,frequency_hz,period_s,motion,axial_share,bending_vertical_share,"
      "bending_horizontal_share,twist_share\n";
  for (std::size_t k = 0; k < r.modes.size(); ++k) {
    const Mode& m = r.modes[k];
    out += fmt::format("{},{},{},{},{},{},{},{}\n", k + 1, format_number(m.frequency),
                       format_number(m.period), name_of(kModeMotionNames, m.motion),
                       format_number(m.shares[0]), format_number(m.shares[1]),
                       format_number(m.shares[2]), format_number(m.shares[3]));
  }
  return out;
}

std::string mode_shapes_csv(const Model& model, const ModalResult& r) {
  std::string out = "mode,node,stem,dx,dy,dz,rx,ry,rz\n";
  for (std::size_t k = 0; k < r.modes.size(); ++k) {
    const Eigen::VectorXd& s = r.modes[k].shape;
    for (int n = 0; n < model.node_count(); ++n) {
      const StemInfo& stem = model.stems[static_cast<std::size_t>(model.node_stem[static_cast<std::size_t>(n)])];
      const auto v = [&](int d) { return format_number(s[6 * n + d]); };
      out += fmt::format("{},{},{},{},{},{},{},{},{}\n", k + 1, n - stem.first_node, stem.name, v(0),
                         v(1), v(2), v(3), v(4), v(5));
    }
  }
  return out;
}

std::vector<std::string> write_modal_outputs(const std::string& dir, const CompiledScenario& sc,
                                             const ModalResult& r) {
  namespace fs = std::filesystem;
  const fs::path folder(dir);
  fs::create_directories(folder / "paraview");
  std::vector<std::string> written;
  write_file_atomically((folder / "modes.csv").string(), modes_csv(r));
  written.emplace_back("modes.csv");
  write_file_atomically((folder / "mode_shapes.csv").string(), mode_shapes_csv(sc.model, r));
  written.emplace_back("mode_shapes.csv");

  const State initial = initial_snapshot(sc).state;
  const VtpPiece stems = stem_piece(sc.model, initial);
  std::vector<PvdEntry> entries;
  for (std::size_t k = 0; k < r.modes.size(); ++k) {
    VtpPiece piece = stems;
    std::vector<double> translation, rotation;
    translation.reserve(static_cast<std::size_t>(3 * sc.model.node_count()));
    rotation.reserve(static_cast<std::size_t>(3 * sc.model.node_count()));
    for (int n = 0; n < sc.model.node_count(); ++n)
      for (int d = 0; d < 3; ++d) {
        translation.push_back(r.modes[k].shape[6 * n + d]);
        rotation.push_back(r.modes[k].shape[6 * n + 3 + d]);
      }
    piece.point_data.push_back({"mode_shape", 3, std::move(translation)});
    piece.point_data.push_back({"mode_rotation", 3, std::move(rotation)});
    const std::string file = fmt::format("modes_{:03}.vtp", k + 1);
    const double number = static_cast<double>(k + 1);
    write_file_atomically((folder / "paraview" / file).string(),
                          vtp_document(piece, number, sc.spec.output.vtk_format));
    entries.push_back({number, file});
  }
  write_file_atomically((folder / "paraview" / "modes.pvd").string(), pvd_document(entries));
  written.emplace_back("paraview/modes.pvd");
  return written;
}

}  // namespace stemdem
