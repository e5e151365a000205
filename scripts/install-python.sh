#!/usr/bin/env bash
# Installs the kincal Python package built in BUILD (default: build) so that `python3 -c "import
# kincal"` works in a fresh shell, without PYTHONPATH:
#
#   scripts/install-python.sh            # after cmake --build build
#   scripts/install-python.sh build-test
#
# 1. The package goes into the site packages of the interpreter it was built for
#    (Python3_EXECUTABLE of the build, an interpreter with numpy: by default Debian's
#    /usr/bin/python3 with python3-numpy), i.e. KINCAL_PYTHON_INSTALL_DIR, normally
#    /usr/local/lib/python3.X/dist-packages.
# 2. When the `python3` a login shell finds is another interpreter (pyenv, a venv) of the same
#    ABI that cannot import kincal, a file kincal.pth is written into its site packages. It adds
#    the folder of step 1 and, only when that interpreter has no numpy of its own, the folder of
#    the build interpreter's numpy (Debian's /usr/lib/python3/dist-packages) to the END of its
#    sys.path: its own packages keep precedence. Remove that file to undo this step.
# 3. The import is checked in a login shell and in a clean environment (env -i).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
cache="$build/CMakeCache.txt"
value() { sed -n "s/^$1:[A-Z]*=//p" "$cache" | head -1; }
[ -f "$cache" ] || { echo "kincal: $cache not found; configure and build first" >&2; exit 2; }
if [ "$(value KINCAL_BUILD_PYTHON)" != ON ]; then
  echo "kincal: the Python module is not configured in $build (KINCAL_BUILD_PYTHON is off)" >&2
  exit 2
fi
python="$(value Python3_EXECUTABLE)"
site="$(value KINCAL_PYTHON_INSTALL_DIR)"

cmake --install "$build" --component python
echo "kincal: Python package installed into $site/kincal for $python"

# The interpreter a fresh login shell calls python3 (HOME kept: pyenv is set up from it).
login_python="$(env -i HOME="$HOME" bash -lc 'command -v python3' 2>/dev/null | tail -1 || true)"
seen=""
for candidate in "$login_python" "$(command -v python3 || true)"; do
  [ -n "$candidate" ] && [ "$candidate" != "$seen" ] || continue
  seen="$candidate"
  target="$("$candidate" -c "import sysconfig; print(sysconfig.get_path('purelib'))")"
  # A kincal.pth of an earlier install is replaced: what the interpreter has of its own decides.
  rm -f "$target/kincal.pth"
  if "$candidate" -c "import kincal" >/dev/null 2>&1; then continue; fi
  ours="$("$python" -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")"
  theirs="$("$candidate" -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")"
  if [ "$ours" != "$theirs" ]; then
    echo "kincal: warning: $candidate ($theirs) cannot load a module built for $python ($ours);" \
         "use $python, or configure with -DPython3_EXECUTABLE=$candidate (it needs numpy)" >&2
    continue
  fi
  {
    echo "# kincal: written by scripts/install-python.sh; the kincal package, built for $python"
    echo "$site"
    if ! "$candidate" -c "import numpy" >/dev/null 2>&1; then
      echo "# numpy (and pytest, matplotlib) of $python, which this interpreter lacks"
      "$python" -c "import numpy, os; print(os.path.dirname(os.path.dirname(numpy.__file__)))"
    fi
  } > "$target/kincal.pth"
  echo "kincal: $candidate finds kincal through $target/kincal.pth"
done

status=0
for shell in "bash -lc" "env -i HOME=$HOME bash -lc" "env -i bash -lc"; do
  if out="$($shell 'cd / && python3 -c "import kincal, numpy; print(kincal.__file__)"' 2>/dev/null | tail -1)" &&
     [ -n "$out" ]; then
    echo "kincal: $shell python3: import kincal: $out"
  else
    echo "kincal: error: $shell python3 cannot import kincal" >&2
    status=1
  fi
done
exit $status
