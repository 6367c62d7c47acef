#!/usr/bin/python3
"""Checks the module layering of src/: every #include "MODULE/..." in src/A/ names a module that A
depends on, directly or through others, by the DEPS of its stemdem_module() in src/CMakeLists.txt
(the one place the order is declared), and those DEPS form no cycle.

    scripts/check_layers.py [ROOT]

Exit 0 when every include follows the declared dependencies; 1 with each offending
file:line and include otherwise.
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
src = root / "src"
cmake = (src / "CMakeLists.txt").read_text()

# stemdem_module(NAME SOURCES ... DEPS a b c): the direct dependencies that are modules.
deps = {}
for m in re.finditer(r"stemdem_module\((\w+)(.*?)\)", cmake, re.S):
    name, body = m.group(1), m.group(2)
    listed = body.split("DEPS", 1)[1].split() if "DEPS" in body else []
    deps[name] = {d[len("stemdem_"):] for d in listed if d.startswith("stemdem_")}
# The command line is the executable: it may use every module it links.
exe = re.search(r"target_link_libraries\(stemdem PRIVATE(.*?)\)", cmake, re.S)
deps["cli"] = {d[len("stemdem_"):] for d in exe.group(1).split() if d.startswith("stemdem_")} - {"flags"}
# So is the Python module (src/python), beside the command line: neither includes the other.
py = re.search(r"target_link_libraries\(_stemdem PRIVATE(.*?)\)", cmake, re.S)
if py:
    deps["python"] = {d[len("stemdem_"):] for d in py.group(1).split() if d.startswith("stemdem_")} - {"flags"}

problems = []


def closure(module, seen=()):
    if module in seen:
        problems.append(f"src/CMakeLists.txt: the module dependencies form a cycle: {' -> '.join(seen + (module,))}")
        return set()
    out = set()
    for d in deps.get(module, ()):
        out |= {d} | closure(d, seen + (module,))
    return out


reachable = {m: closure(m) for m in deps}
include = re.compile(r'^\s*#\s*include\s+"(\w+)/[^"]+"')
for path in sorted(src.rglob("*")):
    if path.suffix not in {".hpp", ".cpp", ".in"} or not path.is_file():
        continue
    module = path.relative_to(src).parts[0]
    if module not in deps:
        problems.append(f"{path.relative_to(root)}: folder '{module}' is no module of src/CMakeLists.txt")
        continue
    for number, line in enumerate(path.read_text().splitlines(), 1):
        m = include.match(line)
        if not m:
            continue
        target = m.group(1)
        if target == module or target not in deps:
            continue
        if target not in reachable[module]:
            problems.append(f"{path.relative_to(root)}:{number}: {line.strip()}: module '{module}' "
                            f"does not depend on '{target}' (its DEPS: {sorted(deps[module]) or 'none'})")

if problems:
    print("check_layers: includes against the declared module order:")
    print("\n".join("  " + p for p in problems))
    sys.exit(1)
print(f"check_layers: every include of the {len(deps)} modules follows src/CMakeLists.txt")
