"""The compass gait's derivation in SymPy, from its Lagrangian; outputs.py is what the derive core reads of it."""
