# The drive the shaker applies from sim time header.stamp (= t0) on, phase-continuously (docs/rig.md).
Header header            # stamp: t0, sim time the drive takes effect
bool enabled             # false: the amplitude ramps to zero and the plate rests
float64 frequency        # Hz
float64 amplitude        # m, target amplitude, reached after ramp_duration
float64 phase            # rad, phase of the displacement A sin(phase) at t0
float64 ramp_duration    # s, linear ramp from the amplitude in force at t0 to the target
