# Sourced first by the tests/tools/test_*.sh scripts (argument 1: the msfam binary):
# msfam, here (tests/tools), root (the source tree), dir (a temporary folder removed on
# exit), py (Debian's python3, which has numpy, h5py, matplotlib, gsd, networkx).
set -u
msfam="$1"
here="$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
py=/usr/bin/python3
