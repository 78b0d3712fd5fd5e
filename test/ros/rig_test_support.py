"""Shared by the rostest scripts: where the package and its built executables are."""
import os

PACKAGE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def binary(name):
    """An executable of tribo_rig's devel space (found through CMAKE_PREFIX_PATH, set by its env.sh)."""
    for path in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        candidate = os.path.join(path, "lib", "tribo_rig", name)
        if os.path.exists(candidate):
            return candidate
    raise AssertionError(f"{name} not found under CMAKE_PREFIX_PATH (source build/devel/setup.bash)")
