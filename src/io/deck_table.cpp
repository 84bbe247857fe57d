#include "deck_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace segdem::deck {

void fail(const std::string& message) {
  throw DeckError(message);
}

std::string shortest(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[40];
  const auto result = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, result.ptr);
}

std::string vec_text(const Vec3& v) {
  std::string s = "[";
  s += shortest(v.x()) + ", " + shortest(v.y()) + ", " + shortest(v.z());
  return s + "]";
}

std::string approx(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

namespace {

char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two
// neighbouring characters each cost 1; case is ignored.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::vector<std::string> split_lines(std::string_view text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

// Byte offset of a 1-based toml++ column, which counts UTF-8 code points.
std::size_t byte_offset(const std::string& line, std::size_t column) {
  std::size_t points = 1, i = 0;
  while (i < line.size() && points < column) {
    ++i;
    while (i < line.size() && (static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) ++i;
    ++points;
  }
  return i;
}

// Whether one dotted key contains the other ("feed" and "feed.mass_rate").
bool related(std::string_view a, std::string_view b) {
  if (a.size() < b.size()) std::swap(a, b);
  if (a.substr(0, b.size()) != b) return false;
  return a.size() == b.size() || b.empty() || a[b.size()] == '.' || a[b.size()] == '[';
}

} // namespace

std::string join(Keys keys) {
  std::string s;
  for (std::string_view k : keys) s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

namespace {

// For a key put at the top of the deck (before any [section]), the section it belongs to.
std::string home_section(std::string_view key) {
  for (std::string_view section : section_keys("")) {
    const Keys keys = section_keys(section);
    if (std::find(keys.begin(), keys.end(), key) != keys.end())
      return std::string(section) + "." + std::string(key);
  }
  return {};
}

} // namespace

std::optional<std::string_view> closest(std::string_view word, Keys candidates) {
  const std::size_t limit = word.size() <= 3 ? 1 : word.size() <= 8 ? 2 : 3;
  std::optional<std::string_view> best;
  std::size_t best_distance = limit + 1;
  for (std::string_view c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::string did_you_mean(std::string_view word, Keys candidates, std::string_view prefix,
                         char quote) {
  // The paper's symbols, which a user sweeping its study reaches for first.
  static constexpr std::pair<std::string_view, std::string_view> kPaperNames[] = {
      {"contact.mu_s", "the sliding friction mu_s is contact.mu_pp and contact.mu_pw"},
      {"contact.mu_r", "the rolling friction mu_r is contact.rolling.coefficient_pp and "
                       "contact.rolling.coefficient_pw"},
  };
  const std::string full = std::string(prefix) + std::string(word);
  for (const auto& [name, hint] : kPaperNames)
    if (full == name) return " (" + std::string(hint) + ")";
  const std::optional<std::string_view> best = closest(word, candidates);
  if (!best) return {};
  return " (did you mean " + std::string(1, quote) + std::string(prefix) + std::string(*best) +
         std::string(1, quote) + "?)";
}

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a floating-point number";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::array:
    return "an array";
  case toml::node_type::table:
    return "a table";
  default:
    return "a date/time";
  }
}

std::string describe(const Bounds& b, std::string_view name) {
  const std::string n(name);
  const bool has_lo = std::isfinite(b.lo), has_hi = std::isfinite(b.hi);
  if (has_lo && has_hi)
    return shortest(b.lo) + (b.lo_open ? " < " : " <= ") + n + (b.hi_open ? " < " : " <= ") +
           shortest(b.hi);
  if (has_lo) return n + (b.lo_open ? " > " : " >= ") + shortest(b.lo);
  if (has_hi) return n + (b.hi_open ? " < " : " <= ") + shortest(b.hi);
  return "a finite number";
}

namespace {

std::string expectation(const Bounds& b, std::string_view name) {
  std::string s = describe(b, name);
  if (!b.meaning.empty()) s += " (" + std::string(b.meaning) + ")";
  return s;
}

std::string describe_int(const IntBounds& b, std::string_view name) {
  const std::string n(name);
  const bool has_lo = b.lo != std::numeric_limits<std::int64_t>::min();
  const bool has_hi = b.hi != std::numeric_limits<std::int64_t>::max();
  std::string s = "an integer";
  if (has_lo && has_hi)
    s = std::to_string(b.lo) + " <= " + n + " <= " + std::to_string(b.hi);
  else if (has_lo)
    s = n + " >= " + std::to_string(b.lo);
  else if (has_hi)
    s = n + " <= " + std::to_string(b.hi);
  if (!b.meaning.empty()) s += " (" + std::string(b.meaning) + ")";
  return s;
}

bool inside(const Bounds& b, double x) {
  const bool above_lo = b.lo_open ? x > b.lo : x >= b.lo;
  const bool below_hi = b.hi_open ? x < b.hi : x <= b.hi;
  return above_lo && below_hi;
}

} // namespace

// ---------------------------------------------------------------------------------- Context

Context::Context(std::string file, std::string_view text)
    : file_(std::move(file)), lines_(split_lines(text)) {}

void Context::add_override(Override o) {
  override_lines_.push_back({"x = " + o.value});
  overrides_.push_back(std::move(o));
}

std::string Context::where(const toml::source_region& region, std::string_view key) const {
  if (region.begin && region.path) {
    if (*region.path != file_) return *region.path; // a value parsed from an override
    return file_ + ":" + std::to_string(region.begin.line) + ":" +
           std::to_string(region.begin.column);
  }
  for (const Override& o : overrides_)
    if (related(o.key, key)) return o.text;
  return file_;
}

const std::vector<std::string>* Context::lines_of(const toml::source_region& region) const {
  if (!region.path) return nullptr;
  if (*region.path == file_) return &lines_;
  for (std::size_t i = 0; i < overrides_.size(); ++i)
    if (overrides_[i].text == *region.path) return &override_lines_[i];
  return nullptr;
}

std::string Context::value_text(const toml::node& node) const {
  const toml::source_region& r = node.source();
  const std::vector<std::string>* lines = lines_of(r);
  if (lines && r.begin && r.end && r.begin.line == r.end.line && r.begin.line <= lines->size()) {
    const std::string& line = (*lines)[r.begin.line - 1];
    const std::size_t b = byte_offset(line, r.begin.column);
    const std::size_t e = byte_offset(line, r.end.column);
    if (b < e) return line.substr(b, e - b);
  }
  if (const auto* str = node.as_string()) return "\"" + str->get() + "\"";
  std::ostringstream os;
  os << toml::node_view<const toml::node>(&node);
  std::string s = os.str();
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// ------------------------------------------------------------------------------------ Table

Table::Table(const Context& ctx, const toml::table& table, std::string path)
    : ctx_(&ctx), table_(&table), path_(std::move(path)) {}

void Table::expect_keys(Keys keys, std::string_view owner) {
  keys_ = keys;
  for (auto&& [k, node] : *table_) {
    const std::string_view name = k.str();
    if (std::find(keys.begin(), keys.end(), name) != keys.end()) continue;
    std::string msg =
        ctx_->where(k.source(), key_path(name)) + ": unknown key '" + key_path(name) + "'";
    if (!owner.empty()) msg += " for " + std::string(owner);
    // At the top, a key of some section most likely belongs to it ("seed" is run.seed).
    const std::string home = path_.empty() ? home_section(name) : std::string();
    std::string hint = home.empty()
                           ? did_you_mean(name, keys, path_.empty() ? "" : path_ + ".")
                           : " (did you mean '" + home + "'? keys go below their [section] header)";
    if (hint.empty()) hint = " (expected one of: " + join(keys) + ")";
    fail(msg + hint);
  }
}

std::string Table::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::node* Table::find(std::string_view key) const {
  return table_->get(key);
}

std::string Table::where() const {
  return ctx_->where(table_->source(), path_);
}

std::string Table::where(std::string_view key) const {
  const toml::node* node = find(key);
  return node ? ctx_->where(node->source(), key_path(key)) : where();
}

std::string Table::quoted(std::string_view key) const {
  const toml::node* node = find(key);
  std::string s = where(key) + ": " + key_path(key);
  if (node) s += " = " + ctx_->value_text(*node);
  return s;
}

void Table::fail_value(std::string_view key, std::string_view expected) const {
  fail(quoted(key) + ": " + std::string(expected));
}

void Table::fail_type(std::string_view key, std::string_view expected) const {
  fail(quoted(key) + ": " + std::string(expected) + ", got " + std::string(type_name(*find(key))));
}

void Table::fail_missing(std::string_view key, std::string_view meaning) const {
  fail(where() + ": missing required key '" + key_path(key) + "': expected " +
       std::string(meaning));
}

void Table::check_declared(std::string_view key) const {
  if (!keys_.empty() && std::find(keys_.begin(), keys_.end(), key) == keys_.end())
    throw std::logic_error("deck reader reads '" + key_path(key) + "', which the schema lacks");
}

const toml::node& Table::require(std::string_view key, std::string_view meaning) const {
  check_declared(key);
  const toml::node* node = find(key);
  if (!node) fail_missing(key, meaning);
  return *node;
}

double Table::real(std::string_view key, const Bounds& b, std::optional<double> fallback) const {
  check_declared(key);
  if (!has(key) && fallback) return *fallback;
  const toml::node& node = require(key, expectation(b, key));
  if (!node.is_number()) fail_type(key, "expected a number, " + expectation(b, key));
  const double x = node.is_integer() ? static_cast<double>(node.as_integer()->get())
                                     : node.as_floating_point()->get();
  const bool infinite_ok = b.allow_infinite && x == kInf;
  if (!std::isfinite(x) && !infinite_ok)
    fail_value(key, "expected a finite number, " + expectation(b, key));
  if (!inside(b, x)) fail_value(key, "expected " + expectation(b, key));
  return x;
}

std::int64_t Table::integer(std::string_view key, const IntBounds& b,
                            std::optional<std::int64_t> fallback) const {
  check_declared(key);
  if (!has(key) && fallback) return *fallback;
  const toml::node& node = require(key, describe_int(b, key));
  std::int64_t v = 0;
  if (node.is_integer()) {
    v = node.as_integer()->get();
  } else if (node.is_floating_point()) {
    // 1e5 is accepted for a count; 2.5 is not.
    const double x = node.as_floating_point()->get();
    if (!(std::abs(x) < 9e18) || x != std::floor(x))
      fail_type(key, "expected a whole number, " + describe_int(b, key));
    v = static_cast<std::int64_t>(x);
  } else {
    fail_type(key, "expected an integer, " + describe_int(b, key));
  }
  if (v < b.lo || v > b.hi) fail_value(key, "expected " + describe_int(b, key));
  return v;
}

bool Table::boolean(std::string_view key, std::optional<bool> fallback) const {
  check_declared(key);
  if (!has(key) && fallback) return *fallback;
  const toml::node& node = require(key, "true or false");
  if (!node.is_boolean()) fail_type(key, "expected true or false");
  return node.as_boolean()->get();
}

std::string Table::text(std::string_view key, std::string_view meaning,
                        std::optional<std::string> fallback) const {
  check_declared(key);
  if (!has(key) && fallback) return *fallback;
  const toml::node& node = require(key, meaning);
  if (!node.is_string()) fail_type(key, "expected a string (" + std::string(meaning) + ")");
  return node.as_string()->get();
}

Vec3 Table::vec3(std::string_view key, std::string_view meaning,
                 std::optional<Vec3> fallback) const {
  check_declared(key);
  if (!has(key) && fallback) return *fallback;
  const std::string expected =
      "expected an array of 3 numbers [x, y, z] (" + std::string(meaning) + ")";
  const toml::node& node = require(key, "an array [x, y, z] (" + std::string(meaning) + ")");
  const toml::array* arr = node.as_array();
  if (!arr) fail_type(key, expected);
  if (arr->size() != 3)
    fail_value(key, expected + ", got " + std::to_string(arr->size()) + " element" +
                        (arr->size() == 1 ? "" : "s"));
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i) {
    const toml::node& e = *arr->get(i);
    if (!e.is_number())
      fail_value(key, expected + ", got " + std::string(type_name(e)) + " as element " +
                          std::to_string(i));
    v[static_cast<Eigen::Index>(i)] =
        e.is_integer() ? static_cast<double>(e.as_integer()->get()) : e.as_floating_point()->get();
    if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) fail_value(key, expected + ", all finite");
  }
  return v;
}

std::optional<Table> Table::subtable(std::string_view key) const {
  check_declared(key);
  const toml::node* node = find(key);
  if (!node) return std::nullopt;
  if (!node->is_table())
    fail_type(key, "expected a table [" + key_path(key) + "] (a section with keys)");
  return Table(*ctx_, *node->as_table(), key_path(key));
}

std::vector<Table> Table::tables(std::string_view key) const {
  check_declared(key);
  const toml::node* node = find(key);
  if (!node) return {};
  const toml::array* arr = node->as_array();
  if (!arr || (!arr->empty() && !arr->is_array_of_tables()))
    fail_type(key, "expected an array of tables, written [[" + key_path(key) + "]]");
  std::vector<Table> out;
  for (std::size_t i = 0; i < arr->size(); ++i)
    out.emplace_back(*ctx_, *arr->get(i)->as_table(),
                     key_path(key) + "[" + std::to_string(i) + "]");
  return out;
}

Table section(const Table& parent, std::string_view name, Keys keys) {
  static const toml::table kEmpty;
  const std::optional<Table> t = parent.subtable(name);
  Table out = t ? *t : Table(parent.context(), kEmpty, parent.key_path(name));
  out.expect_keys(keys);
  return out;
}

void require_section(const Table& root, std::string_view name, std::string_view what) {
  if (!root.has(name))
    fail(root.context().file() + ": missing required section " + std::string(what));
}

std::string quoted_names(const std::vector<std::string_view>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += i + 1 == names.size() ? " or " : ", ";
    s += '"';
    s += names[i];
    s += '"';
  }
  return s;
}

} // namespace segdem::deck
