#!/usr/bin/env bash
# The installed aplnav runs on its own: `prefix` installs the build into a prefix, moves the prefix
# elsewhere and runs world check, plan, sim run and serve from a folder outside every tree, checking that
# the data comes from the moved prefix and never from the source tree; `deb` makes the Debian package with
# cpack, lists it, extracts it and runs world check from the extracted copy. Each step says what it does;
# the first that breaks ends the test with `FAIL <step>: <what went wrong>`. Temp folders are removed.
#
#   install_test.sh prefix|deb BUILD_DIR BUILT_APLNAV SOURCE_DIR CMAKE CPACK
set -uo pipefail

mode=$1
build=$2
aplnav_built=$3
source_dir=$4
cmake=$5
cpack=$6

step=setup
serve_pid=
tmp=

# say which step runs, and stop there with the reason when it breaks
begin() {
  step=$1
  echo "== $step"
}
fail() {
  echo "FAIL $step: $*" >&2
  exit 1
}

# stop the server and remove the temp folder on any exit
cleanup() {
  if [[ -n $serve_pid ]]; then
    kill "$serve_pid" 2>/dev/null
    wait "$serve_pid" 2>/dev/null
  fi
  [[ -n $tmp ]] && rm -rf "$tmp"
}
trap cleanup EXIT

# run a command, keeping its output in $out and its exit code in $rc
run() {
  out=$("$@" 2>&1)
  rc=$?
}
expect_ok() {
  run "$@"
  [[ $rc -eq 0 ]] || fail "'$*' exited $rc (expected 0); its output:"$'\n'"$out"
}
expect_output() {
  [[ $out == *"$1"* ]] || fail "the output does not hold '$1'; it is:"$'\n'"$out"
}

# the physical path of a folder (the executable sees its own path with symlinks resolved)
physical() { (cd "$1" && pwd -P); }

begin "the build holds aplnav"
[[ -x $aplnav_built ]] || fail "$aplnav_built is missing; build it first (cmake --build $build --target aplnav)"
unset APLNAV_DATA_DIR

begin "make a temp folder outside the build and source trees"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/aplnav-install-test-XXXXXX") || fail "mktemp failed"
tmp=$(physical "$tmp")
for tree in "$(physical "$build")" "$(physical "$source_dir")"; do
  [[ $tmp/ == "$tree"/* ]] && fail "$tmp lies inside $tree; set TMPDIR to a folder outside it"
done
mkdir -p "$tmp/elsewhere"
cd "$tmp/elsewhere" || fail "cannot enter $tmp/elsewhere"

# check_world_from <prefix>: world check of the default world read it from <prefix>/share/aplnav
check_world_from() {
  expect_output "world facility ($1/share/aplnav/worlds/facility/world.yaml)"
  [[ $out != *"$source_dir"* ]] || fail "the output names the source tree $source_dir:"$'\n'"$out"
}

prefix_mode() {
  begin "cmake --install into a prefix"
  expect_ok "$cmake" --install "$build" --prefix "$tmp/p1"

  begin "the prefix holds bin/aplnav and the data, and nothing else"
  local expected=(
    bin/aplnav
    share/aplnav/worlds/facility/world.yaml share/aplnav/worlds/facility/map.yaml
    share/aplnav/worlds/facility/map.pgm share/aplnav/worlds/facility/layout.yaml
    share/aplnav/worlds/facility/rules/small.yaml share/aplnav/worlds/facility/rules/typical.yaml
    share/aplnav/worlds/facility/rules/large.yaml
    share/aplnav/worlds/tiny/world.yaml share/aplnav/worlds/tiny/map.yaml share/aplnav/worlds/tiny/map.pgm
    share/aplnav/worlds/tiny/layout.yaml share/aplnav/worlds/tiny/rules.yaml
    share/aplnav/models/diffdrive/package.xml share/aplnav/models/diffdrive/urdf/diffdrive.urdf
    share/aplnav/models/diffdrive/meshes/base.obj
    share/aplnav/study/web/index.html share/aplnav/study/web/app.js share/aplnav/study/web/style.css
    bin/aplnav-slurm share/aplnav/slurm/shard.sbatch.in share/aplnav/slurm/merge.sbatch.in)
  local f
  for f in "${expected[@]}"; do
    [[ -f $tmp/p1/$f ]] || fail "$tmp/p1/$f is not installed"
  done
  local stray
  stray=$(cd "$tmp/p1" && find . -type f | sed 's|^\./||' |
          grep -Ev '^(bin/aplnav|bin/aplnav-slurm|share/aplnav/(worlds/(facility|tiny)|models/diffdrive|study/web|slurm)/.*)$')
  [[ -z $stray ]] || fail "the prefix holds files that are not aplnav or its data:"$'\n'"$stray"
  [[ -x $tmp/p1/bin/aplnav ]] || fail "$tmp/p1/bin/aplnav is not executable"

  begin "the installed aplnav-slurm finds its sbatch templates and writes the job scripts"
  expect_ok "$tmp/p1/bin/aplnav-slurm" study --shards 2 --out "$tmp/slurm-dry" --aplnav "$tmp/p1/bin/aplnav" --dry-run \
    -- --participants 2
  expect_output "--array=0-1"
  [[ -x $tmp/slurm-dry/slurm/shard.sbatch && -x $tmp/slurm-dry/slurm/merge.sbatch ]] ||
    fail "aplnav-slurm --dry-run wrote no job scripts into $tmp/slurm-dry/slurm"

  begin "move the prefix"
  mv "$tmp/p1" "$tmp/p2" || fail "mv $tmp/p1 $tmp/p2 failed"
  local p="$tmp/p2"
  local tiny="$p/share/aplnav/worlds/tiny"

  begin "world check of the default world reads the moved prefix"
  expect_ok "$p/bin/aplnav" world check
  check_world_from "$p"

  begin "plan on the installed tiny world"
  expect_ok "$p/bin/aplnav" plan --world "$tiny" --from west --to east

  begin "sim run on the installed tiny world (the robot's meshes from the installed models)"
  expect_ok "$p/bin/aplnav" sim run --world "$tiny" --from west --to east -o "$tmp/run.csv"
  [[ -s $tmp/run.csv ]] || fail "sim run wrote no trajectory to $tmp/run.csv"

  begin "serve the installed study page"
  "$p/bin/aplnav" serve --world "$tiny" --db "$tmp/s.db" --no-images --host 127.0.0.1 --port 0 \
    >"$tmp/serve.out" 2>&1 &
  serve_pid=$!
  local port= i
  for ((i = 0; i < 600; ++i)); do
    port=$(sed -n 's|^listening on http://127\.0\.0\.1:\([0-9][0-9]*\)/$|\1|p' "$tmp/serve.out")
    [[ -n $port ]] && break
    kill -0 "$serve_pid" 2>/dev/null || fail "aplnav serve exited before listening:"$'\n'"$(cat "$tmp/serve.out")"
    sleep 0.1
  done
  [[ -n $port ]] || fail "aplnav serve printed no 'listening on http://127.0.0.1:PORT/' in 60 s:"$'\n'"$(cat "$tmp/serve.out")"
  local page
  page=$(exec 3<>"/dev/tcp/127.0.0.1/$port" && printf 'GET / HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n' >&3 &&
         timeout 20 cat <&3) || fail "GET http://127.0.0.1:$port/ failed"
  [[ $page == "HTTP/1."[01]" 200"* ]] || fail "GET / did not answer 200:"$'\n'"$page"
  [[ $page == *"<title>aplnav study</title>"* ]] || fail "GET / is not the study page:"$'\n'"$page"
  kill "$serve_pid"
  wait "$serve_pid"
  serve_pid=

  begin "a wrong APLNAV_DATA_DIR is named in the error"
  run env APLNAV_DATA_DIR="$tmp/nowhere" "$p/bin/aplnav" world check
  [[ $rc -eq 2 ]] || fail "exit code $rc (expected 2); output:"$'\n'"$out"
  expect_output "APLNAV_DATA_DIR is '$tmp/nowhere', which does not hold worlds/facility/world.yaml"

  begin "a binary installed without its data does not fall back to the source tree"
  mkdir -p "$tmp/bare/bin" && cp "$p/bin/aplnav" "$tmp/bare/bin/" || fail "cannot copy the binary"
  run "$tmp/bare/bin/aplnav" world check
  [[ $rc -eq 2 ]] || fail "exit code $rc (expected 2: no data); output:"$'\n'"$out"
  expect_output "aplnav's data (worlds/, models/, study/web/) was not found"
  expect_output "set APLNAV_DATA_DIR"

  begin "APLNAV_DATA_DIR gives that binary its data"
  expect_ok env APLNAV_DATA_DIR="$p/share/aplnav" "$tmp/bare/bin/aplnav" world check
  check_world_from "$p"
}

deb_mode() {
  begin "tools of the Debian package"
  local tool
  for tool in dpkg-deb:dpkg dpkg-shlibdeps:dpkg-dev file:file; do
    command -v "${tool%%:*}" >/dev/null ||
      fail "${tool%%:*} is missing; install the Debian package '${tool#*:}' (scripts/install-deps)"
  done

  begin "cpack -G DEB"
  expect_ok "$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/deb"
  local debs=("$tmp"/deb/aplnav_*.deb)
  [[ ${#debs[@]} -eq 1 && -f ${debs[0]} ]] || fail "expected one aplnav_*.deb in $tmp/deb; cpack said:"$'\n'"$out"
  local deb=${debs[0]}

  begin "the package lists usr/bin/aplnav and the default world"
  expect_ok dpkg-deb -c "$deb"
  expect_output "./usr/bin/aplnav"
  expect_output "./usr/share/aplnav/worlds/facility/world.yaml"
  expect_output "./usr/share/aplnav/study/web/index.html"
  expect_output "./usr/share/aplnav/models/diffdrive/urdf/diffdrive.urdf"

  begin "the package depends on the libraries dpkg-shlibdeps found"
  expect_ok dpkg-deb -f "$deb" Package Depends Maintainer Description
  expect_output "Package: aplnav"
  expect_output "libc6"
  expect_output "libmujoco"
  expect_output "libssl3"

  begin "world check of the extracted package"
  expect_ok dpkg-deb -x "$deb" "$tmp/x"
  expect_ok "$tmp/x/usr/bin/aplnav" world check
  check_world_from "$tmp/x/usr"
}

case $mode in
  prefix) prefix_mode ;;
  deb) deb_mode ;;
  *) fail "unknown mode '$mode' (prefix or deb)" ;;
esac
echo "== passed"
