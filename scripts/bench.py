#!/usr/bin/env python3
"""scripts/bench: the benchmark against LAMMPS, whose code is tribo_tools.lammps.bench
(src/tribo_tools/lammps/). tribo_tools comes from PYTHONPATH (scripts/bench puts src/ there) or
from the devel space (build/devel/env.sh)."""
import sys

from tribo_tools.lammps.bench import main

sys.exit(main())
