"""The walkers rimless builds, one folder each: walker.toml (the table), derivation/ (SymPy) and
spec.py (what codegen generates). The pipeline loads a walker by name; nothing imports this package
for its contents."""
