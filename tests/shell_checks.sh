# Sourced by the shell tests: a scratch folder ($work, removed at exit),
# PASS/FAIL lines that count, and finish, which prints the counts and
# fails the test if any check failed.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
pass() { echo "PASS $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1"; failed=$((failed + 1)); }
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
