# Collisions of one contact type over a window (docs/model.md §6). A collision is one contiguous overlap episode.
uint32 count                   # collisions that began in the window
float64 rate                   # 1/s, count / window
float64 mean_impact_speed      # m/s, mean normal approach speed at first contact
float64 charge_transferred     # C, mean charge moved onto the bead by transfer per collision (Delta Q^t)
float64 charge_relaxed         # C, mean charge moved onto the bead by relaxation per collision (Delta Q^r)
