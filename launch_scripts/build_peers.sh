#!/usr/bin/env bash
# Builds the native ROS 2 stand-in peers of the tests into target/peers/: a Cyclone DDS 0.10 C
# peer (types from idlc) and a Fast DDS 2.9 C++ peer (types from fastddsgen), both on the IDL
# that `interactive_inference idl` prints from msg/. Needs Debian's cyclonedds-dev,
# cyclonedds-tools, libfastrtps-dev and fastddsgen (.ci/run installs them) and the release
# build. Builds nothing outside target/peers/.
set -euo pipefail
cd "$(dirname "$0")/.."
src=tests/peers/native
out=target/peers
for tool in idlc fastddsgen gcc g++; do
  command -v "$tool" >/dev/null || { echo "build_peers: $tool not found (apt-get install cyclonedds-tools fastddsgen gcc g++)" >&2; exit 1; }
done
[ -x target/release/interactive_inference ] || { echo "build_peers: build the project first (cargo build --release)" >&2; exit 1; }
mkdir -p "$out/cyclone" "$out/fastdds"
target/release/interactive_inference idl > "$out/interface.idl"
cp "$out/interface.idl" "$out/cyclone/interface.idl"
cp "$out/interface.idl" "$out/fastdds/interface.idl"
# Their notes (the IDL sets no extensibility: final, as ROS 2 uses) go to logs beside the code.
(cd "$out/cyclone" && idlc interface.idl 2> idlc.log) || { cat "$out/cyclone/idlc.log" >&2; exit 1; }
(cd "$out/fastdds" && fastddsgen -replace -d . interface.idl > fastddsgen.log 2>&1) || { cat "$out/fastdds/fastddsgen.log" >&2; exit 1; }
gcc -O1 -Wall -Werror -I"$out/cyclone" -I"$src" -o "$out/cyclone_peer" \
  "$src/cyclone_peer.c" "$src/peer_common.c" "$out/cyclone/interface.c" -lddsc -lm
gcc -O1 -Wall -Werror -I"$src" -c -o "$out/fastdds/peer_common.o" "$src/peer_common.c"
g++ -std=c++17 -O1 -Wall -I"$out/fastdds" -I"$src" -o "$out/fastdds_peer" "$src/fastdds_peer.cpp" \
  "$out/fastdds/interface.cxx" "$out/fastdds/interfacePubSubTypes.cxx" "$out/fastdds/peer_common.o" \
  -lfastrtps -lfastcdr
echo "peers built: $out/cyclone_peer $out/fastdds_peer"
