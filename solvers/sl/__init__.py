"""Statistical linearization (Chapter 4): equivalent gains, the self-consistency condition, its branch in speed.

Holds the gains (:mod:`~railgen.solvers.sl.describing`, :mod:`~railgen.solvers.sl.gaussian_gains`,
:mod:`~railgen.solvers.sl.wheel_rail_gains`, :mod:`~railgen.solvers.sl.geometry_gains`,
:mod:`~railgen.solvers.sl.geometry_recovery`), the solvers of the condition sigma = S(sigma)
(:mod:`~railgen.solvers.sl.fixed_point`) and of its branch (:mod:`~railgen.solvers.sl.continuation`), the two routes
(:mod:`~railgen.solvers.sl.equivalent_linear`: the equivalent-linear system and the thesis's tables route;
:mod:`~railgen.solvers.sl.element_sl`: the elements of any level) with the route chosen in
:mod:`~railgen.solvers.sl.statlin`, the response of a solved system (:mod:`~railgen.solvers.sl.sl_response`) and the
validation oscillators with exact answers (:mod:`~railgen.solvers.sl.oscillators`).  May use
:mod:`railgen.solvers.simulation` (the element route simulates its elements' inputs), :mod:`railgen.solvers.contact`
and the modules of :mod:`railgen.solvers` itself.
"""
