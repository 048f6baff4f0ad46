#!/usr/bin/env bash
# The layering rules of DESIGN.md, checked on the includes (the target links enforce the
# rest): physics libraries include no sockets, Protobuf or HDF5, and no solver folder
# includes another.
set -u
root=${1:?usage: dependency_rules.sh SOURCE_DIR}
fail=0
check() {  # check DIR REGEX WHY
  local hits
  hits=$(grep -RInE "$2" "$root/$1" --include='*.hpp' --include='*.cpp' 2>/dev/null)
  if [ -n "$hits" ]; then echo "rule broken ($3):"; echo "$hits"; fail=1; fi
}
wire='#include *[<"](zmq|zmq\.hpp|google/protobuf|hdf5|H5|cgcosim\.pb\.h|plumbing/)'
check common/core "$wire" "cgc_core must stay free of wire and file types"
check dem_service/dem "$wire" "dem_core is a physics library"
check fluid_service/fluid "$wire" "fluid_core is a physics library"
check coupler/coupling "$wire" "coupler_core is a physics library"
check dem_service '#include *"(fluid|coupling)/' "dem_service includes another solver folder"
check fluid_service '#include *"(dem|coupling)/' "fluid_service includes another solver folder"
check coupler '#include *"(dem|fluid)/' "coupler includes a solver folder"
[ $fail -eq 0 ] && echo "dependency rules hold"
exit $fail
