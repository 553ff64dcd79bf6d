#!/usr/bin/python3
"""Prints a Markdown table of the last run of each fuzz target from the logs
fuzz/run.sh leaves (out/fuzz/<target>/last.log): executions, exec/s, edge
coverage, corpus size at the end and the outcome.
    /usr/bin/python3 fuzz/stats.py [OUT_DIR]   (default out/fuzz)"""
import os
import re
import sys

TARGETS = ["scenario", "calibration", "frames_csv", "measurements_csv", "segments",
           "windows", "limb_points", "png", "oem", "limb_chain"]


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "out/fuzz"
    print("| target | executions | exec/s | seconds | edges (cov) | corpus (files/size) | outcome |")
    print("|---|---|---|---|---|---|---|")
    for t in TARGETS:
        path = os.path.join(out, t, "last.log")
        if not os.path.exists(path):
            print(f"| {t} | not run | | | | | |")
            continue
        text = open(path, errors="replace").read()
        units = re.search(r"stat::number_of_executed_units:\s+(\d+)", text)
        rate = re.search(r"stat::average_exec_per_sec:\s+(\d+)", text)
        done = re.search(r"Done (\d+) runs in (\d+) second", text)
        status = [m for m in re.finditer(r"cov: (\d+) ft: \d+ corp: (\d+)/(\S+)", text)]
        crashed = re.search(r"==\d+==ERROR|runtime error|fuzz invariant failed|"
                            r"deadly signal|uncaught exception", text)
        cov, corp = (status[-1].group(1), f"{status[-1].group(2)}/{status[-1].group(3)}") \
            if status else ("", "")
        outcome = "crash: " + crashed.group(0) if crashed else ("no crash" if done else "incomplete")
        print(f"| {t} | {units.group(1) if units else ''} | {rate.group(1) if rate else ''} | "
              f"{done.group(2) if done else ''} | {cov} | {corp} | {outcome} |")


if __name__ == "__main__":
    main()
