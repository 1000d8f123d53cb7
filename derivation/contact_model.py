"""How the wheel/rail contact is modelled beyond a level's own assumptions: the ``[contact]`` table of a vehicle
description.

The thesis takes constant Kalker coefficients, keeps the spin moment and puts the contact points at +-a (A.6.18,
A.8).  A peer code, or a user with a contact table, may have the coefficients follow the contact (each wheel's
ellipse and Kalker's C_ij at its contact position), no spin moment, and the contact points where the table puts
them.  A :class:`ContactModel` says which; :func:`railgen.derivation.levels.derive` and the vehicle assembly take
it, and the manifest records it with the assumptions it makes or lifts.

No sympy here: descriptions are read without it.
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ContactModel", "THESIS_CONTACT", "CREEP_COEFFICIENTS", "CONTACT_POSITIONS", "ROLL_LEVERS"]

#: where the creep coefficients come from: ``constant`` (the description's f11, f12, f22, f33, the thesis's), or
#: ``table`` (each wheel's from the geometry table at its contact: f33 = G a b C11, f11 = G a b C22,
#: f12 = G (a b)^(3/2) C23, f22 = G (a b)^2 C33, Kalker's linear theory with the ellipse a, b of the table)
CREEP_COEFFICIENTS = ("constant", "table")
#: where the contact points are: ``nominal`` (at +-a from the centre: the thesis's ``no_contact_shift``), or
#: ``table`` (at the table's aw_L, aw_R, in the creepages, the moments and the normal-load problem)
CONTACT_POSITIONS = ("nominal", "table")
#: the levers of the contact forces in the normal-load problem's roll balance (see :class:`ContactModel`)
ROLL_LEVERS = ("exact", "lateral")


@dataclass(frozen=True)
class ContactModel:
    """How the wheel/rail contact enters a model beyond the level's own assumptions.

    Attributes
    ----------
    creep_coefficients : {"constant", "table"}
        :data:`CREEP_COEFFICIENTS`.  ``table`` needs the ``general`` level and a table with each wheel's a, b, C11,
        C22, C23 (and C33 with the spin moment): :data:`railgen.geometry.CREEP_COLUMNS`.
    spin_moment : bool
        Keep the spin creep moment M'_z = f12 xi_y - f22 xi_sp (A.8.3); without it M'_z = 0 (as DYTSI, and many
        codes after Shen, Hedrick and Elkins, have it), while the spin still acts in F'_y.
    contact_position : {"nominal", "table"}
        :data:`CONTACT_POSITIONS`.  ``table`` needs the ``general`` level and the table's aw_L, aw_R.
    roll_lever : {"exact", "lateral"}
        With the contact points at their table positions: the levers of the contact forces in the wheelset's roll
        balance, which shares the load between the wheels (the normal-load problem, A.4).  ``exact``: the contact
        points aw sideways and r below the axle; ``lateral``: sideways only, the lateral contact forces' lever r
        left out, as DYTSI's wheelset roll equation has it (WheelSetComponent.cpp:705-709) -- a peer's
        simplification, there to compare with it (:data:`ROLL_LEVERS`).
    """

    creep_coefficients: str = "constant"
    spin_moment: bool = True
    contact_position: str = "nominal"
    roll_lever: str = "exact"

    def __post_init__(self):
        if self.creep_coefficients not in CREEP_COEFFICIENTS:
            raise ValueError(f"creep_coefficients {self.creep_coefficients!r}: use "
                             f"{' or '.join(CREEP_COEFFICIENTS)}")
        if self.contact_position not in CONTACT_POSITIONS:
            raise ValueError(f"contact_position {self.contact_position!r}: use {' or '.join(CONTACT_POSITIONS)}")
        if not isinstance(self.spin_moment, bool):
            raise ValueError(f"spin_moment {self.spin_moment!r}: use true or false")
        if self.roll_lever not in ROLL_LEVERS:
            raise ValueError(f"roll_lever {self.roll_lever!r}: use {' or '.join(ROLL_LEVERS)}")
        if self.roll_lever != "exact" and self.contact_position != "table":
            raise ValueError("roll_lever = \"lateral\" is an option of the contact points at their table "
                             "positions: set contact_position = \"table\"")

    @property
    def thesis(self) -> bool:
        """The thesis's contact: constant coefficients, the spin moment, the contact points at +-a."""
        return self == THESIS_CONTACT

    @property
    def needs_general(self) -> bool:
        """Whether this contact needs the ``general`` level (a contact that follows a table)."""
        return self.creep_coefficients == "table" or self.contact_position == "table"

    def geometry_columns(self) -> tuple:
        """The geometry columns a model with this contact reads beyond the base ones
        (:mod:`railgen.geometry`)."""
        cols = ()
        if self.contact_position == "table":
            cols += ("aw_L", "aw_R")
        if self.creep_coefficients == "table":
            cols += ("a_L", "b_L", "C11_L", "C22_L", "C23_L", "a_R", "b_R", "C11_R", "C22_R", "C23_R")
            if self.spin_moment:
                cols += ("C33_L", "C33_R")
        return cols

    def assumptions(self) -> tuple:
        """What this contact assumes or lifts, as (name, statement, source) triples for the manifest; empty for
        the thesis's contact."""
        out = []
        if self.creep_coefficients == "table":
            out.append(("creep_coefficients_from_table",
                        "Kalker's linear coefficients of each wheel at its contact, from the table's ellipse a, b and "
                        "C_ij (at the normal load the table was made for) and the shear modulus G: f33 = G a b C11, "
                        "f11 = G a b C22, f12 = G (ab)^(3/2) C23, f22 = G (ab)^2 C33", "Kalker (1967); A.8.1-A.8.3"))
        if not self.spin_moment:
            out.append(("no_spin_moment", "the spin creep moment M'_z is neglected (the spin acts in F'_y only)",
                        "A.8.3 without M'_z"))
        if self.roll_lever == "lateral":
            out.append(("normal_loads_without_radius_lever",
                        "in the roll balance that shares the load between the wheels, the lateral contact forces "
                        "act without their lever r (the contact points taken at the axle's height), as DYTSI",
                        "DYTSI WheelSetComponent.cpp:705-709 (not A.4)"))
        if self.contact_position == "table":
            out.append(("contact_points_from_table",
                        "the contact points at the table's lateral positions aw_L, aw_R (a - s_L, a + s_R), in the "
                        "creepages, the creep forces' moments and the normal-load problem, whose exact solution is "
                        "kept (lifts no_contact_shift and one_wheel_on_flange)", "A.3.6b, A.4"))
        return tuple(out)

    def to_dict(self) -> dict:
        return {"creep_coefficients": self.creep_coefficients, "spin_moment": self.spin_moment,
                "contact_position": self.contact_position, "roll_lever": self.roll_lever}


#: the thesis's contact
THESIS_CONTACT = ContactModel()
