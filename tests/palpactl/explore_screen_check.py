#!/usr/bin/env python3
"""Checks the screens explore_screen_test.sh captured of `palpactl explore` on a terminal.

On every capture: the phase lines come in phase order (phase_start X before X's progress line
before phase_end X, the phases in the order asked); each phase has at most one progress line (it is
rewritten in place, never repeated); no progress line of a phase follows its phase_end line; no line
shows a progress of no phase ("[100%]  step 1"). Across the captures: some phase's progress line
took at least two texts in place (updated, not appended), and a later phase's line carried the
running estimate of an earlier one (mass after rotate). On the last capture: palpactl exited 0, every
phase ended, each progress line counts its steps (step k/n, k <= n), and the result follows.
Prints what is wrong and exits 1; exits 0 with a summary otherwise.
"""
import pathlib
import re
import sys

PHASES = ["contact", "rotate", "squeeze"]
PROGRESS = re.compile(r"^\[\s*(\d+)%\] (\S+)(.*)$")


def check_screen(lines, where, problems):
    seen = []  # (kind, phase) in screen order
    for line in lines:
        m = PROGRESS.match(line)
        if m:
            phase = m.group(2)
            if phase not in PHASES:
                problems.append(f"{where}: progress line of no phase asked: {line!r}")
            seen.append(("progress", phase))
            continue
        m = re.match(r"^  (phase_start|phase_end|abort|stop) (\S+)", line)
        if m:
            seen.append((m.group(1), m.group(2)))
    order = [p for k, p in seen if k == "phase_start"]
    if order != PHASES[: len(order)]:
        problems.append(f"{where}: phases started in the order {order}, not {PHASES}")
    for phase in PHASES:
        kinds = [k for k, p in seen if p == phase]
        if kinds.count("progress") > 1:
            problems.append(f"{where}: {kinds.count('progress')} progress lines of {phase}")
        if "progress" in kinds:
            at = kinds.index("progress")
            if "phase_start" not in kinds[:at]:
                problems.append(f"{where}: {phase}'s progress line before its phase_start")
            if "phase_end" in kinds[:at]:
                problems.append(f"{where}: {phase}'s progress line after its phase_end")


def main():
    folder = pathlib.Path(sys.argv[1])
    captures = sorted(folder.glob("screen.*.txt"))
    if not captures:
        print(f"explore_screen_check: no captures in {folder}")
        return 1
    problems = []
    texts = {phase: set() for phase in PHASES}
    estimate_shown = False
    for path in captures:
        lines = [l.rstrip() for l in path.read_text(errors="replace").splitlines()]
        check_screen(lines, path.name, problems)
        for line in lines:
            m = PROGRESS.match(line)
            if m and m.group(2) in texts:
                # The elapsed seconds change on every rewrite: the text without them.
                texts[m.group(2)].add(re.sub(r"  \d+\.\d s", "", line))
                if m.group(2) == "squeeze" and " mass " in line:
                    estimate_shown = True
    last = [l.rstrip() for l in captures[-1].read_text(errors="replace").splitlines()]
    if "palpactl-exit=0" not in last:
        tail = "\n".join(last[-15:])
        problems.append(f"last capture: palpactl did not exit 0:\n{tail}")
    for phase in PHASES:
        if f"  phase_end {phase}" not in last:
            problems.append(f"last capture: no 'phase_end {phase}'")
    for line in last:
        m = PROGRESS.match(line)
        if m:
            steps = re.search(r" step (\d+)/(\d+)", m.group(3))
            if not steps or int(steps.group(1)) > int(steps.group(2)):
                problems.append(f"last capture: progress line without step k/n: {line!r}")
    if not any(re.match(r"^\s*mass\b", l) for l in last):
        problems.append("last capture: no result (its mass row) after the phases")
    if max(len(t) for t in texts.values()) < 2:
        problems.append("no progress line was ever rewritten in place")
    if not estimate_shown:
        problems.append("squeeze's progress line never showed rotate's mass estimate")
    if problems:
        print("\n".join(problems))
        print(f"(captures in {folder}; last one:)")
        print("\n".join(last))
        return 1
    print(f"explore_screen_check: {len(captures)} captures, phases in order, lines rewritten in "
          f"place ({', '.join(f'{p} {len(t)} texts' for p, t in texts.items())}); last screen:")
    print("\n".join(l for l in last if l))
    return 0


if __name__ == "__main__":
    sys.exit(main())
