#!/bin/sh
# The MPI-free physics core must stay MPI-, HDF5- and TOML-free (ARCHITECTURE.md, "Rooms"): its
# headers and sources may not include mpi.h, hdf5.h, toml++, or anything from the parallel/ and
# io/ rooms, directly. (An indirect include through another core header is caught where it
# happens, since every core header is checked too.)
# Usage: check_core_includes.sh <source root>
set -u
root=${1:?usage: $0 <source root>}
cd "$root" || exit 1

core="include/segdem/contact/*.hpp src/contact/*.cpp
      include/segdem/force_pass.hpp src/force_pass.cpp
      include/segdem/walls.hpp src/walls.cpp
      include/segdem/materials.hpp src/materials.cpp
      include/segdem/particles.hpp include/segdem/particle_fields.hpp src/particles.cpp
      include/segdem/insertion.hpp src/insertion.cpp"
forbidden='^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"](mpi\.h|hdf5\.h|H5[A-Za-z]*\.h|toml\+\+/|segdem/parallel/|segdem/io/|parallel/|io/)'

count=0
bad=0
for f in $core; do
  if [ ! -f "$f" ]; then
    echo "FAIL: core file $f is missing (update the list in $0)"
    bad=$((bad + 1))
    continue
  fi
  count=$((count + 1))
  if grep -nE "$forbidden" "$f" >/tmp/core_includes.$$; then
    sed "s|^|FAIL: $f:|" /tmp/core_includes.$$
    bad=$((bad + 1))
  fi
done
rm -f /tmp/core_includes.$$
# The rule itself must bite: a line that breaks it is caught.
printf '#include <mpi.h>\n' | grep -qE "$forbidden" || { echo "FAIL: the pattern misses mpi.h"; exit 1; }
printf '#include "segdem/io/deck.hpp"\n' | grep -qE "$forbidden" || { echo "FAIL: the pattern misses io/"; exit 1; }
echo "$count core files checked, $bad failing"
[ "$bad" -eq 0 ] && [ "$count" -gt 0 ]
