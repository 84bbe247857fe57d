// The error of an output that could not be written (a snapshot, the final state, a checkpoint,
// the XDMF index): thrown on every rank alike, after every rank has left the file, so the run can
// stop with one message and exit non-zero without a rank left waiting in a collective. The file
// it was to replace and every file written before are kept.
#pragma once

#include <stdexcept>

namespace segdem {

class WriteError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace segdem
