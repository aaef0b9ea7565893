"""Experiment `2r2t`: the structure synthesis of uncoupled and fully-isotropic 2R2T robots (`synthesis`),
run by `parallel-dyn synthesize 2r2t [--json] [--out DIR]` and as a section of the report."""
from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from ...errors import InputError
from ...report import Context, Section
from . import synthesis as Y

COMMAND = "synthesize"


def add_arguments(parser):
    parser.add_argument("--out", default="out/2r2t", help="output folder (mechanisms.csv, mechanisms.json)")
    parser.add_argument("--max-joints", type=int, default=5, help="longest limb, 4-6 joints (default 5; 6 takes minutes)")
    parser.add_argument("--poses", type=int, default=6, help="workspace poses checked per limb and mechanism (default 6)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random poses")
    parser.add_argument("--top", type=int, default=15, help="rows of the printed table (default 15)")
    parser.add_argument("--json", action="store_true", help="print the whole result as JSON")


def run(out_dir, max_joints=5, poses=6, seed=0, progress=None):
    """Run the synthesis, write out_dir/mechanisms.csv and mechanisms.json; returns the Synthesis."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"synthesize: --out {out} is a file, not a folder")
    syn = Y.synthesize(max_joints=max_joints, poses=poses, seed=seed, progress=progress)
    out.mkdir(parents=True, exist_ok=True)
    Y.write_csv(syn, out / "mechanisms.csv")
    Y.write_json(syn, out / "mechanisms.json")
    return syn


def main(args, progress_bar=None):
    """`parallel-dyn synthesize 2r2t`: the ranked table (or the JSON) and where the files are."""
    if args.top < 0:
        raise InputError(f"synthesize: --top must be >= 0, got {args.top}")
    bars = {}
    progress = None if args.json or progress_bar is None else (
        lambda name, k, n: bars.setdefault(name, progress_bar(name))(k, n))
    syn = run(args.out, args.max_joints, args.poses, args.seed, progress)
    if args.json:
        print(json.dumps(syn.as_dict()))
        return
    print(text_table(syn, args.top))
    print(f"all {len(syn.mechanisms)} families in {Path(args.out) / 'mechanisms.csv'} and mechanisms.json")


def _cells(k, m):
    d = m.as_dict()
    return [k, "yes" if d["isotropic"] else "no", " | ".join(d["limbs"]), " | ".join(d["actuated"]),
            d["motors_on_base"], d["redundant_constraints"], f"{d['max_offdiag']:.2g}", f"{d['cond_max']:.3g}",
            d["family_size"]]


HEADER = ["rank", "isotropic", "limbs (motor of x, y, alpha, beta)", "actuated joints", "motors on base",
          "redundant constraints", "max off-diagonal of J", "max cond J", "family size"]


def summary_lines(syn):
    d = syn.as_dict()
    iso = sum(m.isotropic for m in syn.mechanisms)
    lines = [f"{d['limbs_enumerated']} limb types enumerated (4-{max(len(t.limb.seq) for t in syn.kept)} joints), "
             f"{d['limbs_kept']} kept by the constraint filter; {len(syn.mechanisms)} uncoupled families of which "
             f"{iso} fully isotropic; {d['poses']} poses per check"]
    for name, members in Y.DESIGNS.items():
        m = Y.family_of(syn, members)
        where = "not found" if m is None else (f"rank {syn.mechanisms.index(m) + 1} "
                                               f"({'isotropic' if m.isotropic else 'uncoupled'})")
        lines.append(f"models/{name}: {where}")
    return lines


def text_table(syn, top=15):
    rows = [_cells(k, m) for k, m in enumerate(syn.mechanisms[:top], 1)]
    n_iso = sum(m.isotropic for m in syn.mechanisms)
    rows += [_cells(k, m) for k, m in enumerate(syn.mechanisms[n_iso:n_iso + min(top, 5)], n_iso + 1)]
    widths = [max(len(str(r[i])) for r in rows + [HEADER]) for i in range(len(HEADER))]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    return "\n".join(summary_lines(syn) + [fmt.format(*HEADER)] + [fmt.format(*map(str, r)) for r in rows])


def section(ctx: Context) -> Section:
    """The report's section: the method, the limb types kept, the ranked families, where the models sit."""
    poses = 12 if ctx.full else 4
    syn = run(ctx.out_dir, 5, poses, 0, progress=ctx.progress)
    d = syn.as_dict()
    n_iso = sum(m.isotropic for m in syn.mechanisms)
    base = Counter((m.isotropic, m.motors_on_base) for m in syn.mechanisms)
    parts = [ctx.para(
        "The book's chapter 3 (Y. Zhang) is known from its preface only: 2R2T parallel robots are synthesized in "
        "two steps, first uncoupled ones (a triangular Jacobian) from a hybrid-mechanism idea and reciprocal screw "
        "theory, then fully isotropic ones (J = I4) by changing the structure of one limb. We redo it with the "
        "toolkit's screw module (parallel_dyn.screws): the target motion is x, y of O' = (x, y, z0) and "
        "R = Rx(alpha) Ry(beta); its wrench system is a force along z through O' and a couple about Rx(alpha) z. "
        "Limb types are enumerated from a joint grammar (P and R joints along the x, y, z axes of the link before "
        "them, 4-5 joints, consecutive revolutes meeting as U or S joints, revolute axes through O' or through "
        "O' moved by 0.15 m along -x' or -y' at the reference pose); a limb is kept when, at every checked pose, "
        "its twists are independent and its constraint wrenches (their reciprocal) lie in the target system. "
        "Every joint of a kept limb may carry the motor; its row of J^-1 comes from the limb's twists. "
        "Four limbs form a mechanism when their constraint wrenches together span the target system (mobility "
        "4, motion type 2R2T, no parasitic motion) and J^-1 is triangular in some order of the outputs with a "
        "diagonal of one sign over the workspace (uncoupled); fully isotropic when every row is a constant "
        "multiple of one output. Interchangeable limbs (same constraint type, row pattern, motor on the base or "
        "not) form a class; a family is a choice of classes, shown by its simplest member."),
        ctx.para("; ".join(summary_lines(syn)) + "."),
        ctx.table(["limb type (joints grouped) and its constraint", "limb types kept"],
                  list(d["kept_by_type"].items()),
                  "Limbs kept by the constraint filter (F: the force along z through O', C: the couple, FC: both)"),
        ctx.table(["rejected because", "limb types"], sorted(d["rejected"].items())),
        ctx.table(["", *[f"{k} motors on the base" for k in range(5)]],
                  [["fully isotropic families", *[base[(True, k)] for k in range(5)]],
                   ["uncoupled, not isotropic", *[base[(False, k)] for k in range(5)]]],
                  "Families by the number of motors on the base: no fully-isotropic family has all four motors on "
                  "the base (the beta motor then rides on a moving link, as in the project's design)"),
        ctx.table(HEADER, [_cells(k, m) for k, m in enumerate(syn.mechanisms[:12], 1)],
                  "The best-ranked fully-isotropic families (ranking: isotropic, motors on the base, motors near "
                  "the base, isotropic rows, conditioning, fewer joints, fewer redundant constraints)"),
        ctx.table(HEADER, [_cells(k, m) for k, m in enumerate(syn.mechanisms[n_iso:n_iso + 8], n_iso + 1)],
                  "The best-ranked uncoupled (not isotropic) families"),
        f'<p>All families: <a href="{ctx.rel(ctx.out_dir / "mechanisms.csv")}">mechanisms.csv</a>, '
        f'<a href="{ctx.rel(ctx.out_dir / "mechanisms.json")}">mechanisms.json</a>.</p>\n',
    ]
    found = {name: Y.family_of(syn, mem) for name, mem in Y.DESIGNS.items()}
    summary = {"limbs_enumerated": d["limbs_enumerated"], "limbs_kept": d["limbs_kept"],
               "families": len(syn.mechanisms), "isotropic_families": n_iso, "poses": poses,
               **{f"{n}_rank": (syn.mechanisms.index(m) + 1 if m else None) for n, m in found.items()}}
    return Section("".join(parts), summary)
