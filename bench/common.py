"""What the benchmark scripts share: their arguments, how they start MPI jobs, the machine
they describe, and rendering with a report. Run as a program, it prints these for the
shell scripts (bench/lib.sh): `common.py mpirun`, `common.py machine ROWTRACE`.

Every script takes `BUILD [--quick] [--out DIR]` and runs with /usr/bin/python3, where
Debian's matplotlib is.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

PYTHON = "/usr/bin/python3"
# Shared memory and TCP only (OpenMPI's UCX/OFI probes cost start-up and find nothing
# here); processes unbound, since ranks share this machine's cores with their threads.
MPIRUN = ["mpirun", "--oversubscribe", "--bind-to", "none", "--mca", "pml", "ob1", "--mca", "btl",
          "vader,self,tcp", "--mca", "mtl", "^ofi"]
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def arguments(description, default_out, quick_help="the short version", add_options=None):
    """BUILD [--quick] [--out DIR], plus what `add_options(parser)` adds; fails with exit 2
    when BUILD holds no rowtrace."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("build", help="the build folder, which holds rowtrace")
    p.add_argument("--quick", action="store_true", help=quick_help)
    p.add_argument("--out", default=default_out, help="where results go (default: %(default)s)")
    if add_options:
        add_options(p)
    a = p.parse_args()
    a.rowtrace = os.path.abspath(os.path.join(a.build, "rowtrace"))
    if not os.access(a.rowtrace, os.X_OK):
        p.error(f"no {a.rowtrace}: build first (make build)")
    os.makedirs(a.out, exist_ok=True)
    return a


def machine(rowtrace):
    """One line: CPU, cores, memory, kernel and Embree's ISA."""
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    mem = next((int(l.split()[1]) // (1024 * 1024) for l in open("/proc/meminfo") if l.startswith("MemTotal")), 0)
    info = subprocess.run([rowtrace, "info"], capture_output=True, text=True, check=True).stdout
    isa = next((l.split()[1] for l in info.splitlines() if l.startswith("isa")), "?")
    u = os.uname()
    return f"{cpu}, {os.cpu_count()} cores, {mem} GiB, {u.sysname} {u.release}, Embree ISA {isa}"


def render(rowtrace, args, ranks=0):
    """Renders with `args` (after `render`), on `ranks` MPI ranks (0: no mpirun), and
    returns the report. A failed render raises."""
    with tempfile.NamedTemporaryFile(suffix=".json") as report:
        launcher = MPIRUN + ["-np", str(ranks)] if ranks else []
        cmd = launcher + [rowtrace, "render"] + list(args) + ["--quiet", "--report", report.name]
        if "-o" not in args and "--output" not in args:
            cmd.append("--no-image")
        subprocess.run(cmd, check=True, env=ENV)
        return json.load(open(report.name))


def median_and_min(values):
    return statistics.median(values), min(values)


if __name__ == "__main__":
    if sys.argv[1:] == ["mpirun"]:
        print("\n".join(MPIRUN))
    elif len(sys.argv) == 3 and sys.argv[1] == "machine":
        print(machine(sys.argv[2]))
    else:
        sys.exit("usage: common.py mpirun | common.py machine ROWTRACE")
