"""`pip install .`: builds the robohop Python package with the project's CMake.

The extension (`robohop._robohop`) and the OpenCV I/O plugin are built by
CMake (targets `_robohop robohop_opencv_io`, tests and benchmarks off) in
build/pip/cmake (ROBOHOP_BUILD_DIR overrides it, e.g. an existing configured
`build`), then copied into the package beside the pure-Python files of
python/robohop/ (plugins beside the extension are found: core/plugin.h).
Environment: CMAKE_BUILD_PARALLEL_LEVEL (jobs), ROBOHOP_CMAKE_ARGS (extra
configure arguments, e.g. -DROBOHOP_WITH_TORCH=OFF), ROBOHOP_PIP_TARGETS
(default `_robohop robohop_opencv_io`; add `robohop_torch` to ship the
neural-model plugin too). Only Debian's setuptools and wheel are needed:

    /usr/bin/python3 -m pip install --no-build-isolation --no-deps .
"""
import os
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))


def version():
    with open(os.path.join(HERE, "CMakeLists.txt")) as f:
        return re.search(r"project\(robohop VERSION ([0-9.]+)", f.read()).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.path.abspath(os.environ.get("ROBOHOP_BUILD_DIR") or os.path.join(HERE, "build", "pip", "cmake"))
        os.makedirs(build_dir, exist_ok=True)
        if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
            configure = ["cmake", "-S", HERE, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                         "-DROBOHOP_BUILD_TESTS=OFF", "-DROBOHOP_BUILD_BENCH=OFF", f"-DPython_EXECUTABLE={sys.executable}"]
            if shutil.which("ninja"):
                configure += ["-G", "Ninja"]
            configure += shlex.split(os.environ.get("ROBOHOP_CMAKE_ARGS", ""))
            subprocess.check_call(configure)
        targets = os.environ.get("ROBOHOP_PIP_TARGETS", "_robohop robohop_opencv_io").split()
        subprocess.check_call(["cmake", "--build", build_dir, "--target", *targets])
        package = os.path.join(build_dir, "python", "robohop")
        built = [f for f in os.listdir(package) if f.startswith("_robohop") and f.endswith(".so")]
        if len(built) != 1:
            sys.exit(f"robohop: expected one _robohop*.so in {package}, found {built or 'none'} "
                     "(is python3-dev / pybind11-dev installed? CMake says 'Python package OFF' otherwise)")
        out = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        shutil.copyfile(os.path.join(package, built[0]), out)
        plugins = os.path.join(build_dir, "lib", "robohop")
        for name in sorted(os.listdir(plugins)) if os.path.isdir(plugins) else []:
            if name.endswith(".so"):
                shutil.copyfile(os.path.join(plugins, name), os.path.join(os.path.dirname(out), name))


setup(
    version=version(),
    packages=["robohop"],
    package_dir={"robohop": "python/robohop"},
    package_data={"robohop": ["*.pyi", "py.typed", "*.so"]},
    ext_modules=[Extension("robohop._robohop", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": os.path.join("build", "pip")}},
    zip_safe=False,
)
