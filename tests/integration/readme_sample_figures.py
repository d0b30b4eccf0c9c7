#!/usr/bin/env python3
"""Runs the README's main job (the bundled sample on the simulated arm) and checks the figures the
README gives for it: strokes, feedback rounds, simulated arm minutes and the final mean ΔE76.

    readme_sample_figures.py <easel binary> <source dir>

The figures come from execution.json and feedback.json; the wall time the README quotes depends on
the machine and is not checked here (speed is measured in bench/). Also holds the job to the
bounds it was tuned for: at most 1,000 strokes and 25 arm minutes, mean ΔE76 at most 3.0, at least
99 % of the object painted.
"""

import json
import os
import re
import subprocess
import sys
import tempfile

WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8}
SENTENCE = re.compile(
    r"paints some ([\d,]+) strokes in (\w+) rounds \((\d+) simulated minutes; mean ΔE76 "
    r"([\d.]+) against the colour-reduced target\)")


def readme_figures(source):
    with open(os.path.join(source, "README.md"), encoding="utf-8") as f:
        text = " ".join(f.read().split())
    m = SENTENCE.search(text)
    if not m:
        raise SystemExit("README.md: no sentence 'paints some N strokes in R rounds (M simulated "
                         "minutes; mean ΔE76 D against the colour-reduced target)'")
    rounds = WORDS.get(m.group(2))
    if rounds is None:
        raise SystemExit("README.md: rounds written as %r, not a number word" % m.group(2))
    return int(m.group(1).replace(",", "")), rounds, int(m.group(3)), float(m.group(4))


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    easel, source = sys.argv[1], sys.argv[2]
    strokes_r, rounds_r, minutes_r, delta_e_r = readme_figures(source)
    with tempfile.TemporaryDirectory(prefix="easel-readme-") as tmp:
        out = os.path.join(tmp, "job")
        run = subprocess.run([easel, "run", "--sample", "vase", "--arm", "sim", "--out", out],
                             capture_output=True, text=True, timeout=600)
        if run.returncode != 0:
            print(run.stdout[-2000:], run.stderr[-2000:], file=sys.stderr)
            return 1
        with open(os.path.join(out, "execution.json"), encoding="utf-8") as f:
            execution = json.load(f)
        with open(os.path.join(out, "feedback.json"), encoding="utf-8") as f:
            feedback = json.load(f)
    strokes = execution["strokes_executed"]
    rounds = len(feedback["rounds"])
    minutes = execution["sim_time_s"] / 60.0
    final = feedback["rounds"][-1]["score"]
    print("sample on the simulated arm: %d strokes in %d rounds, %.1f simulated minutes, mean "
          "ΔE76 %.2f, %.2f %% covered (README: %d, %d, %d, %.1f)"
          % (strokes, rounds, minutes, final["mean_delta_e76"], final["covered_percent"],
             strokes_r, rounds_r, minutes_r, delta_e_r))
    failures = []
    if abs(strokes - strokes_r) > 0.05 * strokes_r:
        failures.append("strokes %d, README says some %d" % (strokes, strokes_r))
    if rounds != rounds_r:
        failures.append("%d rounds, README says %d" % (rounds, rounds_r))
    if abs(minutes - minutes_r) > max(1.0, 0.1 * minutes_r):
        failures.append("%.1f simulated minutes, README says %d" % (minutes, minutes_r))
    if abs(final["mean_delta_e76"] - delta_e_r) > 0.2:
        failures.append("mean ΔE76 %.2f, README says %.1f" % (final["mean_delta_e76"], delta_e_r))
    if strokes > 1000 or minutes > 25.0:
        failures.append("over the budget of 1,000 strokes and 25 arm minutes")
    if final["mean_delta_e76"] > 3.0 or final["covered_percent"] < 99.0:
        failures.append("mean ΔE76 above 3.0 or less than 99 % covered")
    for f in failures:
        print("FAIL: " + f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
