# catkin_python_setup: the tools' Python package (src/tribo_tools) in the devel and install spaces
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["tribo_tools"], package_dir={"": "src"}))
