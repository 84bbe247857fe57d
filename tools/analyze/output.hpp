// The output folder of segdem-analyze: checked before any work (an earlier analysis is never
// replaced without --overwrite), files written complete-or-not-at-all (name.part, then renamed).
#pragma once

#include <string>
#include <vector>

namespace segdem::analyze {

// Creates `dir` if needed. Throws InputError if it holds any of `names` and !overwrite, or if
// it is not a writable folder.
void prepare_output(const std::string& dir, const std::vector<std::string>& names, bool overwrite);

// Writes dir/name atomically; throws std::runtime_error naming the file on failure.
void write_file(const std::string& dir, const std::string& name, const std::string& text);

} // namespace segdem::analyze
