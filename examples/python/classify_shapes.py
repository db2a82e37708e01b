#!/usr/bin/env python3
"""Train on a data set, classify the held-out scans, print the confusion matrix.

    classify_shapes.py --data DIR            # DIR/<class>/<object>/<scan>.<ext>
    classify_shapes.py --ironbag build/apps/cli/ironbag --scans-per-class 40
                                             # renders the built-in shapes first (ironbag dataset shapes)

Every `--holdout`-th scan of each class (in path order) is held out; the model is trained on the
others with ironbag.train and the held-out scans are classified with Model.classify_many.
"""

import argparse
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import ironbag


def render_shapes(cli, out, scans_per_class):
    subprocess.run([cli, "dataset", "shapes", "--out", str(out), "--scans-per-class", str(scans_per_class),
                    "--quiet"], check=True)


def split(dataset, every):
    """Every `every`-th scan of each class held out, the others for training."""
    train, test, seen = [], [], {}
    for path, label, _ in dataset.scans:
        k = seen.get(label, 0)
        seen[label] = k + 1
        (test if k % every == every - 1 else train).append((path, label))
    return train, test


def print_confusion(classes, truth, predicted):
    columns = classes + ["unknown"]
    width = max(len(c) for c in columns) + 2
    print("confusion matrix (rows: true class, columns: predicted)")
    print(" " * width + "".join(c.rjust(width) for c in columns))
    for c in classes:
        counts = [sum(1 for t, p in zip(truth, predicted) if t == c and (p or "unknown") == col) for col in columns]
        print(c.ljust(width) + "".join(str(n).rjust(width) for n in counts))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--data", type=pathlib.Path, help="data set folder (default: render the built-in shapes)")
    parser.add_argument("--ironbag", default=shutil.which("ironbag"), help="the ironbag command, to render shapes")
    parser.add_argument("--scans-per-class", type=int, default=40, help="shapes to render per class")
    parser.add_argument("--holdout", type=int, default=4, help="hold out every N-th scan of each class")
    parser.add_argument("--config", type=json.loads, default=None, help='parameters as JSON, e.g. \'{"codebook": {"words": 20}}\'')
    parser.add_argument("--no-reject", action="store_true", help="outlier rejection off")
    parser.add_argument("--threads", type=int, default=0, help="threads (0 = all cores)")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as scratch:
        data = args.data
        if data is None:
            if not args.ironbag:
                parser.error("no --data and no ironbag command to render shapes (--ironbag PATH)")
            data = pathlib.Path(scratch) / "shapes"
            render_shapes(args.ironbag, data, args.scans_per_class)
        dataset = ironbag.list_dataset(data)
        train, test = split(dataset, args.holdout)
        print(f"data set {data}: {len(dataset.classes)} classes, {len(dataset)} scans; "
              f"training on {len(train)}, holding out {len(test)}")

        start = time.perf_counter()
        model = ironbag.train([ironbag.read_cloud(p) for p, _ in train], [label for _, label in train],
                              config=args.config, threads=args.threads)
        report = model.train_report
        print(f"trained in {time.perf_counter() - start:.2f} s: {model.num_signatures} signatures, "
              f"{report['descriptors']} descriptors, {model.words} words")

        truth = [label for _, label in test]
        results = model.classify_many([ironbag.read_cloud(p) for p, _ in test], reject=not args.no_reject,
                                      threads=args.threads)
        predicted = [r.label for r in results]
        print_confusion(dataset.classes, truth, predicted)
        right = sum(t == p for t, p in zip(truth, predicted))
        rejected = sum(r.rejected for r in results)
        print(f"accuracy: {100.0 * right / len(test):.1f}% ({right} of {len(test)}), {rejected} rejected as unknown")
    return 0


if __name__ == "__main__":
    sys.exit(main())
