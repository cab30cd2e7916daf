#!/usr/bin/env python3
"""The layer rules of docs/architecture.md, checked on the code and on the built binaries.

  check_layers.py includes SOURCE_ROOT     every #include "berth/..." (and generated type) of each
                                           folder is one its layer may use
  check_layers.py binaries BIN_DIR         no component binary contains another component's library
  check_layers.py self-test                both checks catch a planted violation

Includes: a folder may include only the layers listed for it in LAYERS ("berth/<layer>/..."
headers; "msgs" = the fastddsgen types, "<pkg>/msg/..."). Binaries: the demangled symbols of
each component must not name another library's namespace (`nm -C`).
"""
import os
import re
import subprocess
import sys
import tempfile

# folder (relative to the source root) -> the layers its files may include
LAYERS = {
    "components/core": {"core"},
    "sim/include": {"core", "sim"},
    "sim/src": {"core", "sim"},
    "components/perception/include": {"core", "perception"},
    "components/perception/src": {"core", "perception"},
    # berth_detect reads bags through berth_bag (components/record, DDS-free); that it links no
    # DDS is checked on its binary (BINARIES: no berth::dds::, no eprosima::).
    "components/perception/tools": {"core", "perception", "record"},
    "components/perception/bench": {"core", "perception", "testing"},
    "components/mppi/include": {"core", "mppi"},
    "components/mppi/src": {"core", "mppi"},
    "components/mppi/bench": {"core", "mppi"},
    "components/common": {"core", "common", "msgs"},
    "components/record": {"core", "common", "record", "msgs"},
    # the Foxglove bridge: raw-CDR readers, the topic table and the .msg schemas of record
    "components/foxglove": {"core", "common", "record", "foxglove", "msgs"},
    "sim/app": {"core", "sim", "common", "msgs"},
    "components/perception/node": {"core", "perception", "common", "msgs"},
    "components/mppi/node": {"core", "mppi", "common", "msgs"},
    "components/identify/include": {"core", "identify"},
    "components/identify/src": {"core", "identify"},
    # berth_identify reads bags through berth_bag (DDS-free; checked on its binary)
    "components/identify/tools": {"core", "identify", "record"},
    "components/identify/node": {"core", "identify", "common", "msgs"},
    "components/identify/bench": {"core", "identify"},
}
# component binary -> namespaces of other libraries it must not contain
BINARIES = {
    "berth_sim": ("berth::perception::", "berth::mppi::"),
    "berth_perception": ("berth::sim::", "berth::mppi::"),
    "berth_mppi": ("berth::sim::", "berth::perception::"),
    "berth_foxglove": ("berth::sim::", "berth::perception::", "berth::mppi::"),
    "berth_detect": ("berth::sim::", "berth::mppi::", "berth::dds::", "eprosima::"),
    "berth_identify": ("berth::sim::", "berth::perception::", "berth::mppi::", "berth::dds::", "eprosima::"),
    "berth_excite": ("berth::sim::", "berth::perception::", "berth::mppi::"),
}
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
MSG_PACKAGES = re.compile(r"^[a-z0-9_]+_msgs/msg/|^(builtin_interfaces|rmw_dds_common)/msg/")


def layer_of(header):
    m = re.match(r"berth/([a-z_]+)/", header)
    if m:
        return m.group(1)
    if MSG_PACKAGES.match(header):
        return "msgs"
    return None  # a header of the folder's own (e.g. "template_residual.hpp")


def include_problems(root):
    problems, seen = [], 0
    for folder, allowed in LAYERS.items():
        base = os.path.join(root, folder)
        if not os.path.isdir(base):
            problems.append(f"{folder}: folder missing (update LAYERS in tests/docs/check_layers.py)")
            continue
        for dirpath, _, files in os.walk(base):
            for f in sorted(files):
                if not f.endswith((".cpp", ".hpp", ".h")):
                    continue
                path = os.path.join(dirpath, f)
                seen += 1
                for n, line in enumerate(open(path, encoding="utf-8"), 1):
                    m = INCLUDE.match(line)
                    layer = layer_of(m.group(1)) if m else None
                    if layer is not None and layer not in allowed:
                        rel = os.path.relpath(path, root)
                        problems.append(f"{rel}:{n}: includes \"{m.group(1)}\" (layer '{layer}'); "
                                        f"{folder} may use {', '.join(sorted(allowed))}")
    return problems, seen


def binary_problems(bin_dir):
    problems = []
    for exe, banned in BINARIES.items():
        path = os.path.join(bin_dir, exe)
        if not os.path.isfile(path):
            problems.append(f"{path}: missing (build it first)")
            continue
        symbols = subprocess.run(["nm", "-C", path], check=True, stdout=subprocess.PIPE, text=True).stdout
        for ns in banned:
            hits = [l for l in symbols.splitlines() if ns in l]
            if hits:
                problems.append(f"{exe}: contains {len(hits)} symbol(s) of {ns[:-2]}, e.g. {hits[0].strip()[:120]}")
    return problems


def report(problems, what):
    for p in problems:
        print("check_layers.py: " + p, file=sys.stderr)
    if problems:
        print(f"check_layers.py: FAILED: {len(problems)} {what} problem(s) (docs/architecture.md)", file=sys.stderr)
        return 1
    return 0


def self_test():
    with tempfile.TemporaryDirectory() as tmp:
        for folder in LAYERS:
            os.makedirs(os.path.join(tmp, folder))
        with open(os.path.join(tmp, "components/mppi/src/bad.cpp"), "w") as f:
            f.write('#include "berth/core/geometry.hpp"\n#include "berth/sim/world.hpp"\n')
        with open(os.path.join(tmp, "components/core/src_ok.hpp"), "w") as f:
            f.write('#include "berth/core/geometry.hpp"\n#include "local.hpp"\n')
        problems, seen = include_problems(tmp)
        assert seen == 2 and len(problems) == 1 and "bad.cpp:2" in problems[0], problems
        # A binary that holds a banned namespace: this very machine's `nm` on a tiny object.
        src = os.path.join(tmp, "t.cpp")
        with open(src, "w") as f:
            f.write("namespace berth::sim { int leaked() { return 1; } }\nint main() { return berth::sim::leaked(); }\n")
        for exe in BINARIES:
            subprocess.run(["g++", "-O0", "-o", os.path.join(tmp, exe), src], check=True)
        problems = binary_problems(tmp)
        assert any(p.startswith("berth_mppi: contains") for p in problems), problems
        assert not any(p.startswith("berth_sim:") for p in problems), problems
    print("check_layers.py: self-test ok")
    return 0


def main(argv):
    if len(argv) == 3 and argv[1] == "includes":
        problems, seen = include_problems(argv[2])
        rc = report(problems, "layer")
        if rc == 0:
            print(f"check_layers.py: {seen} files in {len(LAYERS)} folders include only what their layer may use")
        return rc
    if len(argv) == 3 and argv[1] == "binaries":
        rc = report(binary_problems(argv[2]), "binary")
        if rc == 0:
            print(f"check_layers.py: {len(BINARIES)} component binaries hold no other component's library")
        return rc
    if len(argv) == 2 and argv[1] == "self-test":
        return self_test()
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
