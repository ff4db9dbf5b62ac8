"""Fuzzy sets and operators as vectorised kernels: membership shapes, t-norms and s-norms,
defuzzifiers; one per name, its equation in its docstring."""
