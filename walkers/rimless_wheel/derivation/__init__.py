"""The rimless wheel's derivation in SymPy; outputs.py is what the derive core reads of it."""
