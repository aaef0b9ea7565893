"""Mutation score of the last `mutmut run` (configured in pyproject.toml [tool.mutmut]), per module.

    .venv/bin/python tools/mutation_score.py [--survivors]

Reads mutmut's result files (mutants/**/*.py.meta). Score = killed / (killed + survived + no tests +
timeout + suspicious) over the mutants checked; a timeout counts against it (a mutant that makes a
test hang is one the tests do not reject quickly). --survivors lists the surviving mutants'
names (`.venv/bin/mutmut show NAME` prints one's diff).
"""
import argparse
import json
from collections import Counter
from pathlib import Path

from mutmut.stats import status_by_exit_code


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--survivors", action="store_true", help="list the surviving mutants")
    ap.add_argument("--dir", default="mutants", help="mutmut's folder (default: mutants)")
    args = ap.parse_args()
    total, survivors = Counter(), []
    metas = sorted(Path(args.dir).rglob("*.py.meta"))
    if not metas:
        raise SystemExit(f"no mutmut results under {args.dir}/: run `nice .venv/bin/mutmut run` first")
    for meta in metas:
        codes = json.loads(meta.read_text())["exit_code_by_key"]
        counts = Counter(status_by_exit_code[c] for c in codes.values())
        checked = sum(n for s, n in counts.items() if s not in ("not checked", "skipped"))
        module = str(meta.relative_to(args.dir))[:-len(".meta")]
        if checked:
            print(f"{module:45s} {counts['killed']:5d} / {checked:5d} killed  {100 * counts['killed'] / checked:5.1f} %"
                  f"   ({counts['not checked']} not checked)")
        total += counts
        survivors += [k for k, c in codes.items() if status_by_exit_code[c] in ("survived", "no tests", "timeout", "suspicious")]
    checked = sum(n for s, n in total.items() if s not in ("not checked", "skipped"))
    print(f"{'all':45s} {total['killed']:5d} / {checked:5d} killed  {100 * total['killed'] / max(checked, 1):5.1f} %   "
          + ", ".join(f"{s}: {n}" for s, n in sorted(total.items()) if s != "killed"))
    if args.survivors:
        print("\n".join(sorted(survivors)))


if __name__ == "__main__":
    main()
