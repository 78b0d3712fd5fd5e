# One reading of the Faraday cup and electrometer (docs/rig.md).
Header header              # stamp: sim time of the reading
float64 charge             # C, as the instrument reads it (resolution, noise, offset, drift applied)
float64 specific_charge    # C/kg (1 nC/g = 1e-6 C/kg)
float64 bed_mass           # kg, used for specific_charge: ~bed_mass if set (a weighed bed), else bed/charge's
float64 range              # C, full scale of the selected range
bool overrange             # |charge| beyond range: charge is clipped to +-range
bool valid                 # false when no bed/charge arrived within the stale time
