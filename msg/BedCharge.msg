# Charge of the bed and of each wall's account (docs/rig.md, docs/model.md §5); their sum is zero.
Header header               # stamp: sim time
float64 bead_charge         # C, sum of the bead charges
float64 plate_charge        # C
float64 side_wall_charge    # C
float64 lid_charge          # C
uint32 bead_count           # number of beads
float64 bed_mass            # kg, the bed's mass m_b (rig.yaml bed.mass, the beads weighed into the cup)
