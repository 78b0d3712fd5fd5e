# The laser displacement sensor on the plate (docs/rig.md).
Header header                   # stamp: sim time of the sample
float64 displacement            # m, plate position about its mean
float64 velocity                # m/s
float64 acceleration            # m/s^2
float64 frequency               # Hz, drive frequency in force
float64 amplitude               # m, amplitude in force (during a ramp: the instantaneous value)
float64 relative_acceleration   # dimensionless, Gamma = A (2 pi f)^2 / g
uint32 drives_published         # shaker/drive messages the shaker had published by this sample (the simulator
                                # steps past a sample's time only once it has them all; 0 from a real rig)
