#!/usr/bin/env bash
# The layout's two rules, checked on the source tree (docs/design/layout.md):
#   1. dependencies point down only: a folder includes only folders on lower floors;
#   2. a folder's CMake link line (affctx_library in CMakeLists.txt) is exactly what its files include: the project's
#      folders, and the third-party libraries by their headers.
# Usage: check_layout.sh SOURCE_DIR. Prints every violation; exit status 1 if there is any.
set -euo pipefail
root="${1:?usage: check_layout.sh SOURCE_DIR}"
cd "$root"

floor() {
  case "$1" in
    core|pddl) echo 1 ;; autograd|sim) echo 2 ;; layers|datasets) echo 3 ;; synth|model) echo 4 ;;
    train|eval|robot) echo 5 ;; planning) echo 6 ;; trials) echo 7 ;; *) echo 0 ;;
  esac
}
folders="core pddl autograd sim layers datasets synth model train eval robot planning trials"

# The link line of affctx_<folder>, joined over its continuation lines, as words.
link_line() {
  awk -v lib="affctx_library(affctx_$1 $1" '
    index($0, lib) == 1 { on = 1 }
    on { line = line " " $0; if ($0 ~ /\)[[:space:]]*$/) { print line; exit } }' CMakeLists.txt |
    sed -e "s/affctx_library(affctx_$1 $1//" -e 's/)[[:space:]]*$//' | tr -s ' \t' '\n' | sed '/^$/d' | sort -u
}

# What the folder's files include, as link-line words.
included() {
  local d="$1"
  grep -rhoE '#include *"[a-z_]+/' "$d" | sed -E 's/.*"([a-z_]+)\//\1/' | sort -u | while read -r f; do
    [ "$f" != "$d" ] && [ -d "$f" ] && echo "affctx_$f"
  done
  local h
  h=$(grep -rhoE '#include *<[^>]+>' "$d" | sed -E 's/#include *<([^>]+)>/\1/' | sort -u)
  grep -qE '^(Eigen|unsupported/Eigen)' <<<"$h" && echo "Eigen3::Eigen"
  grep -qE '^opencv2/' <<<"$h" && echo '${OpenCV_LIBS}'
  grep -qE '^nlohmann/' <<<"$h" && echo "nlohmann_json::nlohmann_json"
  grep -qE '^yaml-cpp/' <<<"$h" && echo "yaml-cpp"
  grep -qE '^omp\.h$' <<<"$h" && echo "OpenMP::OpenMP_CXX"
  grep -qE '^mpi\.h$' <<<"$h" && echo "MPI::MPI_C"
  grep -qE '^(hdf5\.h|H5Cpp\.h|H5[A-Za-z]*\.h)$' <<<"$h" && echo "HDF5::HDF5"
  grep -qE '^matio\.h$' <<<"$h" && echo "PkgConfig::MATIO"
  grep -qE '^zlib\.h$' <<<"$h" && echo "ZLIB::ZLIB"
  grep -qE '^ceres/' <<<"$h" && echo "Ceres::ceres"
  grep -qE '^google/protobuf/' <<<"$h" && echo "protobuf::libprotobuf"
  # A generated protobuf header includes protobuf itself.
  grep -rqE '#include *"[a-z_/]+\.pb\.h"' "$d" && echo "protobuf::libprotobuf"
  grep -qE '^(thread|mutex|condition_variable|pthread\.h)$' <<<"$h" && echo "Threads::Threads"
  true
}

status=0
for d in $folders; do
  [ -d "$d" ] || { echo "layout: folder $d/ is missing"; status=1; continue; }
  fd=$(floor "$d")
  for e in $(grep -rhoE '#include *"[a-z_]+/' "$d" | sed -E 's/.*"([a-z_]+)\//\1/' | sort -u); do
    [ "$e" = "$d" ] && continue
    [ -d "$e" ] || continue
    fe=$(floor "$e")
    if [ "$fe" = 0 ] || [ "$fe" -ge "$fd" ]; then
      echo "layout: $d/ (floor $fd) includes $e/ (floor $fe): dependencies point down only"
      grep -rlE "#include *\"$e/" "$d" | sed 's/^/    /'
      status=1
    fi
  done
  want=$(included "$d" | sort -u)
  have=$(link_line "$d")
  missing=$(comm -23 <(echo "$want") <(echo "$have") | tr '\n' ' ')
  extra=$(comm -13 <(echo "$want") <(echo "$have") | tr '\n' ' ')
  [ -n "${missing// /}" ] && { echo "layout: affctx_$d's link line lacks what its files include: $missing"; status=1; }
  [ -n "${extra// /}" ] && { echo "layout: affctx_$d's link line names what its files do not include: $extra"; status=1; }
done
[ "$status" = 0 ] && echo "layout: $(echo $folders | wc -w) folders, dependencies point down, link lines match the includes"
exit "$status"
