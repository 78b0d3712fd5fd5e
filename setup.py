# catkin_python_setup: the tools' Python package (src/tribo_tools, with tribo_tools.lammps) in the devel and
# install spaces
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["tribo_tools", "tribo_tools.lammps"], package_dir={"": "src"}))
