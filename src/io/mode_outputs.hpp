#pragma once
// The files of `stemdem modes` (run/modes.hpp) in a folder DIR:
//   DIR/modes.csv         mode, frequency_hz, period_s, motion, and the kinetic-energy shares
//                         axial_share, bending_vertical_share, bending_horizontal_share, twist_share
//   DIR/mode_shapes.csv   mode, node (in its stem), stem, dx, dy, dz [-], rx, ry, rz [rad per unit]:
//                         the shape scaled to a largest translation of 1, world frame
//   DIR/paraview/modes.pvd, modes_001.vtp ...  one file per mode: the stems at their initial
//                         position (stem_piece, io/vtk.hpp) with point data `mode_shape`
//                         (translation, 3 components) and `mode_rotation`; the collection's
//                         timestep is the mode number, so ParaView's time control steps through
//                         the modes (Warp By Vector on mode_shape shows each one).
#include <string>
#include <vector>

#include "run/modes.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

std::string modes_csv(const ModalResult& result);
std::string mode_shapes_csv(const Model& model, const ModalResult& result);
// Writes the files above into `dir` (created if needed); returns their names relative to it.
std::vector<std::string> write_modal_outputs(const std::string& dir, const CompiledScenario& scenario,
                                             const ModalResult& result);

}  // namespace stemdem
