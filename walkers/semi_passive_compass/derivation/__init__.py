"""The semi-passive compass gait's derivation in SymPy: compass_gait's Lagrangian and impact with the
ankle torque's generalised force; outputs.py is what the derive core reads of it."""
