// A checkpoint on disk, written so that a crash at any moment leaves a whole one: the new state goes to a
// temporary file beside the target, is flushed to the disk (fsync), and only then renamed over the old one.
#pragma once

#include <string>

#include "core/dem.h"

namespace tribo {

// Writes system.save() to `path` atomically; throws std::runtime_error naming the path and the cause.
void write_checkpoint(const DemSystem& system, const std::string& path);

// Restores `system` from the checkpoint at `path`; throws std::runtime_error naming the path.
void read_checkpoint(DemSystem& system, const std::string& path);

}  // namespace tribo
