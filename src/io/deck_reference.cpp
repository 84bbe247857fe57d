// `segdem keys`: every deck key from its declaration (deck_keys.cpp), as plain text or as the
// Markdown tables of docs/deck-reference.md (tools/deck-reference writes them into the
// document and checks that the committed ones are current).
#include "deck_schema.hpp"
#include "segdem/io/deck.hpp"

#include <algorithm>

namespace segdem {

namespace {

// The tables of the reference: one per section, and for the walls one for the keys of every
// wall plus one per wall type ("wall:cone").
struct TableId {
  std::string id;
  const deck::SectionInfo* section;
  std::string_view variant; // "" the keys every table has (walls) or all keys
};

std::vector<TableId> table_ids() {
  std::vector<TableId> out;
  for (const deck::SectionInfo& s : deck::sections()) {
    if (s.path.empty()) continue;
    out.push_back({std::string(s.path), &s, {}});
    if (s.path != "wall") continue;
    for (const auto& type : deck::kWallTypes)
      out.push_back({"wall:" + std::string(type.name), &s, type.name});
  }
  return out;
}

bool in_table(const TableId& t, const deck::KeyInfo& k) {
  if (t.section->path != "wall") return true;
  return t.variant.empty() ? k.only.empty() : !k.only.empty() && k.has(t.variant);
}

// "*required*" of a key that only some shapes have: "*required for circle*".
std::string default_of(const TableId& t, const deck::KeyInfo& k) {
  if (k.fallback == "*required*" && !k.only.empty() && t.variant.empty())
    return "*required for " + std::string(k.only) + "*";
  return k.fallback;
}

std::string markdown(const TableId& t) {
  std::string s = "| key | type | default | meaning |\n|---|---|---|---|\n";
  for (const deck::KeyInfo& k : t.section->keys) {
    if (!in_table(t, k)) continue;
    s += "| `" + std::string(k.name) + "` | " + k.type + " | " + default_of(t, k) + " | " + k.doc;
    if (!k.physics) s += " (may change on `--resume`)";
    s += " |\n";
  }
  return s;
}

std::string plain(const TableId& t) {
  std::string s;
  for (const deck::KeyInfo& k : t.section->keys) {
    if (!in_table(t, k)) continue;
    const std::string where = t.variant.empty() ? std::string(t.section->path) : t.id;
    s += where + "." + std::string(k.name) + "\n  type: " + k.type + "\n  default" +
         (k.derived ? " (derived)" : "") + ": " + default_of(t, k) + "\n  " + k.doc +
         (k.physics ? "" : " (not physics)") + "\n";
  }
  return s;
}

} // namespace

std::vector<std::string> deck_reference_tables() {
  std::vector<std::string> ids;
  for (const TableId& t : table_ids()) ids.push_back(t.id);
  return ids;
}

std::string deck_reference(const std::string& table, bool as_markdown) {
  std::string out;
  bool found = false;
  for (const TableId& t : table_ids()) {
    if (!table.empty() && t.id != table) continue;
    found = true;
    if (as_markdown)
      out +=
          (table.empty() ? "### " + t.id + "\n\n" : "") + markdown(t) + (table.empty() ? "\n" : "");
    else
      out += plain(t);
  }
  if (!found) {
    std::string known;
    for (const std::string& id : deck_reference_tables()) known += (known.empty() ? "" : ", ") + id;
    throw DeckError("unknown deck table '" + table + "': expected one of " + known);
  }
  return out;
}

} // namespace segdem
