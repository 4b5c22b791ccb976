"""Symbolic derivation of the coupled stick-slip model (SymPy side of the pipeline).

``model`` builds T, V and the generalised forces (eqs. 2-8), ``lagrange`` applies eq. (1),
``nondim`` performs the section-3 scaling (eqs. 10-34), ``paper``/``verify`` check the printed
paper, ``codegen`` writes ``generated/``.
"""
