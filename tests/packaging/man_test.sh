#!/usr/bin/env bash
# The man pages' sources (packaging/man/*.scd) name every option of their program's --help, and
# palpactl(1) every verb, subverb and verb option: a page cannot silently fall behind the program.
# With scdoc installed, each page also converts, and man renders it without a warning.
#   man_test.sh MAN_DIR PALPAD PALPACTL PALPA_SIM
set -uo pipefail
man_dir="$1"
palpad="$2"
palpactl="$3"
palpa_sim="$4"
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/help_options.sh"
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# The page $1 names $2 in bold (*--config*, *model train*), alone or opening a bold phrase.
names() {
  grep -Fq -- "*$2*" "$man_dir/$1" || grep -Eq -- "\\*$2[ *|]" "$man_dir/$1"
}

check_options() {
  local page="$1" what="$2"
  shift 2
  local help
  help="$("$@" --help)" || {
    fail "$what --help"
    return
  }
  for option in $(help_options <<<"$help"); do
    names "$page" "$option" || fail "$page does not name $what's option $option"
  done
}

check_options palpad.8.scd palpad "$palpad"
check_options palpa-sim.1.scd palpa-sim "$palpa_sim"
check_options palpactl.1.scd palpactl "$palpactl"
for verb in $("$palpactl" --help | help_subcommands); do
  names palpactl.1.scd "$verb" || fail "palpactl.1.scd does not name the command $verb"
  check_options palpactl.1.scd "palpactl $verb" "$palpactl" "$verb"
  for sub in $("$palpactl" "$verb" --help | help_subcommands); do
    names palpactl.1.scd "$verb $sub" || fail "palpactl.1.scd does not name the command $verb $sub"
    check_options palpactl.1.scd "palpactl $verb $sub" "$palpactl" "$verb" "$sub"
  done
done
for page in palpad.8.scd palpactl.1.scd palpa-sim.1.scd; do
  for section in NAME SYNOPSIS DESCRIPTION OPTIONS "EXIT STATUS" FILES "SEE ALSO"; do
    grep -Eq "^# ($section|GLOBAL $section)\$" "$man_dir/$page" || fail "$page has no $section section"
  done
done
grep -q '^# SIGNALS$' "$man_dir/palpad.8.scd" || fail "palpad.8.scd has no SIGNALS section"
for signal in SIGHUP SIGTERM; do
  grep -Fq "*$signal*" "$man_dir/palpad.8.scd" || fail "palpad.8.scd does not describe $signal"
done

if command -v scdoc >/dev/null; then
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  for page in palpad.8.scd palpactl.1.scd palpa-sim.1.scd; do
    if ! scdoc <"$man_dir/$page" >"$tmp/${page%.scd}"; then
      fail "scdoc $page"
      continue
    fi
    warnings="$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -E UTF-8 -l "$tmp/${page%.scd}" 2>&1 >/dev/null)"
    [ -z "$warnings" ] || fail "man warns on $page: $warnings"
  done
else
  fail "scdoc not installed (Debian package scdoc, tools/packages.txt): the pages were not converted"
fi

if ((failures)); then
  echo "man_test: $failures failure(s)"
  exit 1
fi
echo "man_test: palpad(8), palpactl(1), palpa-sim(1) name every option and command of --help"
