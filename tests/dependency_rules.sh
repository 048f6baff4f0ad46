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
# Inside the coupler, only the links (app/links.cpp, app/link_messages.*) see wire types.
hits=$(grep -RlnE '#include *[<"](google/protobuf|cgcosim\.pb\.h|plumbing/(transport|arrays|service_loop)\.hpp)' \
         "$root/coupler" --include='*.hpp' --include='*.cpp' | grep -vE '/app/(links\.cpp|link_messages\.(hpp|cpp))$')
if [ -n "$hits" ]; then echo "rule broken (only the coupler's links see Protobuf):"; echo "$hits"; fail=1; fi
# The coupler's parts depend downwards only: nothing includes the orchestrator but main.
hits=$(grep -RlnE '#include *"app/orchestrator\.hpp"' "$root/coupler" | grep -vE '/coupler/(main|app/orchestrator)\.cpp$')
if [ -n "$hits" ]; then echo "rule broken (only main.cpp includes the orchestrator):"; echo "$hits"; fail=1; fi
[ $fail -eq 0 ] && echo "dependency rules hold"
exit $fail
