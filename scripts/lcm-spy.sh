#!/usr/bin/env bash
# Builds asv_types.jar (lcm-gen --java + javac) and starts lcm-spy with it, so lcm-spy decodes our
# messages. Debian's /usr/bin/lcm-spy passes -Xincgc, which Java 17 refuses: run the class directly.
#   scripts/lcm-spy.sh [--lcm-url URL]      (headless: xvfb-run scripts/lcm-spy.sh ...)
#   scripts/lcm-spy.sh --jar-only           (just build the jar; prints its path)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh" >/dev/null   # installs liblcm-java, libjchart2d-java and a JDK too
cmake --build "$build" --target asv_lcm_java >&2
jar="$build/asv_types.jar"
if [ "${1:-}" = "--jar-only" ]; then
  echo "$jar"
  exit 0
fi
exec java -cp "/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$jar" lcm.spy.Spy "$@"
