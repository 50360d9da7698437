"""The hip-spring compass gait's derivation in SymPy, from its energies; outputs.py is what the derive core reads of it."""
