"""Garcia, Chatterjee, Ruina & Coleman's simplest walking model (1998): walker.toml, derivation/ and spec.py."""
