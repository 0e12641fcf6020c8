#!/usr/bin/python3
"""Profiles.VariantsDifferOnlyWhereTheySay: a bank profile written as a copy
of another (there is no profile inheritance) must differ from it only in the
keys it names, so a change to the base (e.g. the planner's settings in
configs/profiles/small.toml) cannot leave the copy behind unnoticed.

usage: tests/profile_variants.py SOURCE_DIR"""
import os
import sys
import tomllib

# (variant, base, the keys the variant changes on purpose)
VARIANTS = [
    ("configs/banks/door/small-planner.toml", "configs/profiles/small.toml", {"dynamics.max_epochs"}),
    ("configs/experiments/planner-diagnosis/prior-only.toml", "configs/profiles/small.toml",
     {"planner.population", "planner.sigma"}),
    ("configs/experiments/planner-diagnosis/equal-weights.toml", "configs/profiles/small.toml", {"planner.kappa"}),
    ("configs/experiments/planner-diagnosis/filtered-bc.toml", "configs/profiles/small.toml", {"planner.prior_top"}),
    ("configs/banks/halfcheetah/small-filtered-bc.toml", "configs/profiles/small.toml", {"planner.prior_top"}),
    ("configs/experiments/planner-diagnosis/filtered-bc-prior-only.toml", "configs/profiles/small.toml",
     {"planner.population", "planner.sigma", "planner.prior_top"}),
]


def flat(table, prefix=""):
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(flat(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


def main():
    src = sys.argv[1]
    failures = []
    for variant, base, changed in VARIANTS:
        with open(os.path.join(src, variant), "rb") as f:
            v = flat(tomllib.load(f))
        with open(os.path.join(src, base), "rb") as f:
            b = flat(tomllib.load(f))
        differ = {k for k in set(v) | set(b) if v.get(k) != b.get(k)}
        if differ != changed:
            failures.append(f"{variant} against {base}: expected to differ in {sorted(changed)}, "
                            f"found {sorted(differ)}")
    for f in failures:
        print("FAIL", f)
    print(f"profile_variants: {len(VARIANTS) - len(failures)} of {len(VARIANTS)} variants as declared")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
