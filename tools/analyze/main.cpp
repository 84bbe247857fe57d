// segdem-analyze RUN [-o OUT] [options]: segregation analysis of a segdem run (physics.md 4):
// coordination numbers, mixing indices, concentration and velocity profiles, trajectories of
// tagged particles, one segregation number per run. CSV tables plus summary.json.
//
// MPI-parallel over frames: frame k is analysed by rank k % size, rank 0 writes the tables in
// frame order, so the output is the same on any number of ranks. Only rank 0 holds the rows.
//
// Exit status: 0 success, 1 an output file cannot be written, 2 bad input or arguments.
#include "analysis.hpp"
#include "frame.hpp"
#include "output.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/h5_file.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/parallel/comm.hpp"
#include "summary.hpp"
#include "trajectories.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mpi.h>
#include <sstream>

using namespace segdem;
using namespace segdem::analyze;

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string input, out, reference;
  std::vector<ParticleId> track;
  int track_sample = 0;
  std::uint64_t seed = 1;
  bool overwrite = false;
  AnalysisOptions analysis;
};

std::string table_help() {
  std::ostringstream s;
  s << "Tables (CSV, one header line; an empty field is a value that does not exist, e.g. an "
       "empty bin):\n";
  for (const auto* list : {&frame_tables(), &run_tables()})
    for (const TableInfo& t : *list)
      s << "  " << t.name << ".csv: " << t.what << "\n    columns: " << t.header << "\n";
  s << "  summary.json: settings, geometry, reference, the final state's figures.\n\n"
       "Definitions: a particle pair is in contact when the centre distance < (1 + gap)(r_i + "
       "r_j), a particle touches a wall when it overlaps it (gap 0 is the run's own rule). The "
       "bed indices use resting particles (speed <= --v-still); the neighbour-based ones (psmi, "
       "unlike) also need a particle contact. psmi = (S0^2 - S^2) / (S0^2 - Sref^2) with "
       "c_i the small volume fraction of particle i and its contacts, P = chi (feed volume "
       "fraction of the small species), S0^2 = P(1-P), Sref^2 measured on --reference. h is "
       "the height along the hopper axis, r the distance from it (slot: from the centre plane), "
       "xi = r / R(h) with R the wall's distance.\n\nExit status: 0 success, 1 an output file "
       "cannot be written, 2 bad input or arguments.\n";
  return s.str();
}

// What rank 0 found, sent to every rank as lines of text.
std::string encode(const FrameSource& s) {
  std::ostringstream o;
  o << s.path << "\n"
    << s.merged << "\n"
    << s.merged_frames << "\n"
    << s.final_state << "\n"
    << s.labels.size() << "\n";
  for (std::size_t k = 0; k < s.labels.size(); ++k)
    o << s.labels[k] << "\n" << (s.merged ? std::string() : s.files[k]) << "\n";
  o << s.warnings.size() << "\n";
  for (const std::string& w : s.warnings) o << w << "\n";
  return o.str();
}

FrameSource decode(const std::string& text) {
  std::istringstream in(text);
  FrameSource s;
  std::string line;
  auto next = [&] {
    std::getline(in, line);
    return line;
  };
  s.path = next();
  s.merged = next() == "1";
  s.merged_frames = std::stoll(next());
  s.final_state = next();
  const std::size_t n = std::stoull(next());
  for (std::size_t k = 0; k < n; ++k) {
    s.labels.push_back(next());
    const std::string f = next();
    if (!s.merged) s.files.push_back(f);
  }
  const std::size_t nw = std::stoull(next());
  for (std::size_t k = 0; k < nw; ++k) s.warnings.push_back(next());
  return s;
}

void append_u64(std::vector<char>& buf, std::uint64_t x) {
  const char* p = reinterpret_cast<const char*>(&x);
  buf.insert(buf.end(), p, p + sizeof x);
}
std::uint64_t take_u64(const std::vector<char>& buf, std::size_t& at) {
  std::uint64_t x = 0;
  std::memcpy(&x, buf.data() + at, sizeof x);
  at += sizeof x;
  return x;
}
void append_bytes(std::vector<char>& buf, const void* data, std::size_t n) {
  append_u64(buf, n);
  const char* p = static_cast<const char*>(data);
  buf.insert(buf.end(), p, p + n);
}

// One rank's work, as bytes: per frame its index and table rows, then the track points.
struct LocalWork {
  std::vector<std::pair<std::size_t, FrameResult>> frames;
  std::vector<TrackPoint> points;
};

std::vector<char> serialise(const LocalWork& w) {
  std::vector<char> buf;
  append_u64(buf, w.frames.size());
  for (const auto& [k, r] : w.frames) {
    append_u64(buf, k);
    append_u64(buf, r.rows.size());
    for (const auto& [name, rows] : r.rows) {
      append_bytes(buf, name.data(), name.size());
      append_bytes(buf, rows.data(), rows.size());
    }
  }
  append_bytes(buf, w.points.data(), w.points.size() * sizeof(TrackPoint));
  return buf;
}

// Every rank's work, concatenated: rows per (frame, table), and all track points.
void deserialise_all(const std::vector<char>& all, int ranks,
                     std::map<std::size_t, std::map<std::string, std::string>>& rows,
                     std::vector<TrackPoint>& points) {
  std::size_t at = 0;
  for (int r = 0; r < ranks; ++r) {
    const std::uint64_t nf = take_u64(all, at);
    for (std::uint64_t f = 0; f < nf; ++f) {
      const std::size_t k = take_u64(all, at);
      const std::uint64_t nt = take_u64(all, at);
      for (std::uint64_t t = 0; t < nt; ++t) {
        const std::size_t ln = take_u64(all, at);
        std::string name(all.data() + at, ln);
        at += ln;
        const std::size_t lr = take_u64(all, at);
        rows[k][name].assign(all.data() + at, lr);
        at += lr;
      }
    }
    const std::size_t lp = take_u64(all, at);
    const std::size_t old = points.size();
    points.resize(old + lp / sizeof(TrackPoint));
    std::memcpy(static_cast<void*>(points.data() + old), all.data() + at, lp);
    at += lp;
  }
}

// Every rank's bytes on rank 0 only, in rank order, in messages of at most 1 GiB (an int count
// of MPI_BYTE would overflow past 2 GiB). Other ranks get an empty vector.
std::vector<char> gather_to_root(const Comm& comm, const std::vector<char>& mine) {
  const std::uint64_t n = mine.size();
  std::vector<std::uint64_t> sizes(static_cast<std::size_t>(comm.size()));
  MPI_Gather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, 0, comm.raw());
  constexpr std::uint64_t kChunk = std::uint64_t(1) << 30;
  if (!comm.is_root()) {
    for (std::uint64_t at = 0; at < n; at += kChunk)
      MPI_Send(mine.data() + at, static_cast<int>(std::min(kChunk, n - at)), MPI_BYTE, 0, 7,
               comm.raw());
    return {};
  }
  std::uint64_t total = 0;
  for (std::uint64_t x : sizes) total += x;
  std::vector<char> all(static_cast<std::size_t>(total));
  std::copy(mine.begin(), mine.end(), all.begin());
  std::uint64_t offset = n;
  for (int r = 1; r < comm.size(); ++r) {
    const std::uint64_t m = sizes[static_cast<std::size_t>(r)];
    for (std::uint64_t at = 0; at < m; at += kChunk)
      MPI_Recv(all.data() + offset + at, static_cast<int>(std::min(kChunk, m - at)), MPI_BYTE, r, 7,
               comm.raw(), MPI_STATUS_IGNORE);
    offset += m;
  }
  return all;
}

std::string stored_deck_text(const FrameSource& src) {
  if (!src.final_state.empty())
    return read_snapshot(src.final_state, SnapshotFields::Header).meta.deck_text;
  if (!src.merged) return read_snapshot(src.files.front(), SnapshotFields::Header).meta.deck_text;
  h5::Object file = h5::open_read(src.path);
  return h5::read_string_dataset(h5::open_dataset(file, "parameters/deck"));
}

std::vector<std::string> output_names() {
  std::vector<std::string> n{"summary.json"};
  for (const auto* list : {&frame_tables(), &run_tables()})
    for (const TableInfo& t : *list) n.push_back(std::string(t.name) + ".csv");
  return n;
}

// Runs `step` on every rank; if any rank throws, every rank returns the same failure.
// `other` is the exit code of any other exception: 2 while reading (a damaged file throws from
// HDF5), 1 while writing.
template <class F>
Comm::Failure together(const Comm& comm, int other, F&& step) {
  int code = 0;
  std::string message;
  try {
    step();
  } catch (const InputError& e) {
    code = 2;
    message = e.what();
  } catch (const DeckError& e) {
    code = 2;
    message = e.what();
  } catch (const std::exception& e) {
    code = other;
    message = e.what();
  }
  return comm.first_failure(code, message);
}

// Sizes below a tenth of the smallest diameter are typing errors (and overflow the bin index).
void check_sizes(const AnalysisContext& ctx) {
  double d_min = std::numeric_limits<double>::infinity();
  for (const SpeciesSpec& s : ctx.scene.species) d_min = std::min(d_min, s.diameter);
  for (auto [name, value] : {std::pair<const char*, double>{"--lacey-cell", ctx.options.lacey_cell},
                             {"--field-bin", ctx.options.field_bin}})
    if (value < 0.1 * d_min) {
      std::ostringstream m;
      m << name << " " << value << " m is below a tenth of the smallest particle diameter ("
        << d_min << " m)";
      throw InputError(m.str());
    }
}

int run(const Options& opt, const Comm& comm) {
  FrameSource src;
  std::string out_dir = opt.out;
  auto failed = [&](const Comm::Failure& f) {
    if (f.code == 0) return false;
    if (comm.is_root()) std::cerr << "error: " << f.message << "\n";
    return true;
  };
  // 1. Rank 0 finds and validates the frames and checks the output folder; all ranks learn both.
  std::vector<char> found;
  Comm::Failure f = together(comm, 2, [&] {
    if (!comm.is_root()) return;
    src = find_frames(opt.input);
    if (out_dir.empty()) {
      std::error_code ec;
      const fs::path base =
          fs::is_directory(opt.input, ec) ? fs::path(opt.input) : fs::path(opt.input).parent_path();
      out_dir = (base / "analysis").string();
    }
    check_output(out_dir, output_names(), opt.overwrite);
    const std::string text = encode(src) + out_dir + "\n";
    found.assign(text.begin(), text.end());
  });
  if (failed(f)) return f.code;
  comm.broadcast_bytes(found, 0);
  {
    const std::string text(found.begin(), found.end());
    const std::size_t cut = text.rfind('\n', text.size() - 2);
    src = decode(text.substr(0, cut + 1));
    out_dir = text.substr(cut + 1, text.size() - cut - 2);
  }

  // 2. Every rank: the scene, the final frame, the reference and the tracked ids.
  std::optional<AnalysisContext> ctx;
  std::optional<Frame> final_frame;
  std::vector<ParticleId> tracked;
  f = together(comm, 2, [&] {
    const std::string name =
        (src.final_state.empty() ? src.path : src.final_state) + " (stored deck)";
    ctx = make_context(parse_stored_deck(stored_deck_text(src), name), opt.analysis);
    check_sizes(*ctx);
    final_frame = src.final_state.empty() ? read_frame(src, src.frames() - 1)
                                          : read_state_frame(src.final_state, "final");
    if (!opt.reference.empty()) {
      const Frame ref = read_state_frame(opt.reference, "reference");
      const Scene ref_scene = parse_stored_deck(ref.deck_text, opt.reference + " (stored deck)");
      ctx->reference = measure_reference(ref, ref_scene, *ctx);
    }
    tracked = select_tracked(*final_frame, opt.track, opt.track_sample, opt.seed);
  });
  if (failed(f)) return f.code;

  // 3. Frames round-robin over ranks.
  LocalWork work;
  f = together(comm, 2, [&] {
    for (std::size_t k = static_cast<std::size_t>(comm.rank()); k < src.frames();
         k += static_cast<std::size_t>(comm.size())) {
      const Frame frame = read_frame(src, k);
      if (frame.species_names != final_frame->species_names)
        throw InputError("'" + frame.source + "': its species differ from the final state's");
      work.frames.emplace_back(k, analyse_frame(frame, *ctx));
      const std::vector<TrackPoint> p = track_points(frame, static_cast<int>(k), tracked, *ctx);
      work.points.insert(work.points.end(), p.begin(), p.end());
    }
  });
  if (failed(f)) return f.code;
  const std::vector<char> all = gather_to_root(comm, serialise(work));

  // 4. Rank 0 writes the tables in frame order and the summary.
  f = together(comm, 1, [&] {
    if (!comm.is_root()) return;
    create_output(out_dir);
    std::map<std::size_t, std::map<std::string, std::string>> rows;
    std::vector<TrackPoint> points;
    deserialise_all(all, comm.size(), rows, points);
    for (const TableInfo& t : frame_tables()) {
      std::string text = std::string(t.header) + "\n";
      for (const auto& [k, tables] : rows)
        if (auto it = tables.find(t.name); it != tables.end()) text += it->second;
      write_file(out_dir, std::string(t.name) + ".csv", text);
    }
    const std::vector<std::string>& names = final_frame->species_names;
    write_file(out_dir, "final_particles.csv",
               std::string(run_tables()[0].header) + "\n" +
                   final_particle_rows(*final_frame, *ctx));
    write_file(out_dir, "trajectories.csv",
               std::string(run_tables()[1].header) + "\n" +
                   trajectory_rows(points, src.labels, names));
    write_file(out_dir, "trajectory_summary.csv",
               std::string(run_tables()[2].header) + "\n" +
                   trajectory_summary_rows(points, names, ctx->options.v_still));
    SummaryInput in;
    in.source = &src;
    in.ctx = &*ctx;
    in.final_frame = &*final_frame;
    in.final_bed = analyse_frame(*final_frame, *ctx).bed;
    in.tracked = tracked.size();
    in.warnings = src.warnings;
    if (!ctx->mixture) in.warnings.push_back("no mixing tables: " + ctx->mixture_why);
    write_file(out_dir, "summary.json", summary_json(in));
    for (const std::string& w : in.warnings) std::cerr << "warning: " << w << "\n";
    std::cout << "analysed " << src.frames() << " frame(s) of " << src.path << " on " << comm.size()
              << " rank(s); final state " << final_frame->label << " (step " << final_frame->step
              << ", " << final_frame->size() << " particles";
    if (ctx->mixture)
      std::cout << ", segregation " << in.final_bed.segregation << ", psmi "
                << (ctx->reference.measured ? in.final_bed.mixing.psmi
                                            : in.final_bed.mixing.psmi_poole)
                << (ctx->reference.measured ? "" : " (Poole reference)");
    std::cout << ") -> " << out_dir << "\n";
  });
  if (failed(f)) return f.code;
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int code = 0;
  {
    Comm comm;
    h5::silence_errors();
    Options opt;
    CLI::App app{"Segregation analysis of a segdem run: coordination numbers, mixing indices "
                 "(particle-scale, unlike-neighbour, Lacey), concentration and velocity "
                 "profiles, trajectories of tagged particles. Writes CSV tables and "
                 "summary.json. Runs on any number of MPI ranks (frames are shared out).",
                 "segdem-analyze"};
    app.add_option("RUN", opt.input,
                   "run folder (snap_NNNNNN.h5, final.h5), a merged run.h5, or one state file")
        ->required();
    app.add_option("-o,--out", opt.out, "output folder (default: RUN/analysis)");
    app.add_option("--reference", opt.reference,
                   "a settled well-mixed packing of the same mixture (final.h5 or snapshot): "
                   "the measured random reference of psmi and unlike_ratio");
    const CLI::Validator finite(
        [](std::string& text) {
          try {
            return std::isfinite(std::stod(text)) ? std::string() : "not a finite number";
          } catch (const std::exception&) {
            return std::string("not a number");
          }
        },
        "FINITE");
    app.add_option("--gap", opt.analysis.gap, "contact tolerance: distance < (1 + gap)(r_i + r_j)")
        ->check(finite)
        ->check(CLI::Range(0.0, 0.5))
        ->capture_default_str();
    app.add_option("--v-still", opt.analysis.v_still,
                   "m/s; faster particles are moving and left out of the bed indices")
        ->check(finite)
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--layers", opt.analysis.layers, "height layers of the bed")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    app.add_option("--annuli", opt.analysis.annuli, "bins of r / R(h)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    app.add_option("--lacey-cell", opt.analysis.lacey_cell,
                   "m, edge of the Lacey grid cells (default 2.5 large diameters)")
        ->check(finite)
        ->check(CLI::PositiveNumber);
    app.add_option("--lacey-min", opt.analysis.lacey_min,
                   "Lacey cells with fewer resting particles (or under 30 % solid) are dropped")
        ->check(CLI::Range(1, 1000000))
        ->capture_default_str();
    app.add_option("--field-bin", opt.analysis.field_bin,
                   "m, bin size of the (r, h) velocity field (default 2 large diameters)")
        ->check(finite)
        ->check(CLI::PositiveNumber);
    app.add_option("--track", opt.track, "ids of particles to follow (comma-separated)")
        ->delimiter(',');
    app.add_option("--track-sample", opt.track_sample,
                   "also follow this many random particles of each species of the final state")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    app.add_option("--seed", opt.seed, "seed of --track-sample")->capture_default_str();
    app.add_flag("--overwrite", opt.overwrite, "replace the files of an earlier analysis");
    app.footer(table_help());
    try {
      app.parse(argc, argv);
      code = -1;
    } catch (const CLI::CallForHelp& e) {
      if (comm.is_root()) app.exit(e);
      code = 0;
    } catch (const CLI::ParseError& e) {
      if (comm.is_root())
        std::cerr << "error: " << e.what() << "\nrun 'segdem-analyze --help' for usage\n";
      code = 2;
    }
    if (code == -1) code = run(opt, comm);
  }
  MPI_Finalize();
  return code;
}
