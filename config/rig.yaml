# The rig (docs/model.md §1–3, docs/rig.md). SI units throughout; every key is checked on load, and an unknown
# key, a wrong type or an out-of-range value stops the program with a message naming it.
# Every key at its default, then: unit, allowed values: meaning. Generated from src/core/config_schema.cpp by
# scripts/generate_config_docs: change a default or a range there; to run with other values, use a copy of
# this file or --set KEY=VALUE.
bead:                              # glass beads
  diameter: 2.0e-3                 # m, (0, 0.02]: diameter of every bead; below box.inner_radius
  material:
    youngs_modulus: 4.62e10        # Pa, (0, 1e+13]: Young's modulus of the beads
    poisson_ratio: 0.24            # [-0.99, 0.5]: Poisson's ratio of the beads
    density: 2500                  # kg/m^3, (0, 30000]: density of the beads
  work_function: 4.40              # eV, [0, 20]: work function of the beads (charging.yaml's work_function_bead replaces it)
box:                               # polypropylene cup: plate, side wall, optional lid, all moving with the shaker
  inner_radius: 0.025              # m, (0, 1]: inner radius of the cylinder
  wall_height: 0.05                # m, (0, 2]: side wall above the plate, for the fit check (the contact law's wall is unbounded)
  side_wall_contact_radius: 0      # m, [-10, 0]: side wall curvature in its contact law: 0 flat (docs/model.md), < 0 concave, below -bead.diameter (a cross-check probe)
  material:
    youngs_modulus: 1.3e9          # Pa, (0, 1e+13]: Young's modulus of the box
    poisson_ratio: 0.46            # [-0.99, 0.5]: Poisson's ratio of the box
    density: 910                   # kg/m^3, (0, 30000]: density of the box
  work_function: 4.90              # eV, [0, 20]: work function of the box (charging.yaml's work_function_box replaces it)
  lid:
    enabled: false                 # true or false: a lid closes the cup at box.lid.height
    height: 0.03                   # m, (0, 2]: lid above the plate's mean position, moving with the box; above bead.diameter and the bed
contacts:
  bead_bead:                       # glass–glass
    friction: 0.17                 # [0, 10]: Coulomb friction coefficient between beads
    restitution: 0.91              # (0, 1]: normal restitution between beads
  bead_box:                        # glass–PP
    friction: 0.23                 # [0, 10]: Coulomb friction coefficient between a bead and the box
    restitution: 0.60              # (0, 1]: normal restitution between a bead and the box
gravity: 9.81                      # m/s^2, [0, 100]: gravitational acceleration, along -z
integration:
  time_step: 1.0e-6                # s, (0, 0.001]: time step (the source's); at most a fifth of the shortest Hertz contact, warned below 6 steps per contact
  neighbour_skin: 5.0e-4           # m, (0, 0.01]: Verlet-list skin
  max_impact_speed: 0.5            # m/s, (0, 100]: largest impact speed expected, for the time-step check
  stepper: fixed                   # fixed or block: fixed: every bead at every time step (the reference); block: a bead at the time step only while it touches something or could, else in closed-form flight (see block_dense_share)
  block_steps: 64                  # time steps, integer in [1, 4096]: the block stepper's longest flight between two syncs of a bead, a power of two
  block_dense_share: 0.7           # [0, 1]: a block plan with at least this share of the beads active (touching something or could) steps every bead as the fixed stepper does until the plan ends, cheaper when most beads are in contact (0: never)
  block_masked_share: 0.35         # [0, 1]: a block plan below block_dense_share with at least this share of the beads active runs its steps' loops (kicks, drifts, gravity, q E) over every bead, the flying ones masked: the same run, cheaper once many beads are active (0: never)
bed:
  mass: 1.0e-3                     # kg, (0, 1]: bed mass: round(mass / bead mass) beads (1 g → 95, 8 g → 764); the settled bed must fit
  seed: 1                          # integer in [0, 4294967295]: seed of the random bed
  settle_time_max: 2.0             # s, (0, 100]: sim time after which settling gives up
  settle_speed: 2.0e-3             # m/s, (0, 1]: settled when the RMS bead speed is below this
shaker:                            # the drive from t = 0
  enabled: true                    # true or false: the shaker drives the box from t = 0
  frequency: 20                    # Hz, (0, 10000]: drive frequency, inside shaker.envelope
  amplitude: 1.5e-3                # m, [0, 0.1]: drive amplitude A, inside shaker.envelope (the default's Γ = Aω²/g ≈ 2.41)
  phase: 0                         # rad, [-6.28319, 6.28319]: phase of the drive at t = 0 (within ±2π)
  ramp_duration: 0                 # s, [0, 10000]: linear ramp of the amplitude from rest to shaker.amplitude
  envelope:                        # mini-shaker hardware limits (docs/rig.md)
    max_amplitude: 3.0e-3          # m, (0, 0.1]: largest amplitude the shaker takes
    min_frequency: 1               # Hz, (0, 10000]: lowest frequency; at most max_frequency
    max_frequency: 200             # Hz, (0, 10000]: highest frequency
    max_relative_acceleration: 10  # (0, 1000]: largest Γ = Aω²/g
  sensor_noise: 0                  # m, [0, 0.001]: standard deviation of the laser sensor's displacement reading
electrometer:                      # Faraday cup + electrometer (docs/rig.md); all errors zero: reads the true charge
  rate: 10                         # Hz, (0, 10000]: readings per second of sim time on electrometer/reading
  range: 2.0e-6                    # C, (0, 1]: full scale; beyond it the reading is flagged over-range
  resolution: 0                    # C, [0, 1e-06]: readings are multiples of it (0: exact)
  noise: 0                         # C, [0, 1e-06]: standard deviation of Gaussian noise per reading
  offset: 0                        # C, [-1e-06, 1e-06]: added to every reading
  drift: 0                         # C/s, [-1e-06, 1e-06]: added as drift × sim time
  stale_after: 1.0                 # s, (0, 10000]: sim time without bed/charge before a reading is marked invalid
output:                            # rates in Hz of sim time (0 = not written)
  particle_states_rate: 50         # Hz, [0, 100000]: particles/states
  shaker_state_rate: 1000          # Hz, [0, 100000]: shaker/state
  bed_charge_rate: 100             # Hz, [0, 100000]: bed/charge
  collision_stats_rate: 10         # Hz, [0, 100000]: collisions/stats
  collision_window: 3.0            # s, (0, 10000]: moving window of collisions/stats (docs/model.md §6)
  tf_rate: 100                     # Hz, [0, 10000]: rig -> plate transform on /tf (nodes only)
  compression: none                # none or lz4: compression of the bag
run:
  duration: 20                     # s, [0, 1e+06]: sim time of vibration after settling
