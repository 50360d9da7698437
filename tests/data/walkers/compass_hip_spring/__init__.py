"""The compass gait with a torsional hip spring: walker.toml, derivation/ and spec.py."""
