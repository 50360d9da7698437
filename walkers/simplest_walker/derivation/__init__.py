"""The simplest walker's derivation in SymPy, as a limit of its Lagrangian model; outputs.py is what the derive core reads of it."""
