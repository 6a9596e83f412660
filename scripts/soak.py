#!/usr/bin/env python3
"""`make soak` (opt-in): 20,000 trials of the demo (examples/two_link.toml) in one `ilnn run`, with a checkpoint
every 10 trials. The peak resident memory (VmHWM) and the checkpoint's size are read when the checkpoint
reaches trial 1,000 and again at the end; the soak passes when both after 20,000 trials are within 10 % of
their value after 1,000. Writes the figures to target/soak.json and prints them."""

import json
import os
import resource
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "ilnn")
TRIALS = int(os.environ.get("SOAK_TRIALS", "20000"))
EARLY = 1000
TOLERANCE = 0.10


def peak_rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    raise RuntimeError("no VmHWM")


def next_trial(out):
    try:
        with open(os.path.join(out, "checkpoint.json"), "rb") as f:
            text = f.read()
        return json.loads(text)["progress"]["next_trial"], len(text)
    except (OSError, ValueError, KeyError):
        return None, None


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "soak")
        args = [BIN, "run", os.path.join(ROOT, "examples", "two_link.toml"), "--out", out, "--quiet",
                "--trials", str(TRIALS), "--set", "output.checkpoint_every=10"]
        start = time.time()
        child = subprocess.Popen(args, stdout=subprocess.DEVNULL)
        early = None
        while child.poll() is None:
            trial, size = next_trial(out)
            if early is None and trial is not None and trial >= EARLY:
                early = {"trial": trial, "peak_rss_kib": peak_rss_kib(child.pid), "checkpoint_bytes": size}
                print(f"after {trial} trials: peak RSS {early['peak_rss_kib']} KiB, checkpoint {size} bytes", flush=True)
            time.sleep(0.05)
        status = child.returncode
        if status != 0:
            sys.exit(f"soak: ilnn run exited {status}")
        # The child has been reaped by poll(); its peak RSS is in the children's rusage.
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        trial, size = next_trial(out)
        seconds = time.time() - start
    if early is None:
        sys.exit("soak: the run ended before its checkpoint reached trial 1000")
    late = {"trial": trial, "peak_rss_kib": peak, "checkpoint_bytes": size}
    report = {
        "trials": TRIALS,
        "seconds": round(seconds, 1),
        "early": early,
        "late": late,
        "peak_rss_ratio": late["peak_rss_kib"] / early["peak_rss_kib"],
        "checkpoint_ratio": late["checkpoint_bytes"] / early["checkpoint_bytes"],
        "tolerance": TOLERANCE,
    }
    os.makedirs(os.path.join(ROOT, "target"), exist_ok=True)
    with open(os.path.join(ROOT, "target", "soak.json"), "w") as f:
        json.dump(report, f, indent=2)
    print(f"after {trial} trials: peak RSS {peak} KiB ({report['peak_rss_ratio']:.3f}x), checkpoint {size} bytes "
          f"({report['checkpoint_ratio']:.3f}x); {seconds:.0f} s -> target/soak.json")
    failed = [k for k in ("peak_rss_ratio", "checkpoint_ratio") if report[k] > 1 + TOLERANCE]
    if failed:
        sys.exit(f"soak: {', '.join(failed)} above {1 + TOLERANCE:.2f}")


if __name__ == "__main__":
    main()
