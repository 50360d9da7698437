"""The constrained compass biped's derivation in SymPy, from the compass gait's two-degree-of-freedom
Lagrangian; reduction.py proves what its zero dynamics is; outputs.py is what the derive core reads."""
