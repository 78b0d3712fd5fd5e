#!/usr/bin/env python3
"""scripts/crosscheck: the bed cross-check with LAMMPS, whose code is tribo_tools.lammps.crosscheck
(src/tribo_tools/lammps/). tribo_tools comes from PYTHONPATH (scripts/crosscheck puts src/ there) or
from the devel space (build/devel/env.sh)."""
import sys

from tribo_tools.lammps.crosscheck import main

sys.exit(main())
