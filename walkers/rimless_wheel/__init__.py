"""The rimless wheel of Asano's paper: walker.toml, derivation/ and spec.py."""
