"""The passive compass gait of Goswami, Thuilot & Espiau (1998): walker.toml, derivation/ and spec.py."""
