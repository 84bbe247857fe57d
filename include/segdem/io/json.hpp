// The two pieces every JSON writer of the tools needs (segdem-bench --json, segdem-partition
// --json, segdem-analyze's summary.json): a quoted, escaped string and a number, null when it is
// not finite (JSON has no NaN).
#pragma once

#include <string>
#include <string_view>

namespace segdem {

std::string json_string(std::string_view s);
std::string json_number(double x, int significant_digits = 10);

} // namespace segdem
