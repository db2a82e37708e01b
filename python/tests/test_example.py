"""examples/python/classify_shapes.py runs and prints a consistent confusion matrix."""

import os
import pathlib
import re
import subprocess
import sys

from conftest import cli_path

EXAMPLE = pathlib.Path(os.environ.get("IRONBAG_SOURCE_DIR", pathlib.Path(__file__).parents[2])) / "examples" / "python" / "classify_shapes.py"


def run_example(*args):
    return subprocess.run([sys.executable, str(EXAMPLE), *map(str, args)], check=True, capture_output=True,
                          text=True).stdout


def parse(out):
    lines = out.splitlines()
    header = lines.index("confusion matrix (rows: true class, columns: predicted)")
    columns = lines[header + 1].split()
    matrix = {}
    for line in lines[header + 2:]:
        if line.startswith("accuracy:"):
            break
        name, *counts = line.split()
        matrix[name] = dict(zip(columns, map(int, counts)))
    m = re.search(r"accuracy: ([\d.]+)% \((\d+) of (\d+)\), (\d+) rejected as unknown", out)
    return columns, matrix, m


def test_the_example_renders_trains_and_prints_the_confusion_matrix():
    out = run_example("--ironbag", cli_path(), "--scans-per-class", 12, "--holdout", 3,
                      "--config", '{"codebook": {"words": 20}}', "--threads", 2)
    assert re.search(r"5 classes, 60 scans; training on 40, holding out 20", out), out
    columns, matrix, accuracy = parse(out)
    assert columns == ["box", "chair", "cylinder", "sphere", "table", "unknown"]
    assert list(matrix) == columns[:-1]
    assert all(sum(row.values()) == 4 for row in matrix.values())  # 4 of each class's 12 held out
    right = sum(matrix[c][c] for c in matrix)
    assert accuracy and int(accuracy.group(2)) == right and int(accuracy.group(3)) == 20
    assert int(accuracy.group(4)) == sum(row["unknown"] for row in matrix.values())
    assert right >= 10  # far above chance (4 of 20) on these shapes


def test_the_example_reads_a_given_data_set(data):
    out = run_example("--data", data["shapes"], "--holdout", 4, "--config", '{"codebook": {"words": 20}}',
                      "--no-reject")
    columns, matrix, accuracy = parse(out)
    assert all(sum(row.values()) == 3 for row in matrix.values())
    assert all(row["unknown"] == 0 for row in matrix.values()) and accuracy.group(4) == "0"
