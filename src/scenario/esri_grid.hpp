#pragma once
// The reader of ESRI ASCII grids (the .asc "AAIGrid" of GIS tools), into a HeightGrid
// (physics/terrain.hpp).
//
// The file: header lines "key value", keys case-insensitive, in any order, each once:
//   ncols N, nrows M              whole numbers >= 2
//   xllcorner X | xllcenter X     [m] west edge of the grid, or centre of its west cells
//   yllcorner Y | yllcenter Y     [m] south edge, or centre of its south cells
//   cellsize H                    [m] > 0
//   NODATA_value V                optional: the value of missing heights
// then M x N heights [m], row by row from the north (top) to the south, each row from west to
// east; a row may be wrapped over several lines (the values are read in order).
//
// Each value is a vertex at its cell's centre: x0 = xllcorner + H / 2 (or xllcenter), same for
// y; the r-th row from the top is the grid's row j = M - 1 - r. Values equal to NODATA_value
// become NaN (holes). CRLF line ends and trailing blanks are accepted.
#include <string>
#include <string_view>

#include "physics/terrain.hpp"

namespace stemdem {

// Reads the file at `path`; InputError if it cannot be read or is not a valid grid.
HeightGrid read_esri_grid(const std::string& path);

// Parses the text of a grid; `file_name` names it in the errors (InputError with the line and
// column of the offending header line or value, and what was expected).
HeightGrid parse_esri_grid(std::string_view text, const std::string& file_name);

}  // namespace stemdem
