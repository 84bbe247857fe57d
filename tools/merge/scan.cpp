// First pass of segdem-merge: discovery, validation, integrity checks and the id union.
#include "merge.hpp"
#include "segdem/io/snapshot.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <ostream>
#include <regex>
#include <set>
#include <toml++/toml.h>
#include <unordered_map>

namespace segdem::merge {

namespace fs = std::filesystem;

namespace {

// Reports a bad snapshot: an error, or with --skip-bad a warning (and the caller drops it).
class BadInput {
public:
  BadInput(bool skip, std::ostream& warn, std::vector<std::string>& skipped)
      : skip_(skip), warn_(warn), skipped_(skipped) {}
  void operator()(const std::string& message) {
    if (!skip_) throw MergeError(message);
    warn_ << "warning: skipping snapshot: " << message << "\n";
    skipped_.push_back(message);
  }

private:
  bool skip_;
  std::ostream& warn_;
  std::vector<std::string>& skipped_;
};

std::vector<std::string> find_snapshots(const std::string& dir, std::ostream& warn) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw MergeError("'" + dir + "' is not a directory");
  static const std::regex snap(R"(snap_[0-9]{6,}\.h5)"), part(R"(snap_[0-9]{6,}\.h5\.part)");
  std::vector<std::string> found;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, snap))
      found.push_back(e.path().string());
    else if (std::regex_match(name, part))
      warn << "warning: ignoring incomplete snapshot '" << e.path().string()
           << "' (still being written, or the run was killed while writing it)\n";
  }
  if (ec) throw MergeError("cannot list '" + dir + "': " + ec.message());
  if (found.empty()) throw MergeError("no snapshots (snap_NNNNNN.h5) in '" + dir + "'");
  std::sort(found.begin(), found.end());
  return found;
}

// A deck change segdem recorded when a resume was allowed one (--allow-deck-change).
struct DeckChange {
  std::int64_t step = 0;
  std::string from, to; // deck_sha256 before and after
  std::vector<std::string> differences;
};

std::vector<DeckChange> read_deck_changes(const std::string& dir) {
  const fs::path path = fs::path(dir) / kDeckChangesFile;
  std::error_code ec;
  if (!fs::exists(path, ec)) return {};
  std::vector<DeckChange> out;
  try {
    const toml::table t = toml::parse_file(path.string());
    const toml::array* changes = t["change"].as_array();
    if (!changes) return {};
    for (const toml::node& n : *changes) {
      const toml::table* c = n.as_table();
      if (!c) continue;
      DeckChange d;
      d.step = (*c)["step"].value_or(std::int64_t(0));
      d.from = (*c)["from_deck_sha256"].value_or(std::string());
      d.to = (*c)["to_deck_sha256"].value_or(std::string());
      if (const toml::array* diff = (*c)["differences"].as_array())
        for (const toml::node& x : *diff) d.differences.push_back(x.value_or(std::string()));
      out.push_back(std::move(d));
    }
  } catch (const toml::parse_error& e) {
    throw MergeError("'" + path.string() +
                     "': cannot read the record of deck changes: " + std::string(e.description()));
  }
  return out;
}

const DeckChange* recorded_change(const std::vector<DeckChange>& changes, const std::string& from,
                                  const std::string& to) {
  for (const DeckChange& c : changes)
    if (c.from == from && c.to == to) return &c;
  return nullptr;
}

// Pass 1a: headers, in step order, with the run-level checks (step, time, deck hash).
std::vector<SnapshotEntry> read_headers(const std::vector<std::string>& files, RunIndex& index,
                                        BadInput& bad, const std::string& run_dir, bool skip_bad) {
  const std::vector<DeckChange> changes = read_deck_changes(run_dir);
  struct Header {
    SnapshotEntry entry;
    SnapshotData data;
  };
  std::vector<Header> headers;
  for (const std::string& path : files) {
    try {
      SnapshotData s = read_snapshot(path, SnapshotFields::Header);
      SnapshotEntry e{path, s.meta.step, s.meta.time, s.n, s.meta.observables};
      s.meta.observables.clear();
      headers.push_back({std::move(e), std::move(s)});
    } catch (const std::runtime_error& err) {
      bad(err.what());
    }
  }
  std::stable_sort(headers.begin(), headers.end(),
                   [](const Header& a, const Header& b) { return a.entry.step < b.entry.step; });
  std::vector<SnapshotEntry> kept;
  const Header* first = nullptr;
  const Header* last = nullptr; // the last kept one
  for (std::size_t i = 0; i < headers.size(); ++i) {
    Header& h = headers[i];
    const SnapshotEntry& e = h.entry;
    const std::string& sha = h.data.meta.deck_sha256;
    if (last && sha != last->data.meta.deck_sha256) {
      const std::string& before = last->data.meta.deck_sha256;
      if (const DeckChange* c = recorded_change(changes, before, sha)) {
        std::string what = "step " + std::to_string(c->step) + " (from '" +
                           fs::path(e.path).filename().string() + "' on):";
        for (const std::string& d : c->differences) what += " " + d + ";";
        if (c->differences.empty()) what += " deck_sha256 " + before + " -> " + sha;
        index.deck_changes.push_back(what);
        index.deck_sha256s.push_back(sha);
      } else {
        std::size_t later = 0; // the snapshots after this one that share its deck
        while (i + 1 + later < headers.size() &&
               headers[i + 1 + later].data.meta.deck_sha256 == sha)
          ++later;
        const std::string message =
            "'" + e.path + "': deck_sha256 " + sha + " differs from " + before + " of '" +
            last->entry.path + "', and " + std::string(fs::path(run_dir) / kDeckChangesFile) +
            " records no such change (a snapshot of another run or another deck)";
        if (skip_bad && later > 0)
          throw MergeError(message + "; " + std::to_string(later) +
                           " later snapshots share its deck: the run's deck changed at step " +
                           std::to_string(e.step) +
                           ", and --skip-bad leaves out single bad snapshots, not the rest of a "
                           "run (resume with --allow-deck-change KEY records a deliberate change)");
        bad(message);
        continue;
      }
    }
    if (!kept.empty() && e.step == kept.back().step) {
      bad("'" + e.path + "': step " + std::to_string(e.step) + " is also the step of '" +
          kept.back().path + "'");
      continue;
    }
    if (!kept.empty() && !(e.time > kept.back().time)) {
      bad("'" + e.path + "': time " + std::to_string(e.time) + " at step " +
          std::to_string(e.step) + " is not after time " + std::to_string(kept.back().time) +
          " of '" + kept.back().path + "' (time must increase with step)");
      continue;
    }
    if (!first) {
      first = &h;
      index.deck_text = h.data.meta.deck_text;
      index.deck_sha256 = h.data.meta.deck_sha256;
      index.deck_sha256s.push_back(h.data.meta.deck_sha256);
      index.species_names = h.data.meta.species_names;
      index.box_lo = h.data.meta.box_lo;
      index.box_hi = h.data.meta.box_hi;
      index.forces = h.data.has_forces;
    }
    index.forces = index.forces && h.data.has_forces;
    index.some_forces = index.some_forces || h.data.has_forces;
    h.data.meta.deck_text.clear();
    last = &h;
    kept.push_back(e);
  }
  return kept;
}

// What the union knows about one id.
struct IdInfo {
  SpeciesIndex species;
  double radius;
  std::size_t first_snapshot;
};

// Pass 1b: per-snapshot identity checks and the id union. Returns false to drop the snapshot.
bool add_identities(const SnapshotEntry& e, std::size_t k, const std::vector<SnapshotEntry>& kept,
                    std::unordered_map<ParticleId, IdInfo>& ids, BadInput& bad) {
  SnapshotData s;
  try {
    s = read_snapshot(e.path, SnapshotFields::Identity);
  } catch (const std::runtime_error& err) {
    bad(err.what());
    return false;
  }
  std::vector<std::size_t> order(s.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return s.id[a] < s.id[b]; });
  for (std::size_t j = 1; j < order.size(); ++j)
    if (s.id[order[j]] == s.id[order[j - 1]]) {
      bad("'" + e.path + "': particle id " + std::to_string(s.id[order[j]]) +
          " appears more than once");
      return false;
    }
  std::vector<std::pair<ParticleId, IdInfo>> fresh;
  for (std::size_t j = 0; j < s.size(); ++j) {
    const auto it = ids.find(s.id[j]);
    if (it == ids.end()) {
      fresh.push_back({s.id[j], IdInfo{s.species[j], s.radius[j], k}});
      continue;
    }
    const IdInfo& known = it->second;
    if (known.species != s.species[j] || known.radius != s.radius[j]) {
      bad("'" + e.path + "': particle " + std::to_string(s.id[j]) + " has species " +
          std::to_string(s.species[j]) + " and radius " + std::to_string(s.radius[j]) +
          " but species " + std::to_string(known.species) + " and radius " +
          std::to_string(known.radius) + " in '" + kept[known.first_snapshot].path + "'");
      return false;
    }
  }
  for (auto& [id, info] : fresh) ids.emplace(id, info);
  return true;
}

} // namespace

RunIndex scan_run(const MergeOptions& opt, std::ostream& warn) {
  RunIndex index;
  BadInput bad(opt.skip_bad, warn, index.skipped);
  const std::vector<std::string> files = find_snapshots(opt.run_dir, warn);
  std::vector<SnapshotEntry> headers = read_headers(files, index, bad, opt.run_dir, opt.skip_bad);

  std::unordered_map<ParticleId, IdInfo> ids;
  std::vector<SnapshotEntry> kept;
  for (SnapshotEntry& e : headers)
    if (add_identities(e, kept.size(), kept, ids, bad)) kept.push_back(std::move(e));
  if (kept.empty()) throw MergeError("no usable snapshots in '" + opt.run_dir + "'");
  index.snapshots = std::move(kept);
  if (!index.forces && index.some_forces)
    warn << "warning: force and torque are left out: not every snapshot has them\n";

  index.ids.reserve(ids.size());
  for (const auto& [id, info] : ids) index.ids.push_back(id);
  std::sort(index.ids.begin(), index.ids.end());
  index.species.reserve(ids.size());
  index.radius.reserve(ids.size());
  for (ParticleId id : index.ids) {
    index.species.push_back(ids.at(id).species);
    index.radius.push_back(ids.at(id).radius);
  }
  std::set<std::string> names;
  for (const SnapshotEntry& e : index.snapshots)
    for (const auto& [name, value] : e.observables) names.insert(name);
  index.observables.assign(names.begin(), names.end());
  return index;
}

} // namespace segdem::merge
