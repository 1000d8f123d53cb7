"""Wheel/rail contact: profiles to contact geometry, and the equivalent conicity of the standards.

Holds :mod:`~railgen.solvers.contact.profile_contact` (the contact search between wheel and rail profiles, the
geometry table a model reads), :mod:`~railgen.solvers.contact.conicity` (EN 15302 equivalent conicity) and
:mod:`~railgen.solvers.contact.contact_tables` (the tabulated contact functions of other codes, e.g. DYTSI's
``RSGEO.dat``).  May use the modules of :mod:`railgen.solvers` itself and the contract, units and geometry layers below
it; nothing of the other topics.
"""
