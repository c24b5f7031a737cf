"""Builds the extension kinoatlas._core with the project's CMake (the
library and the pybind11 module, nothing else) for `pip install .`; the
rest of the package's description is pyproject.toml.

KINOATLAS_CMAKE_ARGS adds CMake arguments (e.g. -DKINOATLAS_WITH_OMPL=OFF);
CMAKE_BUILD_PARALLEL_LEVEL sets the build's jobs (default: every core).
"""
import os
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


def project_version():
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        found = re.search(r"project\(kinoatlas\s+VERSION\s+([0-9.]+)", f.read())
    if not found:
        sys.exit("setup.py: no project(kinoatlas VERSION ...) in CMakeLists.txt")
    return found.group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.abspath(os.path.join(self.build_temp, "cmake"))
        configure = ["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                     f"-DPython3_EXECUTABLE={sys.executable}", "-DKINOATLAS_WITH_PYTHON=ON",
                     "-DKINOATLAS_BUILD_TESTS=OFF", "-DKINOATLAS_BUILD_BENCH=OFF",
                     *shlex.split(os.environ.get("KINOATLAS_CMAKE_ARGS", ""))]
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", build, "--target", "kinoatlas_python", "-j", jobs], check=True)
        package = os.path.join(build, "python", "kinoatlas")
        built = [f for f in os.listdir(package) if f.startswith("_core") and f.endswith(".so")]
        if len(built) != 1:
            sys.exit(f"setup.py: expected one _core*.so in {package}, found {built}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(os.path.join(package, built[0]), target)


setup(
    version=project_version(),
    ext_modules=[Extension("kinoatlas._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    # Beside the project's own build/ (CMake's), not in it.
    options={"build": {"build_base": "build-pip"}},
)
