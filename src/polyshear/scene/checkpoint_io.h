#pragma once
/// Frame of the scenes' checkpoints (ShearCell, LeBox): an 8-byte magic naming the scene (its
/// last character the number of the layout), the version string, the scene's fields, the run
/// writer's state, the magic again. Only the same build reads a checkpoint back (any_version: a
/// benchmark aid for builds with the same layout).
#include <cstring>
#include <istream>
#include <ostream>
#include <string>

#include "polyshear/core/errors.h"
#include "polyshear/core/version.h"
#include "polyshear/dem/serialize.h"
#include "polyshear/scene/measure_api.h"

namespace polyshear::scene {

/// Writes the magic (8 bytes) and the version string.
inline void write_checkpoint_header(std::ostream& os, const char* magic) {
  os.write(magic, 8);
  dem::put_str(os, version_string);
}

/// Reads and checks the magic and the version; `what` names the scene in the message.
inline void read_checkpoint_header(std::istream& is, const char* magic, bool any_version, const char* what) {
  char m[8];
  is.read(m, 8);
  if (!is || std::memcmp(m, magic, 7) != 0) throw RuntimeFailure(std::string("--resume: not a ") + what + " checkpoint");
  // The last byte of the magic is the layout's number (a checkpoint of another layout cannot be
  // read, not even with any_version).
  if (m[7] != magic[7])
    throw RuntimeFailure(std::string("--resume: a ") + what + " checkpoint of layout " + m[7] + ", this build reads layout " +
                         magic[7] + " (written by another build: make it again with this one)");
  const std::string ver = dem::get_str(is);
  if (ver != version_string && !any_version)
    throw RuntimeFailure("--resume: checkpoint written by version " + ver + ", this is " + version_string);
}

/// Reads the run writer's state into w.
inline void read_checkpoint_writer(std::istream& is, rw::RunWriter& w) {
  try {
    w.restore(rw::deserialize(dem::get_str(is)));
  } catch (const std::exception& e) {
    throw RuntimeFailure(std::string("--resume: corrupt checkpoint (") + e.what() + ")");
  }
}

/// Reads and checks the closing magic.
inline void read_checkpoint_footer(std::istream& is, const char* magic) {
  char m[8];
  is.read(m, 8);
  if (!is || std::memcmp(m, magic, 8) != 0) throw RuntimeFailure("--resume: truncated checkpoint");
}

}  // namespace polyshear::scene
