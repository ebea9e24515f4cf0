#!/usr/bin/env bash
# The report in a real headless browser (Debian's chromium): the page loads without console
# errors, every figure renders, every number shown equals results.json. Then the same check
# on a page with three planted faults must fail on each, so a blind check cannot pass.
# Usage: browser_report.sh HELPER WORKDIR [RUN_DIR]; with RUN_DIR, only the report of that
# finished `orosim run` (RUN_DIR/report.html against RUN_DIR/results.json). Exit 77 (CTest SKIP_RETURN_CODE) only when
# OROSIM_NO_BROWSER=1; a missing chromium is a failure (scripts/install-deps installs it).
set -uo pipefail
helper=$1
work=$2
if [ "${OROSIM_NO_BROWSER:-}" = 1 ]; then
  echo "SKIPPED: OROSIM_NO_BROWSER=1 (the report is not opened in a browser)"
  exit 77
fi
chromium=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chromium" ]; then
  echo "FAIL: no chromium on PATH; scripts/install-deps installs Debian's chromium (set OROSIM_NO_BROWSER=1 to skip this test)"
  exit 1
fi
rm -rf "$work"
mkdir -p "$work/good" "$work/tampered"
"$helper" write "$work/good" || exit 1
"$helper" write "$work/tampered" --tamper || exit 1

# open PAGE OUT: chromium's dumped DOM in OUT.dom, its log in OUT.err
open_page() {
  local page=$1 out=$2
  HOME="$work" timeout 60 "$chromium" --headless --no-sandbox --disable-gpu --enable-logging=stderr --v=0 \
    --virtual-time-budget=5000 --no-first-run --user-data-dir="$work/profile-$(basename "$out")" \
    --dump-dom "file://$page" >"$out.dom" 2>"$out.err"
  local rc=$?
  if [ $rc -ne 0 ]; then
    echo "FAIL: chromium exited with $rc on $page (124: the 60 s timeout); its log:"
    tail -20 "$out.err"
    return 1
  fi
}

if [ $# -ge 3 ]; then  # a real run's report
  run=$3
  mkdir -p "$work/real"
  open_page "$run/report.html" "$work/real/report" || exit 1
  "$helper" check "$run/results.json" "$run/report.html" "$work/real/report.dom" "$work/real/report.err" || exit 1
  echo "browser_report: $run/report.html passed"
  exit 0
fi

status=0
for page in report compare; do
  json=results.json
  [ $page = compare ] && json=compare.json
  open_page "$work/good/$page.html" "$work/good/$page" || { status=1; continue; }
  "$helper" check "$work/good/$json" "$work/good/$page.html" "$work/good/$page.dom" "$work/good/$page.err" || status=1
done

# The negative case: each planted fault must be reported.
if open_page "$work/tampered/report.html" "$work/tampered/report"; then
  "$helper" check "$work/tampered/results.json" "$work/tampered/report.html" "$work/tampered/report.dom" \
    "$work/tampered/report.err" >"$work/tampered/check.txt"
  rc=$?
  if [ $rc -ne 1 ]; then
    echo "FAIL: the check passed (or broke: $rc) on the tampered page"
    status=1
  fi
  for expect in "console: .*Uncaught TypeError" "figures: figure [0-9]*: data-render=failed" \
                "numbers: tracking.tongue_mean_mm: shows '7.77'"; do
    if ! grep -q "^FAIL $expect" "$work/tampered/check.txt"; then
      echo "FAIL: the planted fault '$expect' went unnoticed; the check said:"
      cat "$work/tampered/check.txt"
      status=1
    fi
  done
  [ $status -eq 0 ] && echo "ok: the three planted faults were each reported"
else
  status=1
fi
[ $status -eq 0 ] && echo "browser_report: passed"
exit $status
