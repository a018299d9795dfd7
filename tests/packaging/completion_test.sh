#!/usr/bin/env bash
# palpactl's hand-written completions (packaging/completions/) against palpactl's own --help: the
# bash completion is loaded in a bash session and asked to complete words — `palpactl ` gives
# exactly the verbs of `palpactl --help`, `palpactl model ` the subverbs of `palpactl model --help`,
# `palpactl VERB -` exactly that verb's options —, then option values (--method, --phases, a trace
# file). The zsh completion must parse (zsh -n) and name every verb, subverb and option.
#   completion_test.sh PALPACTL COMPLETIONS_DIR
set -uo pipefail
palpactl="$1"
dir="$2"
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/help_options.sh"
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

bash -n "$dir/palpactl.bash" || fail "palpactl.bash: bash -n"
# shellcheck source=/dev/null
source "$dir/palpactl.bash"
complete -p palpactl >/dev/null 2>&1 || fail "palpactl.bash registers no completion for palpactl"

# The completions of the command line "$1" (its last word is the one completed), one a line.
complete_line() {
  local line="$1"
  read -r -a COMP_WORDS <<<"$line"
  [[ "$line" == *" " ]] && COMP_WORDS+=("")
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  COMP_LINE="$line"
  COMP_POINT=${#line}
  COMPREPLY=()
  _palpactl palpactl "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD - 1]}"
  printf '%s\n' "${COMPREPLY[@]}" | sed '/^$/d' | sort -u
}

top_help="$("$palpactl" --help)" || fail "palpactl --help"
verbs="$(help_subcommands <<<"$top_help")"
[ -n "$verbs" ] || fail "palpactl --help lists no subcommands"
same_lists "bash: 'palpactl ' completes the verbs" "$verbs" "$(complete_line "palpactl ")" ||
  failures=$((failures + 1))
same_lists "bash: 'palpactl -' completes the global options" "$(help_options <<<"$top_help")" \
  "$(complete_line "palpactl -")" || failures=$((failures + 1))
# A verb after --socket's value is still the verb.
same_lists "bash: 'palpactl --socket S ex' completes explore and export" "$(printf 'explore\nexport')" \
  "$(complete_line "palpactl --socket /tmp/p.sock ex")" || failures=$((failures + 1))

zsh_file="$dir/_palpactl"
# An option or verb is named in _palpactl as 'VERB:…', '--opt[…', '{-h,--help}', '(…)--opt[…'.
zsh_names() {
  grep -Eq -- "(^|['{,)])$1(\\[|,|\\}|:)" "$zsh_file"
}

for verb in $verbs; do
  zsh_names "$verb" || fail "zsh: _palpactl does not name the verb $verb"
  help="$("$palpactl" "$verb" --help)" || fail "palpactl $verb --help"
  same_lists "bash: 'palpactl $verb -' completes its options" "$(help_options <<<"$help")" \
    "$(complete_line "palpactl $verb -")" || failures=$((failures + 1))
  for option in $(help_options <<<"$help"); do
    zsh_names "$option" || fail "zsh: _palpactl does not name $verb's option $option"
  done
  subs="$(help_subcommands <<<"$help")"
  [ -n "$subs" ] || continue
  same_lists "bash: 'palpactl $verb ' completes its subverbs" "$subs" \
    "$(complete_line "palpactl $verb ")" || failures=$((failures + 1))
  for sub in $subs; do
    zsh_names "$sub" || fail "zsh: _palpactl does not name $verb's subverb $sub"
    sub_help="$("$palpactl" "$verb" "$sub" --help)" || fail "palpactl $verb $sub --help"
    same_lists "bash: 'palpactl $verb $sub -' completes its options" \
      "$(help_options <<<"$sub_help")" "$(complete_line "palpactl $verb $sub -")" ||
      failures=$((failures + 1))
    for option in $(help_options <<<"$sub_help"); do
      zsh_names "$option" || fail "zsh: _palpactl does not name $verb $sub's option $option"
    done
  done
done

# Option values and file arguments.
same_lists "bash: --method values" "$(printf 'palpa\nthesis')" \
  "$(complete_line "palpactl estimate --method ")" || failures=$((failures + 1))
same_lists "bash: --phases after a comma" "contact,rotate" \
  "$(complete_line "palpactl explore --phases contact,ro")" || failures=$((failures + 1))
same_lists "bash: 'palpactl explore --ph' completes --phases" "--phases" \
  "$(complete_line "palpactl explore --ph")" || failures=$((failures + 1))
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
touch "$tmp/run12.jsonl" "$tmp/run13.jsonl"
mkdir "$tmp/traces"
same_lists "bash: estimate completes trace files" "$(printf '%s\n' "$tmp/run12.jsonl" "$tmp/run13.jsonl")" \
  "$(complete_line "palpactl estimate $tmp/run1")" || failures=$((failures + 1))
same_lists "bash: --traces completes folders" "$tmp/traces" \
  "$(complete_line "palpactl model train --traces $tmp/")" || failures=$((failures + 1))

if command -v zsh >/dev/null; then
  zsh -n "$zsh_file" || fail "zsh -n _palpactl"
  # Loaded by compinit from its folder, the file defines the completion function.
  zsh -f -c "fpath=('$dir' \$fpath); autoload -Uz compinit; compinit -u -D; autoload -Uz _palpactl;
    [[ \${_comps[palpactl]} == _palpactl ]]" || fail "zsh: compinit does not bind _palpactl to palpactl"
else
  fail "zsh not installed (Debian package zsh, tools/packages.txt): _palpactl not checked"
fi

if ((failures)); then
  echo "completion_test: $failures failure(s)"
  exit 1
fi
echo "completion_test: bash and zsh completions match palpactl --help ($(echo "$verbs" | wc -l) verbs)"
