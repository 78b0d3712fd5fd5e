# Charge exchange at contacts (MODEL.md §5), as calibrated (MODEL.md §7).
enabled: true
tunnelling_distance: 2.0e-7   # m, δc
relaxation_fraction: 6.0e-7   # K_r, fraction of the charge difference relaxed per 1 µs
initial_charge: 0             # C per bead at t = 0
work_function_bead: 4.40      # eV, glass
work_function_box: 4.90       # eV, polypropylene
