"""Studies: compositions of a model, a method and a driver (no I/O).

- :mod:`.lift`: Study A, the two-stage suspension under aerodynamic lift (harmonic balance);
- :mod:`.guideway`: Study B, one levitation point under an elastic guideway (LQR);
- :mod:`.duffing`: the Duffing oscillator (teaching, engine check);
- :mod:`.two_sided`: the generic driver that traces a range from both ends.
"""
