# Sourced by build.sh and test.sh: creates .venv with the Python packages the
# project needs (tests/python/requirements.txt) and points bindgen at the
# libclang that the `libclang` wheel ships, so nothing has to be installed by hand.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
REQ="$ROOT/tests/python/requirements.txt"
if [ ! -x "$VENV/bin/python" ]; then
  echo "==> creating $VENV"
  python3 -m venv "$VENV"
fi
# pip_install_once REQUIREMENTS STAMP WHAT: installs REQUIREMENTS into the venv, only when
# the file changed since the hash in STAMP was written.
pip_install_once() {
  local want
  want="$(sha256sum "$1" | cut -d' ' -f1)"
  if [ ! -f "$2" ] || [ "$(cat "$2")" != "$want" ]; then
    echo "==> installing $3 into $VENV"
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$1"
    echo "$want" > "$2"
  fi
}
pip_install_once "$REQ" "$VENV/.requirements.sha256" "Python packages"
export PATH="$VENV/bin:$PATH"
CLANG_DIR="$("$VENV/bin/python" -c 'import clang, os; print(os.path.join(os.path.dirname(clang.__file__), "native"))')"
export LIBCLANG_PATH="${LIBCLANG_PATH:-$CLANG_DIR}"
# The wheel lacks clang's own headers (stddef.h); gcc's serve.
export BINDGEN_EXTRA_CLANG_ARGS="${BINDGEN_EXTRA_CLANG_ARGS:--I$(gcc -print-file-name=include)}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
cd "$ROOT"
