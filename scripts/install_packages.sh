# Sourced by scripts/setup.sh, sanitizer_tests.sh and fuzz.sh: `install_packages WHO PACKAGE...` installs the Debian
# packages of the list that are not installed yet (apt-get as root, or through sudo), saying which on stderr, and
# leaves the installed ones alone.
install_packages() {
  local who=$1
  shift
  local missing=() p sudo=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "$who: installing ${#missing[@]} missing packages: ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}
