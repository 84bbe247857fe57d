// The output folder of segdem-analyze: checked before any work (an earlier analysis is never
// replaced without --overwrite), files written complete-or-not-at-all (name.part, then renamed).
#pragma once

#include <string>
#include <vector>

namespace segdem::analyze {

// Throws InputError if `dir` holds any of `names` and !overwrite, or exists and is no folder.
// Creates nothing: a run that fails later leaves no empty folder behind.
void check_output(const std::string& dir, const std::vector<std::string>& names, bool overwrite);

// Creates `dir` if needed; throws std::runtime_error if it cannot be written.
void create_output(const std::string& dir);

// Writes dir/name atomically; throws std::runtime_error naming the file on failure.
void write_file(const std::string& dir, const std::string& name, const std::string& text);

} // namespace segdem::analyze
