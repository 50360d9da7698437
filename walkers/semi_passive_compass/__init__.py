"""The semi-passive compass gait: compass_gait's biped driven as Asano drives the rimless wheel (an
ankle torque u0 held for T_set after each heelstrike): walker.toml, derivation/ and spec.py."""
