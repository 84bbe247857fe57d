// Second pass of segdem-merge: streams the snapshots, one row of every time series at a time.
#include "merge.hpp"
#include "segdem/io/h5_file.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/io/xdmf.hpp"
#include "segdem/version.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>

namespace segdem::merge {

namespace fs = std::filesystem;

namespace {

// The time series /particles/all/<name>/{step, time, value[T][N](x3)}: every snapshot column
// that is not constant per particle (id, species and radius are per-id tables), in file order.
std::vector<SnapshotColumn> series_columns(bool forces) {
  std::vector<SnapshotColumn> out;
  for (const SnapshotColumn& c : snapshot_columns())
    if (!c.per_particle && (forces || !c.forces_only)) out.push_back(c);
  return out;
}

// The padding of an absent particle: NaN, or kFillInt for integers, as one element's bytes.
std::vector<char> fill_bytes(ElementType t) {
  std::vector<char> b(element_bytes(t));
  if (t == ElementType::Float64) {
    const double f = kFillFloat;
    std::memcpy(b.data(), &f, sizeof f);
  } else if (t == ElementType::Int32) {
    const std::int32_t f = kFillInt;
    std::memcpy(b.data(), &f, sizeof f);
  } else {
    const std::int64_t f = kFillInt;
    std::memcpy(b.data(), &f, sizeof f);
  }
  return b;
}

// value[T][N](x3), chunked about 1 MiB along the particle axis, with the padding as fill value.
h5::Object create_value(const h5::Object& group, const SnapshotColumn& s, hsize_t frames,
                        hsize_t n) {
  const std::size_t elem = element_bytes(s.type);
  const hsize_t per_chunk =
      std::max<hsize_t>(1, (hsize_t(1) << 20) / (elem * hsize_t(s.components)));
  std::vector<hsize_t> dims{frames, n}, chunk{1, std::max<hsize_t>(1, std::min(n, per_chunk))};
  if (s.components == 3) {
    dims.push_back(3);
    chunk.push_back(3);
  }
  const std::string where = group.where();
  h5::Handle dcpl = h5::checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, where, "dcpl");
  h5::check(H5Pset_chunk(dcpl.get(), int(chunk.size()), chunk.data()), where, "cannot chunk");
  const std::vector<char> fill = fill_bytes(s.type);
  h5::check(H5Pset_fill_value(dcpl.get(), h5::native_type(s.type), fill.data()), where,
            "cannot set the fill value");
  h5::Object value = h5::create_dataset(group, "value", h5::file_type(s.type), dims, dcpl.get());
  if (s.unit) h5::write_attr(value, "unit", std::string(s.unit));
  return value;
}

template <class T>
h5::Object write_table(const h5::Object& parent, const std::string& name, hid_t file_type,
                       const std::vector<T>& data) {
  h5::Object ds = h5::create_dataset(parent, name, file_type, {hsize_t(data.size())});
  h5::write_rows(ds, h5::native_type<T>(), 0, data.size(), data.data());
  return ds;
}

void write_metadata(const h5::Object& file, const RunIndex& index) {
  h5::write_attr(file, "format", std::string(kRunFormat));
  h5::write_attr(file, "format_version", kRunFormatVersion);
  h5::write_attr(file, "segdem_version", std::string(kVersion));
  h5::write_attr(file, "git_sha", std::string(kGitSha));
  h5::write_attr(file, "deck_sha256", index.deck_sha256);
  h5::write_attr(file, "n_frames", std::int64_t(index.snapshots.size()));
  h5::write_attr(file, "n_particles", std::int64_t(index.ids.size()));
  h5::write_attr(file, "units", std::string("SI"));
  h5::write_attr(file, "fill_float", kFillFloat);
  h5::write_attr(file, "fill_int", std::int64_t(kFillInt));
  h5::Object h5md = h5::create_group(file, "h5md");
  h5::write_attr(h5md, "version", std::vector<std::int32_t>{1, 1});
  const char* user = std::getenv("USER");
  h5::write_attr(h5::create_group(h5md, "author"), "name",
                 std::string(user && *user ? user : "unknown"));
  // The unit attributes are those of the H5MD units module, which H5MD asks to be declared.
  h5::write_attr(h5::create_group(h5md, "modules/units"), "version",
                 std::vector<std::int32_t>{1, 0});
  h5::Object creator = h5::create_group(h5md, "creator");
  h5::write_attr(creator, "name", std::string("segdem-merge"));
  h5::write_attr(creator, "version", std::string(kVersion));

  h5::Object box = h5::create_group(file, "particles/all/box");
  h5::write_attr(box, "dimension", std::int64_t(3));
  h5::write_attr(box, "boundary", std::vector<std::string>{"none", "none", "none"});
  const Vec3 lo = index.box_lo, hi = index.box_hi, e = hi - lo;
  // H5MD 1.1: a box that does not change has its edges as a dataset of D values.
  h5::write_attr(
      write_table(box, "edges", H5T_IEEE_F64LE, std::vector<double>{e.x(), e.y(), e.z()}), "unit",
      std::string("m"));
  h5::write_attr(box, "lo", std::vector<double>{lo.x(), lo.y(), lo.z()});
  h5::write_attr(box, "hi", std::vector<double>{hi.x(), hi.y(), hi.z()});

  h5::Handle type = h5::string_type(index.deck_text.size());
  h5::Object deck = h5::create_dataset(file, "parameters/deck", type.get(), {});
  std::string text = index.deck_text + '\0';
  h5::write_rows(deck, type.get(), 0, 1, text.data());
  std::vector<std::string> sources;
  for (const SnapshotEntry& s : index.snapshots) sources.push_back(fs::path(s.path).filename());
  h5::write_attr(deck, "source_snapshots", sources);
  // A run resumed with --allow-deck-change: the deliberate changes, and every deck hash.
  if (!index.deck_changes.empty()) {
    h5::write_attr(deck, "deck_changes", index.deck_changes);
    h5::write_attr(deck, "deck_sha256_all", index.deck_sha256s);
  }
}

// Scatters one snapshot column (native bytes) into a full row (padding where a particle is
// absent) and writes it as row t.
void write_row(const h5::Object& value, std::size_t t, std::size_t n_max, const SnapshotColumn& c,
               const std::vector<std::size_t>& slot, const std::vector<char>& column,
               std::vector<char>& row) {
  const std::size_t elem = element_bytes(c.type), width = elem * std::size_t(c.components);
  const std::vector<char> fill = fill_bytes(c.type);
  row.resize(n_max * width);
  for (std::size_t k = 0; k < row.size(); k += elem) std::memcpy(&row[k], fill.data(), elem);
  for (std::size_t j = 0; j < slot.size(); ++j)
    std::memcpy(&row[slot[j] * width], &column[j * width], width);
  h5::write_rows(value, h5::native_type(c.type), t, 1, row.data());
}

// A NaN in the merged file means "absent", so a NaN (or an infinity) in a snapshot would be
// merged into a lie: refuse it, and a position outside the domain box, naming the file, the
// dataset and the first bad row.
void check_values(const std::string& path, const SnapshotColumn& c, const std::vector<char>& column,
                  const std::vector<std::int64_t>& ids, const Vec3& lo, const Vec3& hi) {
  if (c.type != ElementType::Float64) return;
  const std::size_t width = std::size_t(c.components);
  for (std::size_t j = 0; j < ids.size(); ++j)
    for (std::size_t k = 0; k < width; ++k) {
      double x;
      std::memcpy(&x, &column[(j * width + k) * sizeof(double)], sizeof x);
      // A position outside the domain box: the run stops before it writes one.
      if (std::isfinite(x) && c.name == "position" &&
          (x < lo[Eigen::Index(k)] || x > hi[Eigen::Index(k)]))
        throw MergeError("'" + path + "' /particles/all/position row " + std::to_string(j) +
                         " (id " + std::to_string(ids[j]) + "): " + "xyz"[k] + " = " +
                         std::to_string(x) +
                         " is outside the domain box: a snapshot segdem "
                         "wrote holds none, so the file is damaged: remove or restore it and "
                         "merge again");
      if (std::isfinite(x)) continue;
      throw MergeError(
          "'" + path + "' /particles/all/" + c.name + " row " + std::to_string(j) + " (id " +
          std::to_string(ids[j]) + "): not finite (" + std::to_string(x) +
          "): a snapshot segdem wrote holds finite values only, so the file is "
          "damaged: remove or restore it and merge again (--skip-bad does not apply: values "
          "are read while writing, after the scan it works on)");
    }
}

void stream_frames(const RunIndex& index, std::map<std::string, h5::Object>& values,
                   std::vector<h5::Object>& observables) {
  std::vector<char> row;
  const std::size_t n_max = index.ids.size();
  const std::vector<SnapshotColumn> series = series_columns(index.forces);
  for (std::size_t t = 0; t < index.snapshots.size(); ++t) {
    const SnapshotEntry& e = index.snapshots[t];
    SnapshotData s;
    std::vector<std::vector<char>> columns;
    try {
      s = read_snapshot(e.path, SnapshotFields::Identity); // checks every dataset's shape
      columns = read_snapshot_columns(e.path, series);
    } catch (const std::runtime_error& err) {
      throw MergeError(err.what());
    }
    if (std::int64_t(s.size()) != e.n || s.meta.step != e.step)
      throw MergeError("'" + e.path + "' changed while merging");
    std::vector<std::size_t> slot(s.size());
    for (std::size_t j = 0; j < s.size(); ++j)
      slot[j] = std::size_t(std::lower_bound(index.ids.begin(), index.ids.end(), s.id[j]) -
                            index.ids.begin());
    for (std::size_t k = 0; k < series.size(); ++k) {
      check_values(e.path, series[k], columns[k], s.id, index.box_lo, index.box_hi);
      write_row(values[series[k].name], t, n_max, series[k], slot, columns[k], row);
    }
    for (std::size_t k = 0; k < index.observables.size(); ++k) {
      double v = kFillFloat;
      for (const auto& [name, x] : e.observables)
        if (name == index.observables[k]) v = x;
      h5::write_rows(observables[k], H5T_NATIVE_DOUBLE, t, 1, &v);
    }
  }
}

// The files of a run directory that a merge reads or that belong to the run: never a target,
// not even with --overwrite.
bool is_run_file(const std::string& name) {
  const auto starts = [&](const char* prefix) { return name.rfind(prefix, 0) == 0; };
  return starts("snap_") || starts("checkpoint_") || starts("final") || starts("nonfinite_") ||
         name == "particles.xdmf" || name == "deck.resolved.toml" || name == kDeckChangesFile;
}

void refuse_input_as_output(const std::string& run_dir, const std::string& target) {
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(run_dir, ec);
  const fs::path out = fs::weakly_canonical(target, ec);
  bool hit = !ec && out.parent_path() == dir && is_run_file(out.filename().string());
  // The same file under another name (a link, ./, ..): compare the files themselves.
  for (const fs::directory_entry& e : fs::directory_iterator(run_dir, ec)) {
    if (hit) break;
    std::error_code eq;
    hit = is_run_file(e.path().filename().string()) && fs::exists(target, eq) &&
          fs::equivalent(e.path(), target, eq);
  }
  if (hit)
    throw MergeError("'" + target + "' is a file of the run in '" + run_dir +
                     "' (snapshots, checkpoints, final state, index, deck): the merge never "
                     "writes over its input, not even with --overwrite; choose another -o");
}

} // namespace

void write_run(const RunIndex& index, const std::string& out) {
  h5::Object file = h5::create_serial(out);
  write_metadata(file, index);
  h5::Object all = h5::open_group(file, "particles/all");
  write_table(all, "id", H5T_STD_I64LE, index.ids);
  h5::Object species = write_table(all, "species", H5T_STD_I32LE, index.species);
  if (!index.species_names.empty()) h5::write_attr(species, "names", index.species_names);
  h5::write_attr(write_table(all, "radius", H5T_IEEE_F64LE, index.radius), "unit",
                 std::string("m"));

  // step and time are written once and hard-linked into every other series (H5MD allows it).
  std::vector<std::int64_t> steps;
  std::vector<double> times;
  for (const SnapshotEntry& e : index.snapshots) {
    steps.push_back(e.step);
    times.push_back(e.time);
  }
  const hsize_t frames = steps.size(), n_max = index.ids.size();
  h5::Object step, time;
  std::map<std::string, h5::Object> values;
  for (const SnapshotColumn& s : series_columns(index.forces)) {
    const std::string& name = s.name;
    h5::Object g = h5::create_group(all, name);
    if (!step.valid()) {
      step = write_table(g, "step", H5T_STD_I64LE, steps);
      time = write_table(g, "time", H5T_IEEE_F64LE, times);
      h5::write_attr(time, "unit", std::string("s"));
    } else {
      h5::hard_link(step, g, "step");
      h5::hard_link(time, g, "time");
    }
    values[name] = create_value(g, s, frames, n_max);
  }
  std::vector<h5::Object> observables;
  for (const std::string& name : index.observables) {
    h5::Object g = h5::create_group(file, "observables/" + name);
    h5::hard_link(step, g, "step");
    h5::hard_link(time, g, "time");
    h5::Handle dcpl = h5::checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, g.where(), "dcpl");
    const double fill = kFillFloat;
    h5::check(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_DOUBLE, &fill), g.where(), "fill value");
    observables.push_back(h5::create_dataset(g, "value", H5T_IEEE_F64LE, {frames}, dcpl.get()));
  }
  stream_frames(index, values, observables);
  values.clear();
  observables.clear();
  h5::close_file(file);
}

MergeReport merge_run(const MergeOptions& opt, std::ostream& warn) {
  MergeReport report;
  report.output = opt.output.empty() ? (fs::path(opt.run_dir) / "run.h5").string() : opt.output;
  report.xdmf = fs::path(report.output).replace_extension(".xdmf").string();
  for (const std::string& p : {report.output, report.xdmf}) {
    refuse_input_as_output(opt.run_dir, p);
    std::error_code ec;
    if (fs::exists(p, ec) && !opt.overwrite)
      throw MergeError("'" + p + "' already exists (use --overwrite to replace it)");
  }
  const RunIndex index = scan_run(opt, warn);
  const std::string part = report.output + ".part";
  try {
    write_run(index, part);
  } catch (...) {
    std::error_code ec;
    fs::remove(part, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(part, report.output, ec);
  if (ec)
    throw std::runtime_error("cannot rename '" + part + "' to '" + report.output +
                             "': " + ec.message());
  XdmfTrajectory traj{
      fs::path(report.output).filename().string(), {}, std::int64_t(index.ids.size())};
  for (const SnapshotEntry& e : index.snapshots) traj.times.push_back(e.time);
  write_xdmf_trajectory(report.xdmf, traj);
  report.snapshots = index.snapshots.size();
  report.particles = index.ids.size();
  report.skipped = index.skipped;
  report.deck_changes = index.deck_changes;
  return report;
}

} // namespace segdem::merge
