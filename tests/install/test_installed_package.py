#!/usr/bin/python3
"""ncp as a user installs it: `cmake --install` into a fresh prefix, then examples/cpp built
against the installed CMake package and, by hand, through pkg-config (docs/library.md).

Checks that step_circuit (ncp::core) links no MuJoCo, Box2D or TBB and prints what
`ncp simulate` prints for the same observations; that run_task (ncp::ncp) gives `ncp run`'s
mean return; that the installed CLI runs; and that the Python package lands in the
interpreter's own site directory under the default prefix. Exits nonzero on the first failure.
"""

import argparse
import csv
import os
import pathlib
import re
import shutil
import subprocess
import sys

OBSERVATIONS = [(-0.5, 0.0), (-0.45, 0.01), (-0.3, 0.03), (0.1, 0.05), (0.4, 0.02), (0.5, -0.01)]


def run(*command, **kwargs):
    result = subprocess.run([str(c) for c in command], capture_output=True, text=True, **kwargs)
    if result.returncode != 0:
        sys.exit(f"FAILED ({result.returncode}): {' '.join(map(str, command))}\n"
                 f"{result.stdout}\n{result.stderr}")
    return result.stdout


def check(condition, message):
    if not condition:
        sys.exit(f"FAILED: {message}")
    print(f"ok: {message}")


def needed_libraries(binary):
    return re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", run("readelf", "-d", binary))


def step_circuit_rows(binary):
    stdin = "".join(f"{x} {v}\n" for x, v in OBSERVATIONS)
    out = run(binary, input=stdin)
    return [[float(x) for x in line.split()] for line in out.splitlines()]


def simulate_rows(ncp, work):
    observations = work / "observations.csv"
    observations.write_text("position,velocity\n" +
                            "".join(f"{x},{v}\n" for x, v in OBSERVATIONS))
    out = run(ncp, "simulate", "mountaincar-gym", "--circuit", "trained", "--observations",
              observations)
    rows = list(csv.reader(out.splitlines()))
    return [[float(x) for x in row[1:]] for row in rows[1:]]  # without the step column


def check_same_rows(mine, theirs, what):
    check(len(mine) == len(OBSERVATIONS) and len(mine) == len(theirs),
          f"{what}: one row per observation ({len(mine)} and {len(theirs)})")
    worst = max(abs(a - b) for r, s in zip(mine, theirs) for a, b in zip(r, s, strict=True))
    check(worst <= 1e-9, f"{what}: action and potentials equal ncp simulate's (worst {worst:.2g})")


def build_with_cmake(args, prefix, build, core_only):
    # The core's package must not even look for what only the environments need.
    hide = [f"-DCMAKE_DISABLE_FIND_PACKAGE_{p}=ON" for p in ("mujoco", "box2d", "TBB")]
    run(args.cmake, "-S", args.source_dir / "examples" / "cpp", "-B", build, "-G", "Ninja",
        f"-DCMAKE_PREFIX_PATH={prefix}", "-DCMAKE_BUILD_TYPE=Release",
        "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Werror",
        f"-DNCP_EXAMPLE_ENVIRONMENTS={'OFF' if core_only else 'ON'}",
        *(hide if core_only else []))
    run(args.cmake, "--build", build)
    return build


def build_with_pkg_config(args, prefix, work):
    env = dict(os.environ, PKG_CONFIG_PATH=str(prefix / args.libdir / "pkgconfig"))
    flags = run("pkg-config", "--cflags", "--libs", "ncp-core", env=env).split()
    binary = work / "step_circuit_pc"
    run("g++", "-O2", args.source_dir / "examples" / "cpp" / "step_circuit.cpp", "-o", binary,
        *flags)
    return binary


def check_python(args, prefix):
    package = prefix / args.python_dir / "ncp"
    check(any(package.glob("_ncp*.so")) and (package / "__init__.py").is_file(),
          f"the Python package is installed in {package}")
    env = dict(os.environ, PYTHONPATH=str(prefix / args.python_dir))
    out = run("/usr/bin/python3", "-c", "import ncp; print(ncp.__file__)", cwd="/", env=env)
    check(out.startswith(str(package)), "it imports from there")
    site = pathlib.Path("/usr/local") / args.python_dir
    paths = run("/usr/bin/python3", "-c", "import sys; print('\\n'.join(sys.path))",
                env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"}).split()
    check(str(site) in paths, f"under the default prefix it goes to {site}, on sys.path")


def main():
    parser = argparse.ArgumentParser()
    for name in ("build-dir", "source-dir", "out-dir"):
        parser.add_argument(f"--{name}", type=lambda p: pathlib.Path(p).resolve(), required=True)
    parser.add_argument("--cmake", required=True)
    parser.add_argument("--libdir", required=True)
    parser.add_argument("--python-dir", default="")
    args = parser.parse_args()

    work = args.out_dir
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    prefix = work / "prefix"
    run(args.cmake, "--install", args.build_dir, "--prefix", prefix)
    ncp = prefix / "bin" / "ncp"
    check("mountaincar-gym" in run(ncp, "tasks"), "the installed CLI runs")

    core = build_with_cmake(args, prefix, work / "build-core", core_only=True)
    libraries = needed_libraries(core / "step_circuit")
    check(not [n for n in libraries if re.match(r"lib(mujoco|box2d|tbb)", n)],
          f"step_circuit (ncp::core, found with MuJoCo, Box2D and TBB hidden) needs none of "
          f"them: {libraries}")
    full = build_with_cmake(args, prefix, work / "build-full", core_only=False)
    check(any(n.startswith("libmujoco") for n in needed_libraries(full / "run_task")),
          "run_task (ncp::ncp) links MuJoCo")
    reference = simulate_rows(ncp, work)
    check_same_rows(step_circuit_rows(core / "step_circuit"), reference, "CMake package")
    check_same_rows(step_circuit_rows(build_with_pkg_config(args, prefix, work)), reference,
                    "pkg-config")

    mine = run(full / "run_task", "mountaincar-gym", "trained")
    theirs = run(ncp, "run", "mountaincar-gym", "--circuit", "trained", "--episodes", "100",
                 "--seed", "1")
    mean = float(re.search(r"mean return (\S+)", mine).group(1))
    their_mean = float(re.search(r"return\s+mean (\S+)", theirs).group(1))
    check(abs(mean - their_mean) <= 1e-4, f"run_task's mean {mean} is ncp run's {their_mean}")

    if args.python_dir:
        check_python(args, prefix)


if __name__ == "__main__":
    main()
