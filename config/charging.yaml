# Charge exchange at contacts (MODEL.md §5) and the field (§4), as calibrated (MODEL.md §7). Every key is
# checked on load. `--set charging.KEY=VALUE` on the tools overrides one.
enabled: true
tunnelling_distance: 2.0e-7   # m, δc (0 < δc <= 1e-4)
relaxation_fraction: 6.0e-7   # K_r, fraction of the charge difference relaxed per 1 µs (0..1)
initial_charge: 0             # C per bead at t = 0 (|q0| <= 1e-9)
work_function_bead: 4.40      # eV, glass
work_function_box: 4.90       # eV, polypropylene
# the field of the bead charges
reference_field: false        # true: the direct all-pairs sum every step (the reference path, slow)
field_refresh_interval: 30    # steps between direct sums in the production path (1..10000)
field_charge_tolerance: 3.0e-4  # refresh early when the charges moved by more than this fraction of the bed's (0..1)
field_threads: 2              # threads of the production path's direct sums (1 or 2)
# optional fields (MODEL.md §4), off by default; both act on the beads and at the contacts
plate_field: false            # the plate's accumulated charge as a uniform disc at the plate
external_field: [0, 0, 0]     # V/m, uniform (each component within ±1e8)
