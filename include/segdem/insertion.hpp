// Deterministic insertion: the central feed (particles appear at a mass rate above the inlet)
// and the one-shot loose pack. Every rank runs the same generation from the same counter-based
// stream and the same obstacle list, then keeps the particles whose cells it owns, so the
// result does not depend on the number of ranks. No MPI here.
#pragma once

#include "segdem/materials.hpp"
#include "segdem/rng.hpp"
#include "segdem/scene.hpp"

#include <cstdint>
#include <vector>

namespace segdem {

struct NewParticle {
  ParticleId id;
  int species;
  Vec3 x;
  Vec3 v;
};

// A sphere already in the way of a placement.
struct Obstacle {
  Vec3 x;
  double r;
};

// Everything about the feed that is state (checkpointed): counters only, no generator state.
struct FeedState {
  std::int64_t events = 0;           // insertion events done
  std::int64_t inserted = 0;         // particles inserted
  double inserted_mass = 0;          // kg
  std::vector<double> fed_volume;    // m^3 per species
  std::int64_t requested = 0;        // particles the events asked for
  std::int64_t shortfall_events = 0; // events that could not place all they asked for
  std::int64_t consecutive_short = 0;
};

struct FeedEventReport {
  std::int64_t requested = 0;
  std::int64_t inserted = 0;
};

// Chooses the next species so the fed volume fractions track the targets (largest deficit).
int next_species(const std::vector<double>& fed_volume, const std::vector<double>& fractions,
                 const std::vector<double>& particle_volume);

class Feed {
public:
  Feed(const Scene& scene, const MaterialTable& materials);

  bool enabled() const { return spec_.enabled; }
  // True when an insertion event is due at the start of step `step` (time t = step * dt).
  bool event_due(std::int64_t step) const;
  bool finished() const;
  // The axis-aligned box that holds every sphere the feed places (an obstacle that may overlap
  // one has its centre within the largest radius of it).
  void region_box(Vec3& lo, Vec3& hi) const;
  // Runs the next event at time t; ids come from next_id, which advances.
  std::vector<NewParticle> run_event(double t, const std::vector<Obstacle>& obstacles,
                                     ParticleId& next_id, FeedEventReport& report);

  // The mass the events so far owed but could not place, kg (0 when the feed is on schedule).
  double owed_mass() const;

  FeedState& state() { return state_; }
  const FeedState& state() const { return state_; }
  // Per species, the events of this process in which a particle of that species found no place
  // (largest first, one event may count for several species; not checkpointed: a report).
  const std::vector<std::int64_t>& blocked_events() const { return blocked_; }

private:
  struct Owed {
    int species;
    std::int64_t drawn; // its place in the sequence next_species drew
  };
  // The particles this event owes until `due` kg have been fed, in the order it places them:
  // drawn by next_species, then sorted by decreasing radius for FeedOrder::LargestFirst.
  std::vector<Owed> owed_species(double due) const;
  bool try_place(int species, std::int64_t attempt, const std::vector<Obstacle>& obstacles,
                 const std::vector<NewParticle>& placed, Vec3& x) const;

  FeedSpec spec_;
  double dt_;
  std::vector<WallSpec> walls_;
  std::vector<double> fractions_, volume_, mass_, radius_;
  CounterRng rng_;
  FeedState state_;
  std::vector<std::int64_t> blocked_;
};

// One-shot random sequential packing of `spec.count` particles in the pack box, clear of the
// walls and of `existing`. Returns fewer particles if the box is full (the caller reports it).
std::vector<NewParticle> pack_particles(const Scene& scene, const MaterialTable& materials,
                                        const std::vector<Obstacle>& existing, ParticleId& next_id);

} // namespace segdem
