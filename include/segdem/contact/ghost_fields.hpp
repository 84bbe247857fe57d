// Which fields of a ghost particle a contact law reads besides its position. Each contact policy
// declares its own; a law reads the union, and the halo refreshes exactly those every step.
#pragma once

namespace segdem {

struct GhostFields {
  bool velocity = false; // damping and friction use the relative contact velocity
  bool omega = false;    // friction arms and rolling use the spins
  bool contacts = false; // the rolling cap shares its torque over the contact count

  constexpr GhostFields operator|(const GhostFields& o) const {
    return {velocity || o.velocity, omega || o.omega, contacts || o.contacts};
  }
};

} // namespace segdem
