#!/usr/bin/env python3
"""The engine's instruction-count guard: a noisy machine cannot fool it.

Each of the engine's speed cases (`hydroservo_sim::speed::cases`: the critical x0, the
limit cycle, RK4 steps, the exact run) is run once by the example `instructions` of
hydroservo-sim, built in release, under valgrind's callgrind. Counted are the
instructions executed inside the example's `measured` function (the case's run, not the
program's start or the case's set-up), in the project's own binary: calls into the
system's C and maths libraries (libc's memcpy and malloc, libm's hypot, sin, ...) are
left out, since the machine's processor chooses among their implementations and their
counts differ from one machine to another. The calls into them are counted instead, as a
measure of their own (`NAME [system calls]`): a loss that moves work into them (one more
sine a step) is seen that way.

The counts are compared with the baseline recorded in the repository
(crates/hydroservo-sim/benches/instructions.baseline): a case that rises by more than
5 % fails. A case that falls by more than 5 % passes with a note to record a new
baseline, so that the guard keeps the speed won.

    python3 scripts/instructions.py             check against the baseline
    python3 scripts/instructions.py --record    record a new baseline (say why in the commit)
    python3 scripts/instructions.py --self-test the comparison and the parser on made-up data

It prints a line per case as the Rust tests do and ends with cargo's summary line, which
scripts/test.sh counts.
"""

import os
import platform
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASELINE = os.path.join(ROOT, "crates", "hydroservo-sim", "benches", "instructions.baseline")
TARGET = os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target")
EXAMPLE = os.path.join(TARGET, "release", "examples", "instructions")
# A rise beyond this fraction fails.
TOLERANCE = 0.05
# The calls into the system's libraries are few (tens to thousands): a rise of this many
# more passes whatever the fraction (one allocation more is not a loss of speed).
CALLS_SLACK = 16
# Objects whose instructions are not counted: the system's libraries and the loader.
SYSTEM = re.compile(r"\[(/usr)?/lib[^\]]*\]$")


def is_system(obj):
    """Whether an object (a path) is one of the system's libraries or the loader."""
    return obj is not None and (obj.startswith("/usr/lib") or obj.startswith("/lib"))


def system_calls(callgrind_out):
    """How many calls the project's binary made into the system's libraries (libm's hypot
    or sin, libc's memcpy): their count does not depend on the machine, though the
    instructions behind each call do, so a loss that moves work into them (a sine more
    a step) is still seen. Read from callgrind's own output file (`ob=`, `cob=` and
    `calls=` lines, names compressed as `(id) name` the first time and `(id)` after)."""
    names = {}
    ob = cob = None
    calls = 0
    for line in callgrind_out.splitlines():
        key, _, value = line.partition("=")
        if key in ("ob", "cob"):
            m = re.match(r"\((\d+)\)\s*(.*)$", value)
            if m:
                if m.group(2):
                    names[m.group(1)] = m.group(2).strip()
                name = names.get(m.group(1))
            else:
                name = value.strip()
            if key == "ob":
                ob, cob = name, None
            else:
                cob = name
        elif key == "fn":
            cob = None
        elif key == "calls":
            target = cob if cob is not None else ob
            if not is_system(ob) and is_system(target):
                calls += int(value.split()[0])
            cob = None
    return calls


def own_instructions(annotated):
    """The instructions of the project's binary in callgrind_annotate's output (its
    per-function table, exclusive counts): the total less the functions of system
    objects."""
    total = None
    system = 0
    for line in annotated.splitlines():
        m = re.match(r"^\s*([\d,]+)\s+(\([^)]*\)\s+)?(.*)$", line)
        if not m:
            continue
        count = int(m.group(1).replace(",", ""))
        rest = m.group(3).strip()
        if rest.startswith("PROGRAM TOTALS"):
            total = count
        elif SYSTEM.search(rest):
            system += count
    if total is None:
        raise ValueError("no PROGRAM TOTALS line in callgrind_annotate's output")
    return total - system


def compare(baseline, counts, tolerance=TOLERANCE):
    """Per measure (name, count, baseline or None, verdict): 'ok', 'faster' (below the
    baseline by more than the tolerance), 'slower' (above it: fails), 'new' (no
    baseline: fails) or 'missing' (in the baseline, not measured: fails, count None). A
    `[system calls]` measure may also rise by CALLS_SLACK calls."""
    out = []
    for name, count in counts:
        base = baseline.get(name)
        slack = CALLS_SLACK if name.endswith("[system calls]") else 0
        if base is None:
            verdict = "new"
        elif count > base * (1.0 + tolerance) and count > base + slack:
            verdict = "slower"
        elif count < base * (1.0 - tolerance):
            verdict = "faster"
        else:
            verdict = "ok"
        out.append((name, count, base, verdict))
    measured = {name for name, _ in counts}
    out += [(name, None, base, "missing") for name, base in baseline.items() if name not in measured]
    return out


def read_baseline():
    """The baseline's counts by case, and the compiler it was recorded with."""
    counts, rustc = {}, None
    with open(BASELINE, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("# rustc:"):
                rustc = line.split(":", 1)[1].strip()
            if not line or line.startswith("#"):
                continue
            name, count = line.rsplit("\t", 1)
            counts[name] = int(count)
    return counts, rustc


def rustc_version():
    return subprocess.run(
        ["rustc", "--version"], check=True, capture_output=True, text=True
    ).stdout.strip()


def build():
    """The example in release with one codegen unit, as the page's build has: the counts
    then move far less when code moves between files (with 16 units, which functions
    share a unit, and so what is inlined, changes with the files: a split of exact.rs
    into three files moved the exact run's count by 5 %)."""
    subprocess.run(
        ["cargo", "build", "--quiet", "--release", "-p", "hydroservo-sim", "--example", "instructions"],
        check=True,
        cwd=ROOT,
        env={**os.environ, "CARGO_PROFILE_RELEASE_CODEGEN_UNITS": "1"},
    )


def cases():
    out = subprocess.run([EXAMPLE], check=True, capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if line.strip()]


def count(case):
    """The case's instructions in the project's binary and its calls into the system's
    libraries."""
    with tempfile.TemporaryDirectory() as d:
        out_file = os.path.join(d, "callgrind.out")
        subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                "--toggle-collect=*measured*",
                f"--callgrind-out-file={out_file}",
                EXAMPLE,
                case,
                "1",
            ],
            check=True,
            capture_output=True,
            text=True,
        )
        annotated = subprocess.run(
            ["callgrind_annotate", "--inclusive=no", "--threshold=100", out_file],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        with open(out_file, encoding="utf-8", errors="replace") as f:
            raw = f.read()
    return own_instructions(annotated), system_calls(raw)


def record(counts, rustc):
    os.makedirs(os.path.dirname(BASELINE), exist_ok=True)
    with open(BASELINE, "w", encoding="utf-8") as f:
        f.write(
            "# The engine's instruction counts (scripts/instructions.py): each speed case run once,\n"
            "# the instructions of the project's binary inside `measured` (libc and libm left out)\n"
            "# and, as `[system calls]`, its calls into those libraries.\n"
            "# Recorded with `python3 scripts/instructions.py --record`; the commit that records\n"
            "# them says why.\n"
            f"# rustc: {rustc}\n"
        )
        for name, n in counts:
            f.write(f"{name}\t{n}\n")


def self_test():
    """The parser and the comparison on made-up data: a 5 % rise fails, 4.9 % passes."""
    annotated = (
        "--------\n"
        "1,000,000 (100.0%)  PROGRAM TOTALS\n"
        "--------\n"
        "  700,000 (70.00%)  src/exact.rs:advance [/work/target/release/examples/instructions]\n"
        "  150,000 (15.00%)  library/core/src/ops/arith.rs:advance\n"
        "  100,000 (10.00%)  ./math/e_hypot.c:hypot [/usr/lib/x86_64-linux-gnu/libm.so.6]\n"
        "   50,000 ( 5.00%)  ./string/memmove.S:__memcpy_avx [/lib/x86_64-linux-gnu/libc.so.6]\n"
    )
    callgrind = (
        "ob=(4) /usr/lib/x86_64-linux-gnu/libm.so.6\n"
        "fn=(10) hypot\n"
        "cfn=(11) __ieee754_hypot\n"
        "calls=99 +1\n"
        "ob=(7) /work/target/release/examples/instructions\n"
        "fn=(20) advance\n"
        "cob=(4)\n"
        "cfn=(10)\n"
        "calls=40 +3\n"
        "cfn=(21) moved\n"
        "calls=500 +4\n"
        "cob=(3) /lib/x86_64-linux-gnu/libc.so.6\n"
        "cfn=(30) memcpy\n"
        "calls=2 +5\n"
    )
    checks = [
        (own_instructions(annotated) == 850_000, "libm and libc left out"),
        (system_calls(callgrind) == 42, "calls from the binary into libm and libc counted"),
    ]
    base = {"a": 1000, "b": 1000, "c": 1000}
    verdicts = {
        n: v
        for n, _, _, v in compare(
            {**base, "z": 0}, [("a", 1049), ("b", 1051), ("c", 940), ("d", 5), ("z", 1)]
        )
    }
    calls = {
        n: v
        for n, _, _, v in compare(
            {"c [system calls]": 48, "gone": 7},
            [("c [system calls]", 60), ("d [system calls]", 0)],
        )
    }
    checks += [
        (verdicts["a"] == "ok", "a rise of 4.9 % passes"),
        (calls["c [system calls]"] == "ok", "a few system calls more pass"),
        (calls["gone"] == "missing", "a case of the baseline not measured fails"),
        (verdicts["b"] == "slower", "a rise of 5.1 % fails"),
        (verdicts["c"] == "faster", "a fall of 6 % asks for a new baseline"),
        (verdicts["d"] == "new", "a case without a baseline fails"),
        (verdicts["z"] == "slower", "a call more than a baseline of none fails"),
    ]
    failed = 0
    for ok, what in checks:
        print(f"test instructions::self_test::{what.replace(' ', '_')} ... {'ok' if ok else 'FAILED'}")
        failed += not ok
    print(
        f"test result: {'ok' if not failed else 'FAILED'}. {len(checks) - failed} passed; "
        f"{failed} failed; 0 ignored; 0 measured; 0 filtered out"
    )
    return 1 if failed else 0


def measures(case_counts):
    """Each case's two measures, as the baseline names them: its instructions, and
    `NAME [system calls]`."""
    out = []
    for name, (instructions, calls) in case_counts:
        out.append((name, instructions))
        out.append((f"{name} [system calls]", calls))
    return out


def summary(passed, failed):
    print(
        f"test result: {'ok' if not failed else 'FAILED'}. {passed} passed; {failed} failed; "
        "0 ignored; 0 measured; 0 filtered out"
    )


def main(argv):
    if "--self-test" in argv:
        return self_test()
    if platform.machine() not in ("x86_64", "AMD64"):
        print(f"note: the baseline is of x86-64; this is {platform.machine()}: not compared")
        summary(0, 0)
        return 0
    try:
        return guard(argv)
    except (OSError, subprocess.CalledProcessError, ValueError) as e:
        print(f"test instructions::guard ... FAILED: {e}")
        summary(0, 1)
        return 1


def guard(argv):
    build()
    rustc = rustc_version()
    counts = measures([(c, count(c)) for c in cases()])
    if "--record" in argv:
        record(counts, rustc)
        for name, n in counts:
            print(f"recorded {name}: {n:,}")
        return 0
    baseline, recorded_with = read_baseline()
    failed = 0
    if recorded_with != rustc:
        # Another compiler makes other counts: comparing them would fail or pass by chance.
        print(
            f"note: the baseline was recorded with {recorded_with}, this is {rustc}: not "
            "compared; record a new baseline with this compiler (docs/testing.md)"
        )
        summary(0, 0)
        return 0
    results = compare(baseline, counts)
    for name, n, base, verdict in results:
        label = "test instructions::" + re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_")
        if verdict == "missing":
            failed += 1
            print(f"{label} ... FAILED: in the baseline, not measured (a case renamed or gone?)")
            continue
        change = ""
        if base:
            change = f" ({100.0 * (n - base) / base:+.2f} % against {base:,})"
        elif base == 0:
            change = " (against 0)"
        if verdict in ("slower", "new"):
            failed += 1
            why = "no baseline" if verdict == "new" else f"more than {TOLERANCE:.0%} above the baseline"
            print(f"{label} ... FAILED: {n:,}{change}: {why}")
        else:
            note = " (fewer: record a new baseline to keep the gain)" if verdict == "faster" else ""
            print(f"{label} ... ok: {n:,}{change}{note}")
    summary(len(results) - failed, failed)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
