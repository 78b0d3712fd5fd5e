# calibrated: tunnelling_distance 1.76e-07 m, relaxation_fraction 2.88e-08 by tribo_calibrate on 2026-12-15 (README: Reproducing the study)
# Charge exchange at contacts (docs/model.md §5) and the field (§4), as calibrated (docs/model.md §7). Every key is
# checked on load. `--set charging.KEY=VALUE` on the tools overrides one.
# Every key at its default, then: unit, allowed values: meaning. Generated from src/core/config_schema.cpp by
# scripts/generate_config_docs: change a default or a range there; to run with other values, use a copy of
# this file or --set KEY=VALUE.
enabled: true                       # true or false: charge exchange at contacts; without a charging file the tools run mechanics only
tunnelling_distance: 1.76e-07       # m, (0, 0.0001]: tunnelling distance δc, as calibrated (docs/model.md §7)
relaxation_fraction: 2.88e-08       # per µs, [0, 1]: K_r, the fraction of the charge difference relaxed per 1 µs, as calibrated
initial_charge: 0                   # C, [-1e-09, 1e-09]: q0, every bead's charge at t = 0
work_function_bead: 4.40            # eV, [0, 20]: glass; replaces rig.yaml's bead.work_function
work_function_box: 4.90             # eV, [0, 20]: polypropylene; replaces rig.yaml's box.work_function
# the field of the bead charges (docs/model.md §4; the production path meets its bound, see README)
reference_field: false              # true or false: the direct all-pairs sum every step (the reference path, slow)
field_threads: 2                    # integer in [1, 2]: threads of the production path's sums
field_thread_beads: 2000            # beads, integer in [2, 100000000]: beds of fewer beads sum on one thread whatever field_threads says (the hand-over to the second costs more than half a sum there; the same field either way)
field_refresh_interval: 30          # steps, integer in [1, 10000]: steps between sums of the field (its near part in a split bed)
field_motion_tolerance: 2.0e-7      # m, [0, 0.001]: refresh early once the beads' RMS misfit against the field's extrapolation exceeds it, the block stepper's interval ending there (0: never)
field_charge_tolerance: 1.0e-4      # [0, 1]: a bead's charge change is added to the field exactly once above this × mean |q| (0: every change)
field_rebase_beads: 0               # beads, integer in [0, 64]: an early refresh moved on by at most this many beads puts them alone on new lines, O(N) each, instead of the all-pairs sum (0: always the sum; unsplit fields)
field_split_beads: 2000             # beads, integer in [2, 100000000]: beds of at least this many beads split the field into near and far parts
field_near_radius: 6.0e-3           # m, [0, 1]: pairs beyond it are far only, within half of it near only (0: no split)
field_far_interval: 600             # steps, integer in [1, 1000000]: steps between all-pairs sums of the far part
field_far_motion_tolerance: 1.0e-6  # m, [0, 0.01]: as field_motion_tolerance, for the far part
# optional fields (docs/model.md §4), off by default; both act on the beads and at the contacts
plate_field: false                  # true or false: the plate's accumulated charge as a uniform disc at the plate
external_field: [0, 0, 0]           # V/m, [x, y, z], each in [-1e+08, 1e+08]: uniform external field
