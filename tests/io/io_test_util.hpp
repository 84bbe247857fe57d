// Shared helpers for the io tests: scratch directories, synthetic particles, bitwise compares.
#pragma once

#include "segdem/io/sha256.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/parallel/comm.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace segdem::test {

// A fresh directory under the system temp dir, the same path on every rank of comm.
inline std::string scratch_dir(const Comm& comm, const std::string& tag) {
  std::vector<char> buf;
  if (comm.is_root()) {
    std::string path =
        (std::filesystem::temp_directory_path() / ("segdem-io-" + tag + "-XXXXXX")).string();
    buf.assign(path.begin(), path.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) buf.assign(1, '\0');
    buf.pop_back();
  }
  comm.broadcast_bytes(buf, 0);
  return std::string(buf.begin(), buf.end());
}

// Bitwise equality of doubles (NaN == NaN with the same payload, -0 != +0).
inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
inline bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

// Awkward values a writer must keep to the bit.
inline double special(std::int64_t k) {
  static const double values[] = {-0.0,
                                  5e-324,
                                  1e-310,
                                  std::numeric_limits<double>::infinity(),
                                  -std::numeric_limits<double>::max(),
                                  std::numeric_limits<double>::quiet_NaN(),
                                  0.1,
                                  -1.0 / 3.0};
  return values[k % 8];
}

// Particle k of a synthetic global set for frame `frame` (deterministic on every rank).
struct Synthetic {
  ParticleId id;
  SpeciesIndex species;
  double radius;
  Vec3 x, v, w, f, t;
  int contacts;
};

// finite: no infinity or NaN among the special values (a merge refuses them: NaN means
// "absent" in its output), the other special values kept, and positions inside the box.
inline Synthetic synthetic(std::int64_t k, int frame = 0, bool finite = false) {
  const auto special = [finite](std::int64_t j) {
    const double x = test::special(j);
    return finite && !std::isfinite(x) ? 0.5 + double(j % 8) : x;
  };
  Synthetic s;
  s.id = (k * 7919 + 13) % 100003; // unique for k < 100003, not in k order
  s.species = std::int32_t(k % 3);
  s.radius = 1e-3 * (1 + double(k % 3));
  const double a = double(k) + 0.125 * frame;
  // finite data is also inside sample_meta's box, as a run's positions are (a merge checks).
  s.x = Vec3(std::sin(a) * (finite ? 0.45 : 1.0), std::cos(a) * 1e-3, a * 1e-7);
  s.v = Vec3(special(k), -a, 1.0 / (a + 1.0));
  s.w = Vec3(a * a, special(k + 3), -std::sqrt(a + 0.5));
  s.f = Vec3(special(k + 5), a * 3.0, -a);
  s.t = Vec3(1e-9 * a, special(k + 1), 2.0);
  s.contacts = int(k % 9);
  return s;
}

inline void push(Particles& p, const Synthetic& s) {
  p.push_back(s.id, s.species, s.radius, 1.0, s.x, s.v, s.w);
  p.f.back() = s.f;
  p.torque.back() = s.t;
  p.contacts.back() = s.contacts;
}

inline SnapshotMeta sample_meta(std::int64_t step, double time) {
  SnapshotMeta m;
  m.step = step;
  m.time = time;
  m.deck_text = "[scene]\nname = \"io test\"\nseed = 7\n";
  m.deck_sha256 = sha256_hex(m.deck_text);
  m.species_names = {"small", "large", "tracer"};
  m.box_lo = Vec3(-0.5, -0.25, 0.0);
  m.box_hi = Vec3(0.5, 0.25, 1.5);
  m.observables = {{"kinetic_energy", 1.5 + double(step)}, {"max_overlap_ratio", 1e-3}};
  return m;
}

} // namespace segdem::test
