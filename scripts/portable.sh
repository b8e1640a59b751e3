# Sourced by build.sh and test.sh (after env.sh), or on its own:
#   source scripts/portable.sh          # tools for `fmu-build --platforms linux64,win64`
#   source scripts/portable.sh --test   # ... and wine64 for the win64 smoke test
# Installs what the portable FMU binaries need, only what is missing (fast when
# everything is there):
# - Debian packages (apt-get, as root or through sudo -n): rustc-web, cargo-web and
#   rust-web-src >= 1.96 (std for x86_64-pc-windows-gnu is built from source with
#   -Zbuild-std) and gcc-mingw-w64-x86-64 (the linker); with --test, wine64;
# - PyPI packages into .venv (scripts/portable-requirements.txt): cargo-zigbuild
#   and ziglang, which link the linux64 library against glibc 2.17.
# Exports FMU_PLATFORMS (linux64,win64) and FMU_BUILD_WIN64_TOOLCHAIN (/usr/bin,
# Debian's cargo and rustc; fmu-build reads it). QUALITYRAIL_PORTABLE=0 skips
# everything and leaves FMU_PLATFORMS empty (native build only).
if [ -z "${ROOT:-}" ] || [ -z "${VENV:-}" ]; then
  source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
fi
FMU_PLATFORMS=""
if [ "${QUALITYRAIL_PORTABLE:-1}" != 0 ]; then
  _portable_pkgs=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64)
  [ "${1:-}" = "--test" ] && _portable_pkgs+=(wine64)
  _portable_missing=()
  for _p in "${_portable_pkgs[@]}"; do
    _v="$(dpkg-query -W -f='${Status} ${Version}' "$_p" 2>/dev/null || true)"
    case "$_v" in
      "install ok installed "*)
        # The rust-web packages must be 1.96 or newer (bookworm's point release has 1.85).
        case "$_p" in rustc-web|cargo-web|rust-web-src)
          dpkg --compare-versions "${_v##* }" ge 1.96 || _portable_missing+=("$_p") ;;
        esac ;;
      *) _portable_missing+=("$_p") ;;
    esac
  done
  if [ "${#_portable_missing[@]}" -gt 0 ]; then
    echo "==> installing Debian packages: ${_portable_missing[*]}"
    if [ "$(id -u)" = 0 ]; then _sudo=(); elif command -v sudo > /dev/null; then _sudo=(sudo -n); else
      echo "error: need root for: apt-get install ${_portable_missing[*]}" >&2; return 1 2>/dev/null || exit 1
    fi
    # --no-remove: rustc-web conflicts with Debian's rustc package; never remove it silently.
    "${_sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${_sudo[@]}" apt-get install -y -qq --no-install-recommends --no-remove \
      "${_portable_missing[@]}" > /dev/null
  fi
  pip_install_once "$ROOT/scripts/portable-requirements.txt" "$VENV/.portable-requirements.sha256" "cargo-zigbuild and ziglang"
  export FMU_BUILD_WIN64_TOOLCHAIN="${FMU_BUILD_WIN64_TOOLCHAIN:-/usr/bin}"
  FMU_PLATFORMS="linux64,win64"
  unset _p _v _sudo _portable_pkgs _portable_missing
fi
export FMU_PLATFORMS
