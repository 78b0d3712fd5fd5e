// The calibrated charging constants (docs/model.md §7): the one place δc and K_r's defaults live. The
// configuration's code defaults, its schema and the generated config/charging.yaml all take them from here.
// `tribo_calibrate --write` rewrites this file and config/charging.yaml together; rebuild after it.
#pragma once

#define TRIBO_CALIBRATED_TUNNELLING_DISTANCE 1.76e-07  // δc, m
#define TRIBO_CALIBRATED_RELAXATION_FRACTION 2.88e-08  // K_r per 1 µs
#define TRIBO_CALIBRATION_NOTE \
  "tunnelling_distance 1.76e-07 m, relaxation_fraction 2.88e-08 by tribo_calibrate on 2026-12-15 (README: Reproducing the study)"

#define TRIBO_TEXT_OF(x) TRIBO_TEXT_OF_(x)
#define TRIBO_TEXT_OF_(x) #x
