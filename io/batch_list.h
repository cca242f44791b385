// A list of sample files for a batch (`anisofit compare materials.list --out DIR`,
// docs/batch.md): one path a line, relative paths from the list's own folder, blank lines and
// lines starting with '#' skipped, trailing spaces and a CR line end ignored.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace anisofit {

// The paths a list names, in order. Throws Error naming the list and the line for a line that
// holds a NUL byte or is longer than a path can be (4096 bytes), and for a list that cannot be
// read.
std::vector<std::filesystem::path> read_batch_list(const std::string& list_path);

}  // namespace anisofit
