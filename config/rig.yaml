# The rig (docs/model.md §1–3, docs/rig.md). SI units throughout; every key is checked on load, and an unknown
# key, a wrong type or an out-of-range value stops the program with a message naming it.
bead:                      # glass beads
  diameter: 2.0e-3         # m
  material:
    youngs_modulus: 4.62e10  # Pa
    poisson_ratio: 0.24
    density: 2500          # kg/m^3
  work_function: 4.40      # eV (charging.yaml may override)
box:                       # polypropylene cup: plate, side wall, optional lid, all moving with the shaker
  inner_radius: 0.025      # m
  wall_height: 0.05        # m, for the fit check; the contact law treats the side wall as unbounded
  side_wall_contact_radius: 0  # m, side wall curvature in its contact law: 0 flat (docs/model.md), < 0 concave (a cross-check probe)
  material:
    youngs_modulus: 1.3e9  # Pa
    poisson_ratio: 0.46
    density: 910           # kg/m^3
  work_function: 4.90      # eV
  lid:
    enabled: false
    height: 0.03           # m above the plate's mean position
contacts:
  bead_bead: {friction: 0.17, restitution: 0.91}   # glass–glass
  bead_box:  {friction: 0.23, restitution: 0.60}   # glass–PP
gravity: 9.81              # m/s^2, along -z
integration:
  time_step: 1.0e-6        # s (the source's step)
  neighbour_skin: 5.0e-4   # m, Verlet-list skin
  max_impact_speed: 0.5    # m/s, for the time-step check
bed:
  mass: 1.0e-3             # kg (1 g → 95 beads, 8 g → 764)
  seed: 1
  settle_time_max: 2.0     # s of sim time
  settle_speed: 2.0e-3     # m/s, settled when the RMS bead speed is below this
shaker:                    # the drive from t = 0
  enabled: true
  frequency: 20            # Hz
  amplitude: 1.5e-3        # m  (Γ = Aω²/g ≈ 2.41)
  phase: 0                 # rad
  ramp_duration: 0         # s
  envelope:                # mini-shaker hardware limits (docs/rig.md)
    max_amplitude: 3.0e-3  # m
    min_frequency: 1       # Hz
    max_frequency: 200     # Hz
    max_relative_acceleration: 10
  sensor_noise: 0          # m, standard deviation of the laser sensor's displacement reading
electrometer:              # Faraday cup + electrometer (docs/rig.md); all errors zero: reads the true charge
  rate: 10                 # Hz of sim time, electrometer/reading
  range: 2.0e-6            # C, full scale; beyond it the reading is flagged over-range
  resolution: 0            # C, readings are multiples of it (0: exact)
  noise: 0                 # C, standard deviation of Gaussian noise per reading
  offset: 0                # C, added to every reading
  drift: 0                 # C/s of sim time
  stale_after: 1.0         # s of sim time without bed/charge before a reading is marked invalid
output:                    # rates in Hz of sim time (0 = not written)
  particle_states_rate: 50
  shaker_state_rate: 1000
  bed_charge_rate: 100
  collision_stats_rate: 10
  collision_window: 3.0    # s, moving window of collisions/stats
  tf_rate: 100             # Hz, rig -> plate transform on /tf (nodes only)
  compression: none        # none | lz4
run:
  duration: 20             # s of vibration after settling
