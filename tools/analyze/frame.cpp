#include "frame.hpp"

#include "merge.hpp"
#include "segdem/io/h5_file.hpp"
#include "segdem/io/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <regex>
#include <sstream>

namespace segdem::analyze {

namespace fs = std::filesystem;

namespace {

template <class T>
std::vector<T> permuted(const std::vector<T>& v, const std::vector<std::size_t>& order) {
  std::vector<T> out;
  out.reserve(order.size());
  for (std::size_t i : order) out.push_back(v[i]);
  return out;
}

void sort_by_id(Frame& f) {
  std::vector<std::size_t> order(f.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return f.id[a] < f.id[b]; });
  f.id = permuted(f.id, order);
  f.species = permuted(f.species, order);
  f.radius = permuted(f.radius, order);
  f.x = permuted(f.x, order);
  f.v = permuted(f.v, order);
  f.coordination = permuted(f.coordination, order);
  for (std::size_t i = 1; i < f.size(); ++i)
    if (f.id[i] == f.id[i - 1])
      throw InputError("'" + f.source + "': particle id " + std::to_string(f.id[i]) +
                       " appears twice");
}

// Values a run can only write when something went wrong: the analysis would turn them into NaN.
void check_finite(const Frame& f) {
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.x[i].allFinite() || !f.v[i].allFinite() || !std::isfinite(f.radius[i]) ||
        f.radius[i] <= 0)
      throw InputError("'" + f.source + "': particle id " + std::to_string(f.id[i]) +
                       " has a non-finite position, velocity or radius");
    if (f.species[i] < 0 || static_cast<std::size_t>(f.species[i]) >= f.species_names.size())
      throw InputError("'" + f.source + "': particle id " + std::to_string(f.id[i]) +
                       " has species " + std::to_string(f.species[i]) + ", but the file names " +
                       std::to_string(f.species_names.size()) + " species");
  }
}

bool has_snapshots(const std::string& dir) {
  static const std::regex snap(R"(snap_[0-9]{6,}\.h5)");
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (std::regex_match(e.path().filename().string(), snap)) return true;
  return false;
}

std::string stem(const std::string& path) {
  return fs::path(path).stem().string();
}

} // namespace

Frame read_state_frame(const std::string& path, const std::string& label) {
  SnapshotData s;
  try {
    s = read_snapshot(path);
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
  Frame f;
  f.source = path;
  f.label = label;
  f.step = s.meta.step;
  f.time = s.meta.time;
  f.species_names = s.meta.species_names;
  f.deck_text = s.meta.deck_text;
  f.id = std::move(s.id);
  f.species = std::move(s.species);
  f.radius = std::move(s.radius);
  f.x = std::move(s.position);
  f.v = std::move(s.velocity);
  f.coordination = std::move(s.coordination);
  sort_by_id(f);
  check_finite(f);
  return f;
}

FrameSource find_frames(const std::string& path) {
  FrameSource src;
  src.path = path;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    std::string format;
    try {
      h5::Object file = h5::open_read(path);
      if (h5::has_attr(file, "format")) format = h5::read_attr_string(file, "format");
      if (format == merge::kRunFormat) {
        src.merged = true;
        src.merged_frames = h5::read_attr_int(file, "n_frames");
      }
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    if (format == kSnapshotFormat) { // one state: analysed as the run's only (and final) frame
      src.files = {path};
      src.labels = {stem(path)};
      src.final_state = path;
      return src;
    }
    if (!src.merged)
      throw InputError("'" + path + "' is neither a run folder, a segdem state nor a merged run " +
                       "(its format attribute is " +
                       (format.empty() ? std::string("missing") : "'" + format + "'") + ")");
    if (src.merged_frames <= 0) throw InputError("'" + path + "': the merged run has no frames");
    for (std::int64_t t = 0; t < src.merged_frames; ++t)
      src.labels.push_back("frame_" + std::to_string(t));
    return src;
  }
  if (!fs::is_directory(path, ec)) throw InputError("'" + path + "': no such run folder or file");
  const fs::path final_path = fs::path(path) / "final.h5";
  if (fs::is_regular_file(final_path, ec)) src.final_state = final_path.string();
  std::string run_deck_sha; // of the last snapshot: final.h5 must belong to the same run
  if (has_snapshots(path)) {
    std::ostringstream warn;
    merge::MergeOptions opt;
    opt.run_dir = path;
    try {
      const merge::RunIndex index = merge::scan_run(opt, warn);
      for (const merge::SnapshotEntry& e : index.snapshots) {
        src.files.push_back(e.path);
        src.labels.push_back(stem(e.path));
      }
      run_deck_sha = index.deck_sha256s.empty() ? index.deck_sha256 : index.deck_sha256s.back();
    } catch (const merge::MergeError& e) {
      throw InputError(e.what());
    }
    std::istringstream lines(warn.str());
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) src.warnings.push_back(line);
  }
  // The final state is the last frame too when it comes after every snapshot. It must be of the
  // same run (deck) and not older than the last snapshot.
  if (!src.final_state.empty()) {
    std::int64_t final_step = 0, last_step = -1;
    std::string final_sha;
    try {
      const SnapshotData f = read_snapshot(src.final_state, SnapshotFields::Header);
      final_step = f.meta.step;
      final_sha = f.meta.deck_sha256;
      if (!src.files.empty())
        last_step = read_snapshot(src.files.back(), SnapshotFields::Header).meta.step;
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    if (!run_deck_sha.empty() && final_sha != run_deck_sha)
      throw InputError("'" + src.final_state + "' is not the final state of the run in '" + path +
                       "': its deck (sha256 " + final_sha.substr(0, 12) +
                       "...) differs from the snapshots' (" + run_deck_sha.substr(0, 12) +
                       "...); move it away or analyse the snapshots in a folder of their own");
    if (final_step < last_step)
      throw InputError("'" + src.final_state + "' (step " + std::to_string(final_step) +
                       ") is older than the last snapshot (step " + std::to_string(last_step) +
                       "): a stale final state of an earlier run; move it away");
    if (final_step > last_step) {
      src.files.push_back(src.final_state);
      src.labels.push_back("final");
    }
  }
  if (src.final_state.empty() && !src.files.empty())
    src.warnings.push_back("'" + path +
                           "' has no final.h5 (the run is still going, was stopped, "
                           "or writes no final state): its last snapshot is taken as the final "
                           "state");
  if (src.files.empty())
    throw InputError("'" + path + "': no snapshots (snap_NNNNNN.h5) and no final.h5: nothing to " +
                     "analyse (did the run write any output? see [output] in the deck)");
  return src;
}

namespace {

Frame read_merged_frame(const FrameSource& src, std::size_t k) {
  Frame f;
  f.source = src.path + " frame " + std::to_string(k);
  f.label = src.labels[k];
  try {
    h5::Object file = h5::open_read(src.path);
    const std::vector<ParticleId> ids =
        h5::read_all<std::int64_t>(h5::open_dataset(file, "particles/all/id"));
    const hsize_t n = ids.size();
    h5::Object species = h5::open_dataset(file, "particles/all/species");
    const std::vector<std::int32_t> sp = h5::read_all<std::int32_t>(species, {n});
    if (h5::has_attr(species, "names")) f.species_names = h5::read_attr_strings(species, "names");
    const std::vector<double> r =
        h5::read_all<double>(h5::open_dataset(file, "particles/all/radius"), {n});
    const std::vector<std::int64_t> steps =
        h5::read_all<std::int64_t>(h5::open_dataset(file, "particles/all/position/step"));
    const std::vector<double> times =
        h5::read_all<double>(h5::open_dataset(file, "particles/all/position/time"));
    if (k >= steps.size() || k >= times.size())
      throw InputError("'" + src.path + "': frame " + std::to_string(k) + " is missing");
    f.step = steps[k];
    f.time = times[k];
    f.deck_text = h5::read_string_dataset(h5::open_dataset(file, "parameters/deck"));
    auto frame_rows = [&](const char* name, int width, auto* out_type) {
      using T = std::remove_pointer_t<decltype(out_type)>;
      h5::Object ds = h5::open_dataset(file, std::string("particles/all/") + name + "/value");
      const std::vector<hsize_t> d = h5::dims(ds);
      const std::vector<hsize_t> want =
          width == 1 ? std::vector<hsize_t>{static_cast<hsize_t>(src.merged_frames), n}
                     : std::vector<hsize_t>{static_cast<hsize_t>(src.merged_frames), n, 3};
      if (d != want)
        throw InputError("'" + src.path + "': " + name + "/value has shape " + h5::dims_string(d) +
                         ", expected " + h5::dims_string(want));
      std::vector<T> buf(static_cast<std::size_t>(n) * width);
      h5::read_rows(ds, h5::native_type<T>(), k, 1, buf.data());
      return buf;
    };
    const std::vector<double> pos = frame_rows("position", 3, static_cast<double*>(nullptr));
    const std::vector<double> vel = frame_rows("velocity", 3, static_cast<double*>(nullptr));
    const std::vector<std::int32_t> cn =
        frame_rows("coordination", 1, static_cast<std::int32_t*>(nullptr));
    for (std::size_t j = 0; j < n; ++j) {
      if (std::isnan(pos[3 * j])) continue; // not in the domain at this frame (padding)
      f.id.push_back(ids[j]);
      f.species.push_back(sp[j]);
      f.radius.push_back(r[j]);
      f.x.emplace_back(pos[3 * j], pos[3 * j + 1], pos[3 * j + 2]);
      f.v.emplace_back(vel[3 * j], vel[3 * j + 1], vel[3 * j + 2]);
      f.coordination.push_back(cn[j]);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
  sort_by_id(f);
  check_finite(f);
  return f;
}

} // namespace

Frame read_frame(const FrameSource& src, std::size_t k) {
  if (src.merged) return read_merged_frame(src, k);
  return read_state_frame(src.files.at(k), src.labels.at(k));
}

} // namespace segdem::analyze
