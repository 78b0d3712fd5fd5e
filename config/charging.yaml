# calibrated: tunnelling_distance 1.76e-07 m, relaxation_fraction 2.88e-08 by tribo_calibrate on 2026-12-15 (README: Reproducing the study)
# Charge exchange at contacts (docs/model.md §5) and the field (§4), as calibrated (docs/model.md §7). Every key is
# checked on load. `--set charging.KEY=VALUE` on the tools overrides one.
enabled: true
tunnelling_distance: 1.76e-07   # m, δc (0 < δc <= 1e-4)
relaxation_fraction: 2.88e-08   # K_r, fraction of the charge difference relaxed per 1 µs (0..1)
initial_charge: 0             # C per bead at t = 0 (|q0| <= 1e-9)
work_function_bead: 4.40      # eV, glass
work_function_box: 4.90       # eV, polypropylene
# the field of the bead charges (docs/model.md §4; the production path meets its bound, see README)
reference_field: false        # true: the direct all-pairs sum every step (the reference path, slow)
field_threads: 2              # threads of the production path's sums (1 or 2)
field_refresh_interval: 30    # steps between sums of the field (its near part in a split bed) (1..10000)
field_motion_tolerance: 2.0e-7  # m, refresh early once the beads' RMS misfit against the field's extrapolation exceeds it (0..1e-3; 0: never)
field_charge_tolerance: 1.0e-4  # a bead's charge change is added to the field exactly once above this × mean |q| (0..1; 0: every change)
field_split_beads: 2000       # beds of at least this many beads split the field into near and far parts (2..1e8)
field_near_radius: 6.0e-3     # m, pairs beyond it are far only, within half of it near only (0..1; 0: no split)
field_far_interval: 600       # steps between all-pairs sums of the far part (1..1e6)
field_far_motion_tolerance: 1.0e-6  # m, as field_motion_tolerance, for the far part (0..1e-2)
# optional fields (docs/model.md §4), off by default; both act on the beads and at the contacts
plate_field: false            # the plate's accumulated charge as a uniform disc at the plate
external_field: [0, 0, 0]     # V/m, uniform (each component within ±1e8)
