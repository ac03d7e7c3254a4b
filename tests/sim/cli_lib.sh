# Shared by the sim command-line tests (sourced; needs $msfam, $dir and $fail set).
# expect_usage_error WHAT ARGS...: `msfam ARGS...` must exit 2 with exactly one line on
# stderr; otherwise the failure is printed and fail=1.
expect_usage_error() {
  local what="$1"; shift
  "$msfam" "$@" >"$dir/out" 2>"$dir/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$dir/err")
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ]; then
    echo "FAIL $what: exit $rc, $lines stderr lines"; cat "$dir/err"; fail=1
  else
    echo "ok   $what: $(cat "$dir/err")"
  fi
}
