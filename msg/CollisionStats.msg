# Collision bookkeeping over a moving window, per contact type (docs/rig.md, docs/model.md §6).
Header header                      # stamp: sim time at the end of the window
float64 window                     # s, window length
ContactTypeStats bead_bead
ContactTypeStats bead_plate
ContactTypeStats bead_side_wall
ContactTypeStats bead_lid
