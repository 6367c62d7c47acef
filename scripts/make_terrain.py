#!/usr/bin/python3
"""Writes examples/rockfall/terrain.asc, the terrain of the rockfall examples, as an ESRI ASCII
grid (the format of scenario/esri_grid.hpp; ESRI grids have no comments, so it is described here).

    scripts/make_terrain.py [--output PATH] [--check]

--check compares the file with what this script writes and exits 1 if they differ (the .asc in
the repository must be this script's output).

The grid: x east, y north, z up [m]; ncols 40, nrows 16, cellsize 1 m, xllcorner 0, yllcorner 0,
so 40 m along x and 16 m along y, the heights at the cell centres x = 0.5 ... 39.5 m,
y = 0.5 ... 15.5 m. NODATA_value -9999 is in the header, but no cell has it.

The surface is z(x, y) = profile(x) + bumps(x, y), values rounded to 3 decimals (1 mm):

* profile(x): a slope descending towards +x (east). Its inclination is 35 degrees for
  x <= 28 m, then its gradient tan(theta) goes smoothly (a half cosine) from tan 35 to tan 10
  degrees over 28 m <= x <= 32 m, and stays at 10 degrees over the last 8 m, 32 m <= x <= 40 m: the
  run-out. profile(x) is the integral of that gradient from x to 40 m (closed form below), so the
  grid's east edge x = 40 m would be at z = 0 and the top cells (x = 0.5 m) are at about 22.4 m.
* bumps(x, y): small smooth undulations, deterministic sinusoids (no random numbers), of
  amplitude at most 0.10 + 0.05 = 0.15 m and wavelengths of 5 to 9 m (so that the 1 m grid
  resolves them):
      0.10 sin(2 pi x / 6.5 + 0.3) sin(2 pi y / 5.0 + 1.2) + 0.05 sin(2 pi (x + 0.6 y) / 9.0)
"""
import argparse
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_OUTPUT = ROOT / "examples" / "rockfall" / "terrain.asc"

NCOLS, NROWS, CELLSIZE = 40, 16, 1.0  # [m] cellsize
LENGTH = NCOLS * CELLSIZE  # [m] along x
STEEP, GENTLE = math.tan(math.radians(35.0)), math.tan(math.radians(10.0))  # gradients
BLEND_START, BLEND_END = 28.0, 32.0  # [m] x of the change from 35 to 10 degrees


def gradient_integral(x):
    """The integral of the slope's gradient s(t) = -dz/dx from 0 to x [m]."""
    if x <= BLEND_START:
        return STEEP * x
    steep_part = STEEP * BLEND_START
    width = BLEND_END - BLEND_START
    # s = STEEP + (GENTLE - STEEP) (1 - cos(pi u / width)) / 2 with u = t - BLEND_START: its
    # integral over [0, u] is STEEP u + (GENTLE - STEEP) (u / 2 - width / (2 pi) sin(pi u / width)).
    u = min(x, BLEND_END) - BLEND_START
    blend = STEEP * u + (GENTLE - STEEP) * (
        u / 2.0 - width / (2.0 * math.pi) * math.sin(math.pi * u / width))
    if x <= BLEND_END:
        return steep_part + blend
    return steep_part + blend + GENTLE * (x - BLEND_END)


def profile(x):
    """Height [m] of the slope without bumps: z(40 m) = 0, falling towards +x."""
    return gradient_integral(LENGTH) - gradient_integral(x)


def bumps(x, y):
    """Undulations [m], at most 0.15 m either way."""
    return (0.10 * math.sin(2.0 * math.pi * x / 6.5 + 0.3) * math.sin(2.0 * math.pi * y / 5.0 + 1.2)
            + 0.05 * math.sin(2.0 * math.pi * (x + 0.6 * y) / 9.0))


def grid_text():
    lines = [f"ncols        {NCOLS}", f"nrows        {NROWS}", "xllcorner    0", "yllcorner    0",
             "cellsize     1", "NODATA_value -9999"]
    for r in range(NROWS):  # from the north (top) row to the south
        y = (NROWS - 1 - r + 0.5) * CELLSIZE
        values = []
        for c in range(NCOLS):
            x = (c + 0.5) * CELLSIZE
            text = f"{profile(x) + bumps(x, y):.3f}"
            values.append("0.000" if text == "-0.000" else text)
        lines.append(" ".join(values))
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", type=pathlib.Path, default=DEFAULT_OUTPUT)
    parser.add_argument("--check", action="store_true",
                        help="compare the file with this script's output instead of writing it")
    args = parser.parse_args()
    text = grid_text()
    if args.check:
        try:
            current = args.output.read_text()
        except OSError as e:
            print(f"{args.output}: cannot read: {e}", file=sys.stderr)
            return 1
        if current != text:
            print(f"{args.output} differs from the output of {sys.argv[0]}: "
                  "run it to rewrite the file", file=sys.stderr)
            return 1
        print(f"{args.output}: as written by {pathlib.Path(sys.argv[0]).name}")
        return 0
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
