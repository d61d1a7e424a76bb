"""A seatopt study file read as seatopt reads it: `from = "..."` includes resolved.

The rules of src/study/include.rs: a study's `[foam]`, `[occupant]` or `[population]` table may
name a library file with `from`, relative to the study file's folder (an absolute path is taken as
it is). That file holds one table of the same name and nothing else, and cannot include another.
Keys given beside `from` override the file's: a table is merged key by key, any other value
(an array such as the foam's `dynamic` rows or a population's branches included) replaces the
file's.

    from study_toml import load_study
    raw, included = load_study("studies/population.toml")   # raw: the resolved dict (tomllib's)

Used by the benchmark peers (montecarlo_numpy.py, pareto_pymoo.py), so that they compute the model
of the study seatopt runs. `python3 benches/study_toml.py STUDY.toml` prints the resolved study as
JSON.
"""
from __future__ import annotations

import os
import tomllib

INCLUDABLE = ("foam", "occupant", "population")


class StudyError(ValueError):
    pass


def merge(base: dict, over: dict) -> None:
    """`over` merged into `base`: tables key by key, anything else replaced (include.rs `merge`)."""
    for k, v in over.items():
        if isinstance(base.get(k), dict) and isinstance(v, dict):
            merge(base[k], v)
        else:
            base[k] = v


def included_table(path: str, section: str) -> dict:
    try:
        with open(path, "rb") as fh:
            doc = tomllib.load(fh)
    except OSError as e:
        raise StudyError(f"[{section}] from: cannot read {path}: {e}") from e
    others = [k for k in doc if k != section]
    if others:
        raise StudyError(f"{path}: an included {section} file holds one [{section}] table and nothing else "
                         f"(found {others[0]!r})")
    table = doc.get(section)
    if not isinstance(table, dict):
        raise StudyError(f"{path}: an included {section} file must hold a [{section}] table")
    if "from" in table:
        raise StudyError(f"{path}: {section}.from: an included file cannot include another")
    return table


def resolve(study_path: str, doc: dict) -> list[str]:
    """Replaces each `from` of `doc` (in place) by the included table merged with the keys beside
    it; returns the files read, in section order."""
    folder = os.path.dirname(os.path.abspath(study_path))
    read = []
    for section in INCLUDABLE:
        table = doc.get(section)
        if not isinstance(table, dict) or "from" not in table:
            continue
        frm = table.pop("from")
        if not isinstance(frm, str):
            raise StudyError(f"{study_path}: {section}.from must be the path (a string) of a TOML file "
                             f"holding a [{section}] table, relative to the study file")
        path = os.path.join(folder, frm)
        merged = included_table(path, section)
        merge(merged, table)
        doc[section] = merged
        read.append(path)
    return read


def load_study(path: str) -> tuple[dict, list[str]]:
    """The study at `path` with its includes resolved, and the files it included."""
    with open(path, "rb") as fh:
        doc = tomllib.load(fh)
    return doc, resolve(path, doc)


if __name__ == "__main__":
    import json
    import sys

    if len(sys.argv) != 2:
        raise SystemExit("usage: study_toml.py STUDY.toml")
    raw, files = load_study(sys.argv[1])
    json.dump({"study": raw, "included": files}, sys.stdout, indent=1, default=str)
    print()
