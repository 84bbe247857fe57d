// --set overrides: "section.key=value" or "species[1].diameter=0.003", applied to the parsed
// deck so that they go through exactly the same validation as keys written in the file.
#include "deck_internal.hpp"

#include <algorithm>
#include <cctype>

namespace segdem::deck {

namespace {

// One step of an override key: a name with an optional [index].
struct Step {
  std::string name;
  std::optional<std::size_t> index;
};

std::string trim(std::string_view s) {
  const auto blank = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return std::string(s);
}

bool is_bare_key(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) != 0 || c == '_' || c == '-';
  });
}

std::optional<Step> parse_step(std::string_view part) {
  Step step;
  const std::size_t open = part.find('[');
  step.name = std::string(part.substr(0, open));
  if (!is_bare_key(step.name)) return std::nullopt;
  if (open == std::string_view::npos) return step;
  if (part.back() != ']' || open + 2 > part.size() - 1) return std::nullopt;
  const std::string_view digits = part.substr(open + 1, part.size() - open - 2);
  if (!std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return std::nullopt;
  step.index = std::stoul(std::string(digits));
  return step;
}

std::vector<Step> parse_key(const Override& o) {
  std::vector<Step> steps;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = o.key.find('.', start);
    const std::optional<Step> step = parse_step(
        std::string_view(o.key).substr(start, dot == std::string::npos ? dot : dot - start));
    if (!step)
      fail(o.text + ": cannot read the key '" + o.key +
           "': expected section.key or section[index].key, e.g. species[0].diameter");
    steps.push_back(*step);
    if (dot == std::string::npos) return steps;
    start = dot + 1;
  }
}

// The value as TOML ("0.4", "[0, 0, 1]", "true", "\"off\""), else the text as a string.
// Parsed values carry the override text as their source, so messages point at the override.
toml::table parse_value(const Override& o) {
  const std::string doc = "x = " + o.value;
  try {
    toml::table t = toml::parse(doc, std::string_view(o.text));
    if (t.size() == 1 && t.contains("x")) return t;
    fail(o.text + ": expected a single value after '='");
  } catch (const toml::parse_error& e) {
    const char first = o.value.empty() ? ' ' : o.value.front();
    if (first == '[' || first == '{' || first == '"' || first == '\'')
      fail(o.text + ": the value is not valid TOML: " + std::string(e.description()));
  }
  toml::table t;
  t.insert("x", o.value);
  return t;
}

// The keys allowed in a table of `section` (wall and feed keys depend on the table's type).
Keys keys_for(std::string_view section, const toml::table& table) {
  if (section == "wall")
    return wall_keys(value_of(kWallTypes, table["type"].value_or(std::string_view{})));
  if (section == "feed")
    return feed_keys(value_of(kInletShapes, table["shape"].value_or(std::string_view{})));
  return section_keys(section);
}

std::string dotted(const std::string& path, std::string_view name) {
  return path.empty() ? std::string(name) : path + "." + std::string(name);
}

// Steps into the element step.index of the array of tables step.name.
toml::table& enter_array(const Override& o, toml::table& table, const Step& step,
                         const std::string& full) {
  if (!step.index)
    fail(o.text + ": [[" + step.name + "]] is a list; name one element, e.g. " + full + "[0]");
  toml::array* arr = table[step.name].as_array();
  const std::size_t count = arr && arr->is_array_of_tables() ? arr->size() : 0;
  if (*step.index >= count)
    fail(o.text + ": " + full + "[" + std::to_string(*step.index) +
         "] does not exist: the deck has " + std::to_string(count) + " [[" + step.name +
         "]] table" + (count == 1 ? "" : "s") + " (--set can change them, not add one)");
  return *arr->get(*step.index)->as_table();
}

// Steps into the sub-table step.name, creating it when the deck does not have it.
toml::table& enter_table(const Override& o, toml::table& table, const Step& step,
                         const std::string& full) {
  if (step.index) fail(o.text + ": '" + full + "' is a single table, not a list: drop the [index]");
  if (!table.contains(step.name)) table.insert(step.name, toml::table{});
  toml::table* sub = table[step.name].as_table();
  if (!sub) fail(o.text + ": the deck's '" + full + "' is not a table");
  return *sub;
}

void apply_one(const Override& o, toml::table& root) {
  const std::vector<Step> steps = parse_key(o);
  toml::table value = parse_value(o);
  toml::table* table = &root;
  std::string section; // schema name of *table: "", "contact", "contact.rolling", "wall", ...
  std::string path;    // dotted path of *table as in messages: "wall[1]"
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Step& step = steps[i];
    const std::string full = dotted(path, step.name);
    const Keys keys = keys_for(section, *table);
    if (std::find(keys.begin(), keys.end(), step.name) == keys.end()) {
      const std::string hint = did_you_mean(step.name, keys, path.empty() ? "" : path + ".");
      fail(o.text + ": unknown key '" + full + "'" +
           (hint.empty() ? " (expected one of: " + join(keys) + ")" : hint));
    }
    const bool is_section = find_section(dotted(section, step.name)) != nullptr;
    if (i + 1 == steps.size()) {
      if (is_section)
        fail(o.text + ": '" + full + "' is a section; set one of its keys, e.g. --set " + full +
             (is_array_section(step.name) ? "[0]." : ".") +
             std::string(section_keys(dotted(section, step.name)).front()) + "=...");
      if (step.index)
        fail(o.text + ": '" + full + "' is set as a whole; write all of it, e.g. --set " + full +
             "=[0, 0, 1]");
      table->insert_or_assign(step.name, std::move(*value.get("x")));
      return;
    }
    if (!is_section) fail(o.text + ": '" + full + "' is a value, not a section");
    section = dotted(section, step.name);
    table = is_array_section(step.name) ? &enter_array(o, *table, step, full)
                                        : &enter_table(o, *table, step, full);
    path = step.index ? full + "[" + std::to_string(*step.index) + "]" : full;
  }
}

} // namespace

void apply_overrides(Context& ctx, toml::table& root, const std::vector<std::string>& overrides) {
  for (const std::string& arg : overrides) {
    Override o;
    o.text = "--set " + arg;
    const std::size_t eq = arg.find('=');
    if (eq == std::string::npos || trim(arg.substr(0, eq)).empty())
      fail(o.text + ": expected key=value, e.g. --set contact.mu_pp=0.4");
    o.key = trim(arg.substr(0, eq));
    o.value = trim(arg.substr(eq + 1));
    ctx.add_override(o);
    apply_one(o, root);
  }
}

} // namespace segdem::deck
