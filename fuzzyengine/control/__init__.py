"""Controllers: behaviours, expression controllers (e.g. a force field) and the declared
selector (paper eqs. 27-29), all behind one interface."""
