"""The compass biped with a constrained impact posture (issue #20): walker.toml, derivation/ and spec.py."""
