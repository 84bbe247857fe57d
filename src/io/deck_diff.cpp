#include "segdem/io/deck_diff.hpp"

#include "deck_schema.hpp"
#include "segdem/io/sha256.hpp"

#include <charconv>
#include <map>
#include <sstream>
#include <toml++/toml.h>

namespace segdem {

namespace {

// Numbers in their shortest round-trip form (0.6, not 0.59999999999999998).
std::string text_of(const toml::node& node) {
  if (const auto* d = node.as_floating_point()) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, d->get());
    return std::string(buf, r.ptr);
  }
  if (const toml::array* a = node.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + text_of(*a->get(i));
    return s + "]";
  }
  std::ostringstream s;
  node.visit([&](const auto& v) {
    if constexpr (toml::is_value<decltype(v)>) s << v;
  });
  return s.str();
}

void flatten(const toml::node& node, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  if (const toml::table* t = node.as_table()) {
    for (const auto& [k, v] : *t)
      flatten(v, prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str()), out);
    return;
  }
  if (const toml::array* a = node.as_array()) {
    if (!a->empty() && a->front().is_table()) { // arrays of tables: species[0], wall[1] ...
      for (std::size_t i = 0; i < a->size(); ++i)
        flatten(*a->get(i), prefix + "[" + std::to_string(i) + "]", out);
      return;
    }
  }
  out[prefix] = text_of(node);
}

bool is_allowed(const std::string& key, const std::vector<std::string>& allowed) {
  for (const std::string& a : allowed) {
    if (key == a) return true;
    if (key.size() > a.size() && key.compare(0, a.size(), a) == 0 &&
        (key[a.size()] == '.' || key[a.size()] == '['))
      return true;
  }
  return false;
}

} // namespace

// Declared with each key (deck_keys.cpp): init.from is where the initial state was found, its
// content is pinned by init.sha256; balance.* moves ownership only, and results do not depend
// on it (bitwise, tested).
const std::vector<std::string>& non_physics_keys() {
  return deck::non_physics_keys();
}

std::string physics_fingerprint(const std::string& resolved_toml) {
  std::map<std::string, std::string> keys;
  flatten(toml::parse(resolved_toml), "", keys);
  std::string canonical;
  for (const auto& [k, v] : keys)
    if (!is_allowed(k, non_physics_keys())) canonical += k + "=" + v + "\n";
  return sha256_hex(canonical);
}

std::vector<std::string> deck_differences(const std::string& checkpoint_toml,
                                          const std::string& deck_toml,
                                          const std::vector<std::string>& allowed) {
  std::map<std::string, std::string> a, b;
  flatten(toml::parse(checkpoint_toml), "", a);
  flatten(toml::parse(deck_toml), "", b);
  std::vector<std::string> out;
  for (const auto& [k, v] : a) {
    if (is_allowed(k, allowed)) continue;
    auto it = b.find(k);
    if (it == b.end())
      out.push_back(k + ": " + v + " in the checkpoint, absent from the deck");
    else if (it->second != v)
      out.push_back(k + ": " + v + " in the checkpoint, " + it->second + " in the deck");
  }
  for (const auto& [k, v] : b)
    if (!is_allowed(k, allowed) && a.find(k) == a.end())
      out.push_back(k + ": absent from the checkpoint, " + v + " in the deck");
  return out;
}

} // namespace segdem
