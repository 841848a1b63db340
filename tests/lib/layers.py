"""Checks every #include in src/ against the layers that CMakeLists.txt declares.

Each `rowtrace_layer(NAME PUBLIC ... PRIVATE ...)` line there is one folder of src/ and
the libraries it links. A file in folder F may include:
  - headers of F and of every layer F links, directly or through PUBLIC links;
  - a library's headers (<mpi.h>, <embree3/...>) only where that library is linked:
    privately by F, or publicly by F or a layer below it.
Tests (*_test.cpp) are linked into one binary above every layer, so they may include any
layer, but they too may use a library's headers only where their folder may.
Prints one line per violation, file:line first; exits 1 if there is any.
"""
import os
import re
import sys

# Which headers belong to which CMake target. A header not listed (the C++ and POSIX
# headers, GoogleTest in tests) is allowed everywhere.
HEADER_OWNERS = [
    (re.compile(r"embree\d/"), "embree"),
    (re.compile(r"tbb/"), "TBB::tbb"),
    (re.compile(r"mpi\.h$|mpi\.hpp$|openmpi/"), "MPI::MPI_CXX"),
    (re.compile(r"png\.h$|pngconf\.h$"), "PNG::PNG"),
    (re.compile(r"OpenEXR/|Imath/"), "OpenEXR::OpenEXR"),
    (re.compile(r"zlib\.h$"), "ZLIB::ZLIB"),
    (re.compile(r"zstd\.h$"), "zstd::libzstd_shared"),
    (re.compile(r"CLI/"), "CLI11::CLI11"),
    (re.compile(r"nlohmann/"), "nlohmann_json::nlohmann_json"),
    (re.compile(r"tiny_obj_loader\.h$"), "tinyobjloader::tinyobjloader"),
    (re.compile(r"stb_image(_write)?\.h$"), "PkgConfig::STB"),
]


def read_layers(cmake_path):
    text = open(cmake_path).read()
    layers = {}
    for m in re.finditer(r"^rowtrace_layer\((\w+)([^)]*)\)", text, re.M):
        name, rest = m.group(1), m.group(2).split()
        public, private, mode = [], [], None
        for word in rest:
            if word in ("PUBLIC", "PRIVATE"):
                mode = word
            elif mode == "PUBLIC":
                public.append(word)
            elif mode == "PRIVATE":
                private.append(word)
        layers[name] = (public, private)
    return layers


def allowed_sets(layers):
    """For each layer: the layers it may include, and the libraries whose headers it may use."""
    def public_closure(target, seen):
        # What a target exposes to those that link it: itself, and its PUBLIC links, on down.
        if target in seen:
            return
        seen.add(target)
        if target.startswith("rowtrace_") and target[9:] in layers:
            for t in layers[target[9:]][0]:
                public_closure(t, seen)

    result = {}
    for name, (public, private) in layers.items():
        reach = set()
        for t in public + private:
            public_closure(t, reach)
        below = {t[9:] for t in reach if t.startswith("rowtrace_")} | {name}
        libraries = {t for t in reach if not t.startswith("rowtrace_")}
        result[name] = (below, libraries)
    return result


def check(src_dir, cmake_path):
    layers = read_layers(cmake_path)
    if not layers:
        print(f"{cmake_path}: no rowtrace_layer(...) declarations found")
        return 1
    allowed = allowed_sets(layers)
    problems = []
    for folder in sorted(os.listdir(src_dir)):
        path = os.path.join(src_dir, folder)
        if not os.path.isdir(path):
            continue
        if folder not in allowed:
            problems.append(f"src/{folder}: a folder that CMakeLists.txt declares no layer for")
            continue
        below, libraries = allowed[folder]
        for file in sorted(os.listdir(path)):
            if not file.endswith((".h", ".cpp")):
                continue
            is_test = file.endswith("_test.cpp")
            for number, line in enumerate(open(os.path.join(path, file), errors="replace"), 1):
                m = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', line)
                if not m:
                    continue
                where = f"src/{folder}/{file}:{number}"
                header = m.group(2)
                if m.group(1) == '"':
                    layer = header.split("/")[0] if "/" in header else folder
                    if layer in layers and layer not in below and not is_test:
                        problems.append(f"{where}: includes \"{header}\": {folder}/ does not link {layer}/ "
                                        f"(it may include {', '.join(sorted(below))})")
                    continue
                for pattern, owner in HEADER_OWNERS:
                    if pattern.match(header) and owner not in libraries:
                        problems.append(f"{where}: includes <{header}>, which belongs to {owner}; "
                                        f"only layers that link it may")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(check(sys.argv[1], sys.argv[2]))
