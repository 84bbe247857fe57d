// CSV rows: numbers with 10 significant digits, NaN as an empty field (a bin with no particles
// has no value, and an empty field is what pandas and numpy read as missing).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <type_traits>

namespace segdem::analyze {

class CsvRow {
public:
  CsvRow& operator<<(const std::string& s) { return field(quoted(s)); }
  CsvRow& operator<<(const char* s) { return field(quoted(s)); }
  CsvRow& operator<<(double x) {
    if (!std::isfinite(x)) return field("");
    if (x == 0) x = 0; // no "-0"
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", x);
    return field(buf);
  }
  template <class T>
  requires std::is_integral_v<T> CsvRow& operator<<(T x) { return field(std::to_string(x)); }
  std::string line() const { return text_ + "\n"; }

private:
  // RFC 4180: a text with a comma, quote or line break goes in quotes, quotes doubled.
  static std::string quoted(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
  }
  CsvRow& field(const std::string& s) {
    if (!first_) text_ += ',';
    text_ += s;
    first_ = false;
    return *this;
  }
  std::string text_;
  bool first_ = true;
};

} // namespace segdem::analyze
