#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Every README code block that calls build/bin/asv runs, as written, in a directory laid out like a
# clone after scripts/main.sh (build/bin/asv, config/, data/), each command exiting 0; so do
# docs/quickstart.md's, one after another in one shell as a reader types them (a later block uses
# an earlier one's variables and files), but for those that call scripts/ (set-up, namespaces).
# Usage: readme_commands_test.sh ASV_EXE SOURCE_DIR
set -euo pipefail
exe="$(realpath "$1")"
src="$(realpath "$2")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/build/bin"
ln -s "$exe" "$work/build/bin/asv"
ln -s "$src/config" "$work/config"
ln -s "$src/data" "$work/data"
# The code blocks of README.md that name build/bin/asv, each as one script.
python3 - "$src/README.md" "$work" <<'PY'
import re, sys, pathlib
text = pathlib.Path(sys.argv[1]).read_text(encoding="utf-8")
blocks = [b for b in re.findall(r"^```(?:sh|bash)?\n(.*?)^```", text, flags=re.M | re.S) if "build/bin/asv" in b]
for i, b in enumerate(blocks):
    pathlib.Path(sys.argv[2], f"block{i}.sh").write_text("set -euo pipefail\n" + b, encoding="utf-8")
print(f"{len(blocks)} README block(s) with build/bin/asv")
if not blocks:
    sys.exit("README.md: no code block calls build/bin/asv")
quick = pathlib.Path(sys.argv[1]).parent / "docs" / "quickstart.md"
steps = [b for b in re.findall(r"^```(?:sh|bash)?\n(.*?)^```", quick.read_text(encoding="utf-8"), flags=re.M | re.S)
         if "build/bin/asv" in b and "scripts/" not in b]
pathlib.Path(sys.argv[2], "quickstart.sh").write_text("set -euo pipefail\n" + "\n".join(steps), encoding="utf-8")
print(f"{len(steps)} docs/quickstart.md block(s) with build/bin/asv")
PY
cd "$work"
status=0
for b in block*.sh quickstart.sh; do
  while IFS= read -r line; do
    case "$line" in build/bin/asv*) echo "+ $line" ;; esac
  done < "$b"
  if ! bash "$b" > "$b.out" 2>&1; then
    echo "FAILED: $b"; tail -20 "$b.out"; status=1
  fi
done
[ "$status" = 0 ] && echo "every README command ran"
exit "$status"
