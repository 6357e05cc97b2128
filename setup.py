"""`pip install .`: the Python module geosph built by CMake (the target geosph_python).

The module links the static geosph libraries, so the installed file stands alone (beside the
system libraries it was built against: PETSc, HDF5, OpenMP). GEOSPH_BUILD_DIR=<a configured build
tree with GEOSPH_PYTHON=ON> reuses that tree (only geosph_python is built); otherwise a Release tree
is configured under pip's build directory. GEOSPH_CMAKE_ARGS adds configure arguments.
"""
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = pathlib.Path(__file__).resolve().parent


def version():
    m = re.search(r"project\(geosph VERSION ([0-9.]+)", (SOURCE / "CMakeLists.txt").read_text())
    if not m:
        sys.exit("setup.py: no 'project(geosph VERSION x.y.z' in CMakeLists.txt")
    return m.group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        given = os.environ.get("GEOSPH_BUILD_DIR")
        build = pathlib.Path(given).resolve() if given else pathlib.Path(self.build_temp).resolve() / "cmake"
        if given and not (build / "CMakeCache.txt").exists():
            sys.exit(f"setup.py: GEOSPH_BUILD_DIR={given} is not a configured CMake build tree (no CMakeCache.txt)")
        if not given:
            subprocess.check_call(["cmake", "-S", str(SOURCE), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                                   "-DGEOSPH_PYTHON=ON", "-DGEOSPH_TESTS=OFF", f"-DPython3_EXECUTABLE={sys.executable}"]
                                  + shlex.split(os.environ.get("GEOSPH_CMAKE_ARGS", "")))
        subprocess.check_call(["cmake", "--build", str(build), "--target", "geosph_python",
                               "-j", os.environ.get("GEOSPH_JOBS", str(os.cpu_count() or 1))])
        built = build / "python" / f"geosph{sysconfig.get_config_var('EXT_SUFFIX')}"
        if not built.exists():
            sys.exit(f"setup.py: {built} was not built (is GEOSPH_PYTHON on in {build}, and for this Python?)")
        out = pathlib.Path(self.get_ext_fullpath(ext.name))
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, out)


setup(version=version(), packages=[], py_modules=[], ext_modules=[CMakeExtension("geosph")], cmdclass={"build_ext": CMakeBuild}, zip_safe=False)
