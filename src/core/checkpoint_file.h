// A checkpoint on disk, written so that a crash at any moment leaves a whole one: the new state goes to a
// temporary file beside the target, is flushed to the disk (fsync), and only then renamed over the old one.
#pragma once

#include <string>

#include "core/dem.h"

namespace tribo {

// Writes `data` to `path` atomically. With keep_previous, the file it replaces stays as path + ".previous"
// until the new one is whole (a crash between the two renames leaves both the old and the new whole).
// Throws std::runtime_error naming the path and the cause.
void write_file_atomically(const std::string& path, const std::string& data, bool keep_previous = false);

// Writes system.save() to `path` atomically.
void write_checkpoint(const DemSystem& system, const std::string& path);

// Restores `system` from the checkpoint at `path`; throws std::runtime_error naming the path.
void read_checkpoint(DemSystem& system, const std::string& path);

}  // namespace tribo
