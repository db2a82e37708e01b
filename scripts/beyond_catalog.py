#!/usr/bin/env python3
"""Writes data/beyond-catalog.tsv: floor-standing models of sweethome3d-furniture that
../shared/data/sweethome3d-classes.tsv does not list and that belong to none of its classes, one
class per package category. They test the rejection on unknowns that look like furniture
(docs/evaluation.md "Unknowns beyond the catalog"). Standard library only.

The rule, applied to every entry of the package's five .sh3f catalogs:
  - not in the shared catalog, not a door or window, in one of the categories below;
  - standing on the floor (elevation 0), 60-200 cm high, at most 150 cm wide and deep, and at
    least 3 cm thin (so a room-sized object a robot meets at floor level);
  - a name that names no known class, none of the catalog's unknowns (toy, rock, plant), and
    none of what the catalog left out as ambiguous (seats, tables, beds, cabinets, boxes...).

Usage: scripts/beyond_catalog.py [--furniture-dir DIR] [--catalog TSV] [--out TSV]
"""
import argparse
import collections
import csv
import re
import sys
import zipfile
from pathlib import Path

ARCHIVES = ["BlendSwap-CC-0", "BlendSwap-CC-BY", "KatorLegaz", "Reallusion", "Scopia"]
CATEGORIES = {"Lights": "lights", "Miscellaneous": "misc", "Living room": "living", "Kitchen": "kitchen",
              "Bathroom": "bathroom", "Office": "office", "Bedroom": "bedroom", "Exterior": "exterior"}
# Words of the known classes, of the catalog's unknowns and of its ambiguous entries (its .md).
EXCLUDED = re.compile(
    r"chair|stool|sofa|couch|armchair|bench|bank|puff|ottoman|table|desk|bed|crib|futon|mattress|"
    r"bin|basket|box|crate|trash|bucket|container|pot|vase|bike|scooter|motor|plant|tree|ficus|yucca|"
    r"hedge|bamboo|palm|pine|cactus|tulip|spathiphyllum|maple|beech|cypress|poplar|rock|stone|toy|"
    r"horse|teddy|doll|game|swing|seesaw|hut|slide|character|man|woman|girl|boy|child|baby|dog|cat|"
    r"chest|cabinet|dresser|vanity|drawer|locker|safe|wardrobe|cupboard|island|sink", re.I)
COLUMNS = ["archive", "entry", "id", "name", "class", "instance", "model", "width_cm", "depth_cm",
           "height_cm", "model_rotation", "license_or_creator"]


def entries(archive_path):
    """The catalog keys of one .sh3f file, by entry number."""
    with zipfile.ZipFile(archive_path) as z:
        text = z.read("PluginFurnitureCatalog.properties").decode("latin-1")
    found = {}
    for line in text.splitlines():
        m = re.match(r"([A-Za-z]+)#(\d+)=(.*)", line)
        if m:
            found.setdefault(int(m.group(2)), {})[m.group(1)] = m.group(3).strip()
    return found


def main():
    root = Path(__file__).resolve().parent.parent
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--furniture-dir", default="/usr/share/sweethome3d/furniture")
    ap.add_argument("--catalog", default=str(root.parent / "shared/data/sweethome3d-classes.tsv"))
    ap.add_argument("--out", default=str(root / "data/beyond-catalog.tsv"))
    a = ap.parse_args()
    try:
        with open(a.catalog, newline="") as f:
            reader = csv.DictReader(f, delimiter="\t")
            if not {"archive", "entry"} <= set(reader.fieldnames or []):
                sys.exit(f"beyond_catalog: {a.catalog}: the header lacks the columns archive and entry")
            listed = {(r["archive"], r["entry"]) for r in reader}
    except OSError as e:
        sys.exit(f"beyond_catalog: cannot read the catalog {a.catalog}: {e}")
    if not listed:
        sys.exit(f"beyond_catalog: {a.catalog}: the catalog lists no model")
    rows, count = [], collections.Counter()
    for name in ARCHIVES:
        path = Path(a.furniture_dir) / f"{name}.sh3f"
        try:
            catalog = entries(path)
        except (OSError, KeyError, zipfile.BadZipFile) as e:
            sys.exit(f"beyond_catalog: cannot read {path}: {e} (install sweethome3d-furniture: scripts/setup.sh)")
        for entry, p in sorted(catalog.items()):
            if (f"{name}.sh3f", str(entry)) in listed or p.get("doorOrWindow") == "true":
                continue
            if p.get("category") not in CATEGORIES or EXCLUDED.search(p.get("name", "")):
                continue
            try:
                w, d, h = float(p["width"]), float(p["depth"]), float(p["height"])
                elevation = float(p.get("elevation") or 0)
            except (KeyError, ValueError):
                continue
            if elevation > 0 or not 60 <= h <= 200 or max(w, d) > 150 or min(w, d) < 3:
                continue
            cls = CATEGORIES[p["category"]]
            count[cls] += 1
            rotation = p.get("modelRotation", "").split()
            rows.append({"archive": f"{name}.sh3f", "entry": entry, "id": p.get("id", ""), "name": p.get("name", ""),
                         "class": cls, "instance": f"{cls}-{count[cls]:02d}", "model": p["model"].lstrip("/"),
                         "width_cm": p["width"], "depth_cm": p["depth"], "height_cm": p["height"],
                         "model_rotation": " ".join(rotation) if len(rotation) == 9 else "",
                         "license_or_creator": "creator: " + p.get("creator", name)})
    try:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        with open(a.out, "w", newline="") as f:
            w = csv.DictWriter(f, COLUMNS, delimiter="\t", lineterminator="\n")
            w.writeheader()
            w.writerows(rows)
    except OSError as e:
        sys.exit(f"beyond_catalog: cannot write {a.out}: {e}")
    print(f"{a.out}: {len(rows)} objects, " + ", ".join(f"{c} {n}" for c, n in sorted(count.items())))


if __name__ == "__main__":
    main()
