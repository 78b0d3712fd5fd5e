# States of all beads of the simulated bed at one instant (docs/rig.md).
Header header                              # stamp: sim time; frame_id: rig (plate's mean position, z up)
float64[] radius                           # m
geometry_msgs/Point[] position             # m, bead centres in the rig frame
geometry_msgs/Vector3[] velocity           # m/s
geometry_msgs/Vector3[] angular_velocity   # rad/s
float64[] charge                           # C
