#!/bin/sh
# install.relocatable (tests/CMakeLists.txt): usage install-test.sh BUILD_DIR SOURCE_DIR.
# Installs into a temporary prefix, moves the prefix, and runs the installed strata from an
# unrelated directory: `mc -o` and `study` must find their scripts beside the binary. The binary
# must hold no path of the source or build tree (what broke them when the clone moved).
set -eu
build=$1
source=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
mv "$tmp/prefix" "$tmp/moved"
strata="$tmp/moved/bin/strata"
# Debug information names the source files on purpose (the sanitizer build's line numbers): the
# paths that must be absent are those the program itself holds, so grep a copy without it.
# strata-view (the viewer strata execs from beside itself) and the Python module, where built,
# are installed too.
module=$(find "$tmp/moved/lib" -name '_core*.so' 2>/dev/null | head -n 1)
for file in "$strata" "$tmp/moved/bin/strata-view" ${module:+"$module"}; do
  [ -e "$file" ] || continue
  objcopy --strip-debug "$file" "$tmp/stripped"
  for tree in "$source" "$build"; do
    if grep -qF "$(realpath "$tree")" "$tmp/stripped"; then
      echo "install-test: the installed $file holds the path $tree" >&2
      exit 1
    fi
  done
done
mkdir "$tmp/work"
cd "$tmp/work"
"$strata" mc dice --samples 2000 -o "dice plot.png" >/dev/null
test -s "dice plot.png"
"$strata" study cornell-box --size 8 --spp 1 --seeds 1 --reference-spp 4 --vary integrator=mis \
  -o study >/dev/null 2>&1
test -s study/report.md
test -s study/index.html
test -s "$tmp/moved/share/doc/strata/README.md"
test -s "$tmp/moved/share/man/man1/strata.1"
test -s "$tmp/moved/share/bash-completion/completions/strata"
test -s "$tmp/moved/share/zsh/site-functions/_strata"
# The Python module, where it was built: Debian's python3 imports it from the prefix's
# dist-packages, and strata.study finds the report script in the moved prefix.
if [ -n "$module" ]; then
  PYTHONPATH=$(dirname "$(dirname "$module")") /usr/bin/python3 -c "
import strata
assert strata.render('cornell-box', size=8, spp=1).spp == 1
strata.study('cornell-box', 'py-study', size=8, spp=[1], seeds=1, reference_spp=4,
             vary=['integrator=mis'])" >/dev/null 2>&1
  test -s py-study/report.md
fi
echo "install-test: installed, moved, ran mc -o and study${module:+, and the Python module}"
