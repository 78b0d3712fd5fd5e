#!/usr/bin/env python3
"""scripts/collisions: the per-collision cross-check with LAMMPS, whose code is tribo_tools.lammps.collisions
(src/tribo_tools/lammps/). tribo_tools comes from PYTHONPATH (scripts/collisions puts src/ there) or
from the devel space (build/devel/env.sh)."""
import sys

from tribo_tools.lammps.collisions import main

sys.exit(main())
