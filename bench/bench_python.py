#!/usr/bin/env python3
"""Figures of the Python module (a benchmark that prints, not a timed test).

1. The overhead of one Model.classify call over the C++ call on the same cloud: the median of
   many Python calls against the median of as many C++ calls timed in a C++ loop
   (Model._time_classify, the same classifier), in alternating chunks of 100, in several rounds.
2. Model.classify_many on 2 threads against a Python loop of Model.classify (and against the
   loop split over 2 Python threads, which the released GIL allows).

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py --data /work/data/quick
    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py --ironbag build/apps/cli/ironbag   # shapes

The cloud timed alone is the scan closest to --points points (default 15,000, a typical VGA
object scan); the batch is --batch scans of the data set. Without --data the built-in shapes
are rendered (about 4,000 points a scan).
"""

import argparse
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import ironbag


def python_calls(model, points, repeat):
    seconds = np.empty(repeat)
    classify, clock = model.classify, time.perf_counter
    for i in range(repeat):
        t0 = clock()
        classify(points)
        seconds[i] = clock() - t0
    return seconds


def overhead(model, points, repeat, rounds, chunk=100):
    model._time_classify(points, chunk)  # warm-up: the thread's classifier, caches
    python_calls(model, points, chunk)
    rows = []
    for r in range(rounds):
        # Short chunks of each side in turn, so that a slow stretch of the machine hits both.
        cpp, py = [], []
        for _ in range(max(1, repeat // chunk)):
            cpp.append(model._time_classify(points, chunk))
            py.append(python_calls(model, points, chunk))
        cpp, py = np.median(np.concatenate(cpp)), np.median(np.concatenate(py))
        rows.append((cpp, py))
        print(f"  round {r + 1}: C++ {cpp * 1e6:8.1f} us   Python {py * 1e6:8.1f} us   "
              f"overhead {(py - cpp) * 1e6:+6.1f} us ({100.0 * (py - cpp) / cpp:+.2f}%)")
    ratios = sorted(100.0 * (py - cpp) / cpp for cpp, py in rows)
    diffs = sorted((py - cpp) * 1e6 for cpp, py in rows)
    print(f"  overhead per call: median {statistics.median(diffs):+.1f} us "
          f"({statistics.median(ratios):+.2f}%), spread {ratios[0]:+.2f}% .. {ratios[-1]:+.2f}% over {rounds} rounds")


def batch(model, clouds, rounds, threads):
    def loop():
        for c in clouds:
            model.classify(c)

    def loop_on_python_threads():
        halves = [clouds[0::2], clouds[1::2]]
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(lambda part: [model.classify(c) for c in part], halves))

    ways = {
        "loop of classify (1 thread)": loop,
        f"classify_many(threads={threads})": lambda: model.classify_many(clouds, threads=threads),
        f"loop of classify on {threads} Python threads": loop_on_python_threads,
    }
    for fn in ways.values():  # warm-up: every thread's classifier
        fn()
    times = {name: [] for name in ways}
    cpu = {name: [] for name in ways}
    for _ in range(rounds):
        for name, fn in ways.items():
            c0, t0 = time.process_time(), time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
            cpu[name].append(time.process_time() - c0)
    base = statistics.median(times["loop of classify (1 thread)"])
    print("  (busy: CPU time over wall time, the cores the way kept busy; the machine's other load"
          " can leave it fewer)")
    for name, t in times.items():
        med = statistics.median(t)
        print(f"  {name:38s} {len(clouds) / med:8.0f} clouds/s (median of {rounds}; "
              f"{len(clouds) / max(t):.0f}-{len(clouds) / min(t):.0f})  x{base / med:.2f}  "
              f"busy {sum(cpu[name]) / sum(t):.2f}")


def usable(model, cloud):
    try:
        model.classify(cloud)
        return True
    except ironbag.InputError:  # too few points for a descriptor
        return False


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=pathlib.Path, help="data set folder (default: render shapes)")
    parser.add_argument("--model", type=pathlib.Path, help="model file (default: train on the data set)")
    parser.add_argument("--ironbag", default="ironbag", help="the ironbag command, to render shapes")
    parser.add_argument("--points", type=int, default=15000, help="points of the cloud timed alone")
    parser.add_argument("--repeat", type=int, default=2000, help="calls per round")
    parser.add_argument("--rounds", type=int, default=6, help="rounds")
    parser.add_argument("--batch", type=int, default=400, help="clouds of the batch")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as scratch:
        data = args.data
        if data is None:
            data = pathlib.Path(scratch) / "shapes"
            subprocess.run([args.ironbag, "dataset", "shapes", "--out", str(data), "--scans-per-class", "100",
                            "--quiet"], check=True)
        dataset = ironbag.list_dataset(data)
        model = ironbag.Model.load(args.model) if args.model else ironbag.train_folder(data, threads=args.threads)
        paths = [p for p, _, _ in dataset.scans]
        step = max(1, len(paths) // args.batch)
        clouds = [c for c in (ironbag.read_cloud(p) for p in paths[::step]) if usable(model, c)][: args.batch]
        sizes = [len(c) for c in clouds]
        one = min(clouds, key=lambda c: abs(len(c) - args.points))
        print(f"ironbag {ironbag.__version__}, Python {sys.version.split()[0]}, numpy {np.__version__}")
        print(f"model: {model}")
        print(f"\n1. one classify call, cloud of {len(one)} points ({args.repeat} calls a round)")
        overhead(model, one, args.repeat, args.rounds)
        print(f"\n2. {len(clouds)} clouds of the data set (median {int(np.median(sizes))} points)")
        batch(model, clouds, args.rounds, args.threads)


if __name__ == "__main__":
    main()
