"""Research scripts of wbcomp: the experiments behind the tables of ``docs/``.

Not part of the library (nothing in ``wbcomp`` imports them). Run from the repository root,
e.g. ``python -m experiments.walking ablation --out results/walking`` or
``python -m experiments.falling --quick``.
"""
