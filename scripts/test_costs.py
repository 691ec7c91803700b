#!/usr/bin/python3
"""CPU seconds of each test, measured one at a time (the figures scripts/test_split.sh quotes).

    scripts/test_costs.py BUILD_DIR [ctest selection arguments: -R RE, -E RE, -L L, -LE L]

Runs, one after another, every test that `ctest --show-only=json-v1` selects in BUILD_DIR, with
the test's own command and working directory, and prints each test's CPU time (user + sys of the
test and all its children, from wait4's rusage) and wall time, the heaviest first, then the sum.
One test at a time, so the figures are not one test's threads competing with another's.

Debian's /usr/bin/python3 on purpose: a pyenv or virtualenv interpreter puts its own prefix in
the tests' environment, and Blender's Python then misses Debian's numpy.
Environment: ILP_CHILD_LD_PRELOAD is passed to the tests as LD_PRELOAD (this interpreter itself
must not load the sanitizer runtime); everything else (LD_LIBRARY_PATH, ILP_TEST_CLI, ...) is
inherited as ctest would pass it.
"""
import json
import os
import subprocess
import sys
import time


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    build = sys.argv[1]
    listing = subprocess.run(["ctest", "--show-only=json-v1", *sys.argv[2:]], cwd=build,
                             check=True, capture_output=True, text=True).stdout
    tests = json.loads(listing)["tests"]
    env = dict(os.environ)
    preload = env.pop("ILP_CHILD_LD_PRELOAD", "")
    if preload:
        env["LD_PRELOAD"] = preload
    rows = []
    for t in tests:
        if "command" not in t:
            continue  # a test whose executable was not built: ctest reports it, not us
        props = {p["name"]: p["value"] for p in t.get("properties", [])}
        cwd = props.get("WORKING_DIRECTORY", build)
        test_env = dict(env)
        for kv in props.get("ENVIRONMENT", []):
            k, _, v = kv.partition("=")
            test_env[k] = v
        start = time.monotonic()
        proc = subprocess.Popen(t["command"], cwd=cwd, env=test_env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.monotonic() - start
        cpu = usage.ru_utime + usage.ru_stime
        code = os.waitstatus_to_exitcode(status)
        rows.append((cpu, wall, code, t["name"]))
    rows.sort(reverse=True)
    for cpu, wall, code, name in rows:
        flag = "" if code == 0 else f"  [exit {code}]"
        print(f"{cpu:8.2f} {wall:8.2f}  {name}{flag}")
    print(f"{sum(r[0] for r in rows):8.2f} {sum(r[1] for r in rows):8.2f}  "
          f"total CPU / wall s, {len(rows)} tests, {sum(r[2] != 0 for r in rows)} failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
