# Shell functions that read a CLI11 --help text (palpactl, palpad, palpa-sim): its subcommands and
# its options, one a line, sorted. Sourced by completion_test.sh and man_test.sh.

# The names under "Subcommands:".
help_subcommands() {
  awk '/^Subcommands:/ {on = 1; next} /^[^ ]/ {on = 0} on && NF {print $1}' | sort -u
}

# Every option name under "Options:" ("-o,--output TEXT ..." gives -o and --output).
help_options() {
  awk '/^Options:/ {on = 1; next} /^[^ ]/ {on = 0} on && $1 ~ /^-/ {print $1}' | tr ',' '\n' |
    grep -E '^-' | sort -u
}

# Fails (1) with both lists when the two sorted lists differ; $1 says what is compared.
same_lists() {
  local what="$1" expected="$2" got="$3"
  if [ "$expected" != "$got" ]; then
    echo "FAIL: $what"
    echo "  --help: $(echo "$expected" | tr '\n' ' ')"
    echo "  got:    $(echo "$got" | tr '\n' ' ')"
    diff <(echo "$expected") <(echo "$got") | sed 's/^/  /'
    return 1
  fi
  return 0
}
