#include "state.hpp"

#include "segdem/io/checkpoint.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/h5_file.hpp"
#include "segdem/io/init_state.hpp"
#include "segdem/io/snapshot.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace segdem::partition_tool {

namespace {

namespace fs = std::filesystem;

void require_file(const std::string& path, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError("'" + path + "': no such file (" + what + ")");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in) throw InputError("'" + path + "': cannot read the deck");
  return s.str();
}

// The resolved deck a snapshot or checkpoint stores.
std::string stored_deck(const std::string& path) {
  std::string format;
  {
    h5::Object file = h5::open_read(path);
    if (h5::has_attr(file, "format")) format = h5::read_attr_string(file, "format");
  }
  if (format == kSnapshotFormat) return read_snapshot(path, SnapshotFields::Header).meta.deck_text;
  if (format == kCheckpointFormat) return read_checkpoint_header(path).deck_text;
  throw InputError("'" + path + "' is not a segdem state: its format attribute is " +
                   (format.empty() ? std::string("missing") : "'" + format + "'") + ", expected '" +
                   kSnapshotFormat + "' or '" + kCheckpointFormat + "'");
}

bool is_deck_name(const std::string& path) {
  return fs::path(path).extension() == ".toml";
}

} // namespace

LoadedState load_state(const std::string& input, const std::string& deck) {
  LoadedState out;
  try {
    if (is_deck_name(input)) {
      require_file(input, "the deck to analyse");
      if (!deck.empty())
        throw InputError("--deck '" + deck + "' given with a deck '" + input +
                         "': give either a deck whose [init] from names the state, or a state "
                         "file and --deck");
      out.scene = read_deck(input);
      if (!out.scene.init.enabled)
        throw InputError("'" + input +
                         "' has no [init] from: nothing to analyse (give a state "
                         "file, or a deck that starts from one)");
      out.state_path = out.scene.init.path;
      out.deck_source = input;
    } else {
      require_file(input, "the particle state to analyse");
      if (!deck.empty()) require_file(deck, "--deck");
      const std::string text = deck.empty() ? stored_deck(input) : read_text(deck);
      out.deck_source = deck.empty() ? "'" + input + "' (stored deck)" : deck;
      const std::string name = deck.empty() ? input + " (stored deck)" : deck;
      out.scene = parse_stored_deck(text, name);
      out.scene.init = read_init_state(input, out.scene);
      out.state_path = input;
    }
  } catch (const DeckError& e) {
    throw InputError(e.what());
  } catch (const InitStateError& e) {
    throw InputError(e.what());
  }
  out.step = out.scene.init.step;
  out.grid = engine_grid(out.scene);
  out.x.reserve(out.scene.init.particles.size());
  for (const InitParticle& p : out.scene.init.particles) {
    out.x.push_back(p.position);
    out.radius.push_back(0.5 * out.scene.species[static_cast<std::size_t>(p.species)].diameter);
  }
  return out;
}

} // namespace segdem::partition_tool
