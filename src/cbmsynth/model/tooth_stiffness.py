"""Mesh stiffness of one spur tooth pair by the potential-energy method (PEM), healthy and with a
local fault (root crack, spall, chipped / broken tooth), and the virtual (Tredgold) spur pair of a
spiral-bevel pair.

Method
------
Each tooth is a non-uniform cantilever loaded at the contact point by the normal force ``F``
along the line of action. Its strain energies of bending, shear and axial compression give
(Yang & Lin, "Potential energy method for the prediction of gear mesh stiffness", J. Mech.
Transm. Autom. Des. 109 (1987) 189-196; Tian, "Dynamic simulation for system response of gearbox
including localized gear faults", MSc thesis, U. Alberta, 2004; Wu, Zuo & Parey, "Simulation of
spur gear dynamics and estimation of fault growth", J. Sound Vib. 317 (2008) 608-624)::

    1/k_b = int (M(x) / F)^2 / (E I_x) dx,   M = F cos(a1) (x_c - x) - F sin(a1) y_c
    1/k_s = int 1.2 cos^2(a1) / (G A_x) dx
    1/k_a = int sin^2(a1) / (E A_x) dx

over the sections ``x`` from the tooth root to the contact point ``(x_c, y_c)`` (``x`` along the
tooth centreline from the gear centre, ``y`` across it), with ``A_x = 2 h_x L``,
``I_x = (2 h_x)^3 L / 12`` for the half thickness ``h_x`` and face width ``L``, and ``a1`` the
angle between the force and the normal to the centreline (Tian's ``alpha_1``). The Hertzian
contact stiffness is constant along the path (Yang & Sun, "A rotary model for spur gear
dynamics", J. Mech. Trans. Autom. Des. 107 (1985) 529-535, as used by Tian 2004)::

    k_h = pi E L / (4 (1 - nu^2))      (same material; see :func:`hertz_stiffness`)

and the fillet-foundation (gear body) stiffness ``k_f`` is Sainsot, Velex & Duverger, "Contribution
of gear body to tooth deflections - a new bidimensional analytical formula", J. Mech. Des. 126
(2004) 748-752, included when the gear has a hub bore radius. One pair::

    1/k = 1/k_h + sum over pinion and gear of (1/k_b + 1/k_s + 1/k_a + 1/k_f)

Conventions
-----------
* SI units (m, N/m, rad, Pa).
* The **pinion drives**. A contact position is the roll position ``x`` in ``[0, 1]`` of ONE tooth
  pair along its path of contact: ``x = 0`` at engagement (the driving pinion's start of active
  profile, near its root, where the gear's tip circle cuts the line of action) and ``x = 1`` at
  release (the pinion's tip). The pinion's roll distance from its base tangent point is
  ``s_p = s_start + x g_alpha`` (``g_alpha`` the length of the path of contact).
* All functions are vectorised over ``positions`` (any shape); results have the same shape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from numbers import Real

import numpy as np

from cbmsynth.config.validation import NonNegativeFloat, PositiveFloat, Probability, check
from cbmsynth.errors import InputError

__all__ = [
    "DEFAULT_CRACK_ANGLE",
    "SpurGear",
    "EquivalentSpurPair",
    "ContactAngles",
    "ToothCompliance",
    "equivalent_spur_gears",
    "path_of_contact",
    "contact_ratio",
    "contact_angles",
    "cantilever_compliance",
    "fillet_foundation_compliance",
    "single_tooth_compliance",
    "hertz_stiffness",
    "max_crack_depth",
    "pair_stiffness",
    "stiffness_loss",
]

#: Crack angle to the tooth centreline (rad): 45 deg, the value of Tian 2004 and Wu et al. 2008.
DEFAULT_CRACK_ANGLE = math.radians(45.0)
#: Shear correction factor of a rectangular section in the shear energy (Tian 2004: 1.2).
_SHEAR_FACTOR = 1.2
#: Gauss-Legendre points per integration sub-interval; the integrands are smooth on each piece
#: (the crack tip is a sub-interval end), so 20 points already give ~1e-12 relative accuracy for
#: the involute tooth; 40 leave a margin (the tests compare with scipy's adaptive quad).
_N_GAUSS = 40
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_N_GAUSS)

# Sainsot et al. 2004, coefficient table: X_i = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f + E h_f + F
# for X = L*, M*, P*, Q* (fitted over 1.4 <= h_f <= 7 and 0.01 <= theta_f <= 0.12 rad).
_SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}

_FAULTS = ("crack", "spall", "chip")
_MEMBERS = ("pinion", "gear")
_SIZE_KEYS = {"crack": ({"depth"}, {"angle"}), "spall": ({"length", "width"}, {"start"}),
              "chip": ({"fraction"}, set())}


# --------------------------------------------------------------------------- input checks
def _positions(value) -> np.ndarray:
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError("positions", "must be numbers in [0, 1]", value) from None
    if not np.all(np.isfinite(x)) or np.any(x < 0.0) or np.any(x > 1.0):
        raise InputError("positions", "roll positions must lie in [0, 1] (engagement -> release)",
                         value)
    return x


# --------------------------------------------------------------------------- gear data
@dataclass(frozen=True)
class SpurGear:
    """A standard (unshifted) involute spur gear cut by a rack with a full-radius tip fillet.

    Attributes
    ----------
    teeth : float
        Number of teeth ``z`` (> 1; non-integer allowed for a virtual gear).
    module : float
        Module ``m``, m.
    pressure_angle : float
        Pressure angle of the basic rack ``alpha_0``, rad, in (0, pi/4).
    face_width : float
        Face width ``L``, m.
    youngs : float
        Young's modulus ``E``, Pa.
    poisson : float
        Poisson ratio ``nu``, in (0, 0.5).
    addendum_coeff : float
        Addendum ``h_a* `` (tip radius ``r + h_a* m``), default 1.
    dedendum_coeff : float
        Dedendum ``h_f*`` (root radius ``r - h_f* m``), default 1.25 (ISO 53 basic rack); the rack
        tip fillet radius is the largest that fits, ``rho* = (h_f* - h_a*) / (1 - sin alpha_0)``
        (0.38 for the ISO 53 rack A).
    hub_bore_radius : float or None
        Hub bore radius ``r_int``, m. When given, the fillet-foundation compliance of Sainsot et
        al. 2004 is included; when None the foundation is rigid (Tian 2004; Wu et al. 2008).
    beam_start : {"root", "base"}
        Where the cantilever starts. "base": at the base circle, the model of Yang & Lin 1987,
        Tian 2004 and Wu et al. 2008 (good only when the root circle is near the base circle).
        "root" (default): at the root circle -- below the base circle a constant-thickness
        segment of the base-circle tooth thickness, above it the involute only (ASSUMPTION, the
        kind of correction later PEM papers make when root and base circles differ; the fillet
        curve itself is not modelled). Needed for gears of many teeth (``z > ~42``, root circle
        above the base circle), where "base" would treat the solid rim between the base and root
        circles as a slender tooth (for the OH-58C virtual bevel gear, 558 teeth, "base" gives a
        7x lower pair stiffness).

    Raises
    ------
    InputError
        If a value is out of range (teeth <= 1, pressure angle outside (0, pi/4), Poisson ratio
        outside (0, 0.5), dedendum not above the addendum, root circle or hub bore impossible,
        unknown ``beam_start``) or the tooth is pointed.
    """

    teeth: float
    module: float
    pressure_angle: float
    face_width: float
    youngs: float
    poisson: float
    addendum_coeff: float = 1.0
    dedendum_coeff: float = 1.25
    hub_bore_radius: float | None = None
    beam_start: str = "root"

    def __post_init__(self):
        z = check("teeth", self.teeth, PositiveFloat)
        if z <= 1.0:
            raise InputError("teeth", "must exceed 1", self.teeth)
        check("module", self.module, PositiveFloat)
        a0 = check("pressure_angle", self.pressure_angle, PositiveFloat)
        if a0 >= math.pi / 4:
            raise InputError("pressure_angle", "must lie in (0, pi/4) rad", self.pressure_angle)
        check("face_width", self.face_width, PositiveFloat)
        check("youngs", self.youngs, PositiveFloat)
        nu = check("poisson", self.poisson, PositiveFloat)
        if nu >= 0.5:
            raise InputError("poisson", "must lie in (0, 0.5)", self.poisson)
        check("addendum_coeff", self.addendum_coeff, PositiveFloat)
        hf = check("dedendum_coeff", self.dedendum_coeff, PositiveFloat)
        if hf <= self.addendum_coeff:
            raise InputError("dedendum_coeff", "must exceed addendum_coeff (tip clearance > 0)",
                             self.dedendum_coeff)
        if self.root_radius <= 0.0:
            raise InputError("dedendum_coeff", "root circle radius must be positive",
                             self.dedendum_coeff)
        if self.hub_bore_radius is not None:
            rb = check("hub_bore_radius", self.hub_bore_radius, PositiveFloat)
            if rb >= self.root_radius:
                raise InputError("hub_bore_radius", "must be smaller than the root radius",
                                 self.hub_bore_radius)
        if self.beam_start not in ("root", "base"):
            raise InputError("beam_start", "must be 'root' or 'base'", self.beam_start)
        if self.tip_half_thickness <= 0.0:
            raise InputError("teeth", "tooth is pointed (tip thickness <= 0)", self.teeth)

    # geometry, m / rad
    @property
    def pitch_radius(self) -> float:
        """Pitch-circle radius ``r = z m / 2``, m."""
        return 0.5 * self.teeth * self.module

    @property
    def base_radius(self) -> float:
        """Base-circle radius ``r_b = r cos(alpha_0)``, m."""
        return self.pitch_radius * math.cos(self.pressure_angle)

    @property
    def tip_radius(self) -> float:
        """Tip-circle radius ``r + h_a* m``, m."""
        return self.pitch_radius + self.addendum_coeff * self.module

    @property
    def root_radius(self) -> float:
        """Root-circle radius ``r - h_f* m``, m."""
        return self.pitch_radius - self.dedendum_coeff * self.module

    @property
    def shear_modulus(self) -> float:
        """Shear modulus ``G = E / (2 (1 + nu))``, Pa."""
        return self.youngs / (2.0 * (1.0 + self.poisson))

    @property
    def base_half_angle(self) -> float:
        """Half the angle the tooth subtends on the base circle, ``alpha_2 = pi/(2z) + inv a0``
        (rad; Tian 2004 notation)."""
        a0 = self.pressure_angle
        return math.pi / (2.0 * self.teeth) + math.tan(a0) - a0

    @property
    def root_half_angle(self) -> float:
        """Half angle ``theta_f`` of the tooth on the root circle (rad), where the fillet meets it.

        The rack's root-forming tip flat, of width ``pi m/2 - 2 h_f* m tan a0 - 2 rho (1 - sin a0)
        / cos a0`` at the tip line, rolls on the pitch circle and so spans ``flat / r`` of the
        root circle; the tooth takes the rest of the ``2 pi / z`` pitch angle.
        """
        a0 = self.pressure_angle
        rho = self.rack_tip_radius_coeff
        term = 2 * self.dedendum_coeff * math.tan(a0) + 2 * rho * (1 - math.sin(a0)) / math.cos(a0)
        return (math.pi / 2 + term) / self.teeth

    @property
    def rack_tip_radius_coeff(self) -> float:
        """Rack tip fillet radius coefficient ``rho* = (h_f* - h_a*) / (1 - sin alpha_0)``.

        Times the module ``m`` it is the fillet radius, m (dimensionless).
        """
        return (self.dedendum_coeff - self.addendum_coeff) / (1.0 - math.sin(self.pressure_angle))

    @property
    def tip_half_thickness(self) -> float:
        """Half the chord of the tooth at the tip circle, m (> 0 unless the tooth is pointed)."""
        at = math.acos(self.base_radius / self.tip_radius)
        return self.tip_radius * math.sin(self.base_half_angle - (math.tan(at) - at))


# --------------------------------------------------------------------------- tooth geometry
def _involute_xy(gear: SpurGear, phi):
    """Point of the loaded flank whose line of action touches the base circle at polar angle
    ``phi`` (from the tooth centreline): ``x = r_b [cos phi - (a2 - phi) sin phi]``,
    ``h = r_b [sin phi + (a2 - phi) cos phi]`` and ``-dx/dphi = r_b (a2 - phi) cos phi``
    (Tian 2004's parametrisation, his integration variable ``alpha`` being ``phi``)."""
    rb, a2 = gear.base_radius, gear.base_half_angle
    u = a2 - phi
    x = rb * (np.cos(phi) - u * np.sin(phi))
    h = rb * (np.sin(phi) + u * np.cos(phi))
    jac = rb * u * np.cos(phi)
    return x, h, jac


def _phi_at_radius(gear: SpurGear, r):
    """Involute parameter ``phi`` of the flank point at radius ``r >= r_b``."""
    return gear.base_half_angle - np.sqrt(np.maximum((np.asarray(r) / gear.base_radius) ** 2
                                                     - 1.0, 0.0))


def _beam_root(gear: SpurGear):
    """(x_root, h_root, phi_start, straight) of the cantilever model (see ``beam_start``).

    ``straight`` is ``(x_f, x_b, h_b)`` for the constant-thickness segment below the base circle,
    or None.
    """
    rb, a2 = gear.base_radius, gear.base_half_angle
    hb, xb = rb * math.sin(a2), rb * math.cos(a2)
    rf = gear.root_radius
    if gear.beam_start == "base":
        return xb, hb, a2, None
    if rf < rb:
        xf = math.sqrt(rf * rf - hb * hb)
        return xf, hb, a2, (xf, xb, hb)
    phi0 = float(_phi_at_radius(gear, rf))
    x0, h0, _ = _involute_xy(gear, phi0)
    return float(x0), float(h0), phi0, None


def _gauss(a, b):
    """Gauss-Legendre nodes and weights on [a, b] (arrays broadcast; nodes on a new last axis)."""
    a = np.asarray(a, dtype=float)[..., None]
    b = np.asarray(b, dtype=float)[..., None]
    half = 0.5 * (b - a)
    return a + half * (_GL_X + 1.0), half * _GL_W


# --------------------------------------------------------------------------- virtual spur pair
@dataclass(frozen=True)
class EquivalentSpurPair:
    """Virtual spur pair of a spiral-bevel pair at the mean point.

    Attributes
    ----------
    pinion, gear : SpurGear
        The virtual spur gears in the NORMAL section (``z_vn`` teeth, normal module, normal
        pressure angle), used for the tooth stiffness.
    virtual_teeth : tuple of float
        Transverse virtual (Tredgold) tooth numbers ``z_v = z / cos(delta)``.
    normal_virtual_teeth : tuple of float
        ``z_vn = z_v / cos^3(psi)``.
    normal_module, transverse_module : float
        ``m_mn = d_m1 cos(psi) / z_1`` and ``m_mt = d_m1 / z_1``, m.
    transverse_pressure_angle : float
        ``alpha_vt = atan(tan(alpha_n) / cos(psi))``, rad.
    transverse_contact_ratio : float
        Transverse contact ratio ``eps_va`` of the transverse virtual cylindrical pair.
    normal_contact_ratio : float
        Contact ratio of the normal-section virtual spur pair (:func:`contact_ratio` of
        ``pinion, gear``); it sets the roll cycle of :func:`pair_stiffness`.
    """

    pinion: SpurGear
    gear: SpurGear
    virtual_teeth: tuple
    normal_virtual_teeth: tuple
    normal_module: float
    transverse_module: float
    transverse_pressure_angle: float
    transverse_contact_ratio: float
    normal_contact_ratio: float


def equivalent_spur_gears(teeth, mean_diameters, pitch_angles_deg, normal_pressure_angle_deg,
                          spiral_angle_deg, face_width, youngs, poisson, *, addendum_coeff=1.0,
                          dedendum_coeff=1.25, hub_bore_radii=(None, None),
                          beam_start="root") -> EquivalentSpurPair:
    """Virtual spur pair of a spiral-bevel pair at the mean point of the face width.

    Tredgold's approximation: the tooth at the mean point is that of a cylindrical gear whose
    pitch radius is the back-cone distance ``r_v = r_m / cos(delta)``, so ``z_v = z / cos(delta)``
    (ISO 10300-1, "virtual cylindrical gears"; Litvin & Fuentes, "Gear Geometry and Applied
    Theory", 2nd ed., Cambridge University Press, 2004, on Tredgold's approximation). The spiral
    is then removed as for a helical gear: the tooth seen in the normal section is that of a spur
    gear of ``z_vn = z_v / cos^3(psi)`` teeth (the textbook helical-gear approximation
    ``z_n = z / cos^3(beta)``, used here; ISO 10300-1's ``z_v / (cos^2(beta_vb) cos(beta_m))``
    gives 3.8 % fewer teeth at a 30 deg spiral) with the normal module ``m_mn = d_m cos(psi) / z``
    and the normal pressure angle.

    WHICH IS USED: the normal-section pair for the tooth stiffness, because the bending,
    shear and compression of a helical/spiral tooth act on its normal section (ISO 6336-1 takes
    the single stiffness of a helical pair from the normal-section virtual spur gears, per unit
    face width); the stiffness is taken over the face width ``b`` as given (ASSUMPTION: the
    ``1/cos(psi)`` longer contact lines and the ``cos(psi)`` load projection cancel to first
    order, as in ISO 6336-1's ``c' = c'_th C_M C_R C_B cos(beta)`` per unit width). The
    transverse contact ratio is also returned for the transverse virtual pair, the ISO 10300
    quantity. The face (overlap) contact of the spiral teeth, which smooths the mesh stiffness
    of the real pair, is not in a spur model.

    Parameters
    ----------
    teeth : (int, int)
        Pinion, gear tooth numbers.
    mean_diameters : (float, float)
        Mean pitch diameters, m. The module is taken from the PINION's (``m_mt = d_m1 / z_1``);
        the gear's must agree within 5 % (it is otherwise unused: ``r_v2 = z_v2 m_mt / 2``).
    pitch_angles_deg : (float, float)
        Pitch cone angles, degrees.
    normal_pressure_angle_deg, spiral_angle_deg : float
        Normal pressure angle and mean spiral angle, degrees.
    face_width, youngs, poisson : float
        Face width (m), Young's modulus (Pa), Poisson ratio, for both members.
    addendum_coeff, dedendum_coeff : float
        Mean addendum / dedendum in normal modules (1 and 1.25: ASSUMPTION, equal-addendum teeth;
        Gleason spiral bevels are usually long-addendum pinions).
    hub_bore_radii : (float or None, float or None)
        Bore radii of the VIRTUAL gears for the fillet-foundation term, m.
    beam_start : {"root", "base"}
        See :class:`SpurGear`.

    Returns
    -------
    EquivalentSpurPair
        The normal-section virtual spur pair, the transverse virtual tooth numbers, modules,
        pressure angle and both contact ratios.

    Raises
    ------
    InputError
        Arguments that are not pairs of numbers, a non-positive tooth count or diameter, mean
        diameters disagreeing by more than 5 %, a
        pitch angle outside (0, 90) deg, a spiral angle outside [0, 60) deg, or virtual gears
        that :class:`SpurGear` refuses.
    """
    try:
        z1, z2 = (float(t) for t in teeth)
        d1, d2 = (float(d) for d in mean_diameters)
        g1, g2 = (math.radians(float(g)) for g in pitch_angles_deg)
    except (TypeError, ValueError):
        raise InputError("teeth/mean_diameters/pitch_angles_deg", "must be pairs of numbers",
                         (teeth, mean_diameters, pitch_angles_deg)) from None
    for field, val in (("teeth", z1), ("teeth", z2), ("mean_diameters", d1),
                       ("mean_diameters", d2)):
        check(field, val, PositiveFloat)
    for val in (g1, g2):
        if not 0.0 < val < math.pi / 2:
            raise InputError("pitch_angles_deg", "must lie in (0, 90) deg", pitch_angles_deg)
    an = math.radians(
        check("normal_pressure_angle_deg", normal_pressure_angle_deg, PositiveFloat)
    )
    psi_deg = check("spiral_angle_deg", spiral_angle_deg, NonNegativeFloat)
    if psi_deg >= 60.0:
        raise InputError("spiral_angle_deg", "must lie in [0, 60) deg", spiral_angle_deg)
    psi = math.radians(psi_deg)
    m_mt = d1 / z1
    if abs(d2 / z2 - m_mt) > 0.05 * m_mt:
        raise InputError("mean_diameters", "pinion and gear give modules more than 5 % apart",
                         mean_diameters)
    m_mn = m_mt * math.cos(psi)
    zv = (z1 / math.cos(g1), z2 / math.cos(g2))
    zvn = tuple(z / math.cos(psi) ** 3 for z in zv)
    a_vt = math.atan(math.tan(an) / math.cos(psi))

    # transverse virtual pair (ISO 10300-1 style, no profile shift): addendum h_a* m_mn
    rv = [0.5 * z * m_mt for z in zv]
    rvb = [r * math.cos(a_vt) for r in rv]
    rva = [r + addendum_coeff * m_mn for r in rv]
    g_va = (math.sqrt(rva[0] ** 2 - rvb[0] ** 2) + math.sqrt(rva[1] ** 2 - rvb[1] ** 2)
            - (rv[0] + rv[1]) * math.sin(a_vt))
    eps_va = g_va / (math.pi * m_mt * math.cos(a_vt))

    common = dict(module=m_mn, pressure_angle=an, face_width=face_width, youngs=youngs,
                  poisson=poisson, addendum_coeff=addendum_coeff, dedendum_coeff=dedendum_coeff,
                  beam_start=beam_start)
    pin = SpurGear(teeth=zvn[0], hub_bore_radius=hub_bore_radii[0], **common)
    gear = SpurGear(teeth=zvn[1], hub_bore_radius=hub_bore_radii[1], **common)
    return EquivalentSpurPair(pinion=pin, gear=gear, virtual_teeth=zv, normal_virtual_teeth=zvn,
                              normal_module=m_mn, transverse_module=m_mt,
                              transverse_pressure_angle=a_vt, transverse_contact_ratio=eps_va,
                              normal_contact_ratio=contact_ratio(pin, gear))


# --------------------------------------------------------------------------- path of contact
def _check_pair(pinion: SpurGear, gear: SpurGear):
    if not isinstance(pinion, SpurGear):
        raise InputError("pinion", "must be a SpurGear", pinion)
    if not isinstance(gear, SpurGear):
        raise InputError("gear", "must be a SpurGear", gear)
    if (abs(pinion.module - gear.module) > 1e-9 * pinion.module
            or abs(pinion.pressure_angle - gear.pressure_angle) > 1e-12):
        raise InputError("gear", "module and pressure angle must equal the pinion's",
                         (gear.module, gear.pressure_angle))


def path_of_contact(pinion: SpurGear, gear: SpurGear) -> tuple[float, float]:
    """Start and length of the path of contact at the standard centre distance.

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair, of equal module and pressure angle.

    Returns
    -------
    s_start : float
        Pinion roll distance (from its base tangent point along the line of action) at
        engagement, ``a sin(a0) - sqrt(r_a2^2 - r_b2^2)``, m.
    g_alpha : float
        Length of the path of contact, m.

    Raises
    ------
    InputError
        If either member is not a :class:`SpurGear`, their modules or pressure angles differ,
        or a tip passes the other member's base tangent point (interference).
    """
    _check_pair(pinion, gear)
    a = pinion.pitch_radius + gear.pitch_radius
    a0 = pinion.pressure_angle
    e1 = math.sqrt(pinion.tip_radius ** 2 - pinion.base_radius ** 2)
    e2 = math.sqrt(gear.tip_radius ** 2 - gear.base_radius ** 2)
    s_start = a * math.sin(a0) - e2
    if s_start <= 0.0 or a * math.sin(a0) - e1 <= 0.0:
        raise InputError("teeth", "the tip of one gear passes the other's base tangent point "
                         "(interference); use more teeth", (pinion.teeth, gear.teeth))
    return s_start, e1 + e2 - a * math.sin(a0)


def contact_ratio(pinion: SpurGear, gear: SpurGear) -> float:
    """Transverse contact ratio ``g_alpha / p_b`` of the spur pair (``p_b = pi m cos a0``).

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair, of equal module and pressure angle, at the standard centre distance.

    Returns
    -------
    float
        The contact ratio (dimensionless; mean number of tooth pairs in contact).

    Raises
    ------
    InputError
        If the members are not a valid pair (:func:`path_of_contact`).
    """
    _, g = path_of_contact(pinion, gear)
    return g / (math.pi * pinion.module * math.cos(pinion.pressure_angle))


@dataclass(frozen=True)
class ContactAngles:
    """Angles of the contact point of one tooth pair, arrays shaped like ``positions``.

    Attributes
    ----------
    pressure_pinion, pressure_gear : numpy.ndarray
        Pressure (profile) angle at the contact point on each member, ``tan a = s / r_b``, rad.
    load_pinion, load_gear : numpy.ndarray
        Tian's ``alpha_1``: angle between the contact force and the normal to that tooth's
        centreline, ``tan(a) - alpha_2``, rad (its force has components ``F cos a1`` in bending
        and ``F sin a1`` in compression).
    roll_pinion, roll_gear : numpy.ndarray
        Roll distances from each base tangent point along the line of action, m.
    """

    pressure_pinion: np.ndarray
    pressure_gear: np.ndarray
    load_pinion: np.ndarray
    load_gear: np.ndarray
    roll_pinion: np.ndarray
    roll_gear: np.ndarray


def contact_angles(pinion: SpurGear, gear: SpurGear, positions) -> ContactAngles:
    """Angular positions of the contact point at roll positions ``positions`` in [0, 1].

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair.
    positions : array_like
        Roll positions along the path of contact, 0 at engagement, 1 at release.

    Returns
    -------
    ContactAngles
        Pressure and load angles (rad) and roll distances (m), shaped like ``positions``.

    Raises
    ------
    InputError
        If a position is outside [0, 1] or the pair is invalid (:func:`path_of_contact`).
    """
    x = _positions(positions)
    s0, g = path_of_contact(pinion, gear)
    a = pinion.pitch_radius + gear.pitch_radius
    s1 = s0 + x * g
    s2 = a * math.sin(pinion.pressure_angle) - s1
    p1 = np.arctan(s1 / pinion.base_radius)
    p2 = np.arctan(s2 / gear.base_radius)
    return ContactAngles(pressure_pinion=p1, pressure_gear=p2,
                         load_pinion=np.tan(p1) - pinion.base_half_angle,
                         load_gear=np.tan(p2) - gear.base_half_angle,
                         roll_pinion=s1, roll_gear=s2)


# --------------------------------------------------------------------------- PEM integrals
def cantilever_compliance(x, weights, half_thickness, x_load, y_load, load_angle, youngs,
                          poisson, width, loaded_half_thickness=None):
    """Bending, shear and axial compliances of a cantilever by its strain energy (PEM).

    Quadrature over the sections between the root and the load point (Tian 2004)::

        1/k_b = sum w [(x_load - x) cos a1 - y_load sin a1]^2 / (E I)
        1/k_s = sum w 1.2 cos^2 a1 / (G A),     1/k_a = sum w sin^2 a1 / (E A)

    with ``A = (h + h') L`` and ``I = (h + h')^3 L / 12`` for a section extending from ``-h`` to
    ``h'`` across the centreline (``h' = h`` unless ``loaded_half_thickness`` is given: a crack
    on the loaded side, Wu et al. 2008, who neglect the shift of the neutral axis).

    Parameters
    ----------
    x, weights, half_thickness : array_like, shape (..., n)
        Section positions along the centreline (m), quadrature weights (m) and half thickness
        ``h`` (m); the leading axes broadcast with the load arguments.
    x_load, y_load, load_angle : array_like, shape (...)
        Load point (m) and Tian's ``alpha_1`` (rad).
    youngs, poisson : float
        ``E`` (Pa), ``nu``; ``G = E / (2 (1 + nu))``.
    width : array_like, shape (...)
        Face width ``L`` carrying the load, m (> 0).
    loaded_half_thickness : array_like, shape (..., n), optional
        ``h'`` of the loaded side (default ``h``).

    Returns
    -------
    (c_b, c_s, c_a) : tuple of numpy.ndarray, shape (...)
        Compliances ``1/k_b, 1/k_s, 1/k_a``, m/N.
    """
    h = np.asarray(half_thickness, dtype=float)
    hp = h if loaded_half_thickness is None else np.asarray(loaded_half_thickness, dtype=float)
    w = np.asarray(weights, dtype=float)
    a1 = np.asarray(load_angle, dtype=float)[..., None]
    L = np.asarray(width, dtype=float)[..., None]
    t = h + hp
    area = t * L
    inertia = t ** 3 * L / 12.0
    arm = (np.asarray(x_load, dtype=float)[..., None] - np.asarray(x, dtype=float)) * np.cos(a1) \
        - np.asarray(y_load, dtype=float)[..., None] * np.sin(a1)
    g = youngs / (2.0 * (1.0 + poisson))
    c_b = np.sum(w * arm ** 2 / (youngs * inertia), axis=-1)
    c_s = np.sum(w * _SHEAR_FACTOR * np.cos(a1) ** 2 / (g * area), axis=-1)
    c_a = np.sum(w * np.sin(a1) ** 2 / (youngs * area), axis=-1)
    return c_b, c_s, c_a


def fillet_foundation_compliance(gear: SpurGear, load_angle, x_load, y_load, width=None):
    """Fillet-foundation (gear body) compliance ``1/k_f`` of Sainsot, Velex & Duverger 2004::

        1/k_f = cos^2(a1) / (E L) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2(a1))]

    ``u_f``: distance from the root circle to where the line of action cuts the tooth centreline;
    ``S_f = 2 r_f theta_f`` the root thickness; ``L*, M*, P*, Q*`` their polynomial fit in
    ``h_f = r_f / r_int`` and ``theta_f`` (the paper's coefficient table). The fit covers
    ``1.4 <= h_f <= 7`` and ``0.01 <= theta_f <= 0.12`` rad; outside it is extrapolated
    (ASSUMPTION; e.g. ``theta_f = 0.16`` for a 19-tooth gear).

    Returns zeros when the gear has no ``hub_bore_radius`` (rigid foundation), m/N.

    Parameters
    ----------
    gear : SpurGear
        The loaded gear.
    load_angle : array_like
        Tian's ``alpha_1`` of the contact point (see :class:`ContactAngles`), rad.
    x_load, y_load : array_like
        Contact point along the tooth centreline (from the gear centre) and from the
        centreline, m, broadcast with ``load_angle``.
    width : array_like, optional
        Face width ``L`` (default ``gear.face_width``), m.

    Returns
    -------
    ndarray
        Foundation compliance, m/N, shaped like ``load_angle`` (zeros for a rigid foundation).
    """
    a1 = np.asarray(load_angle, dtype=float)
    if gear.hub_bore_radius is None:
        return np.zeros_like(a1)
    L = gear.face_width if width is None else np.asarray(width, dtype=float)
    rf = gear.root_radius
    hf = rf / gear.hub_bore_radius
    th = gear.root_half_angle
    X = {k: A / th ** 2 + B * hf ** 2 + C * hf / th + D / th + E * hf + F
         for k, (A, B, C, D, E, F) in _SAINSOT.items()}
    u = np.asarray(x_load) - np.asarray(y_load) * np.tan(a1) - rf
    sf = 2.0 * rf * th
    return np.cos(a1) ** 2 / (gear.youngs * L) * (
        X["L"] * (u / sf) ** 2 + X["M"] * (u / sf) + X["P"] * (1.0 + X["Q"] * np.tan(a1) ** 2))


@dataclass(frozen=True)
class ToothCompliance:
    """Compliances (m/N) of one tooth at its contact points, arrays shaped like the load angle:
    ``bending``, ``shear``, ``axial`` (PEM) and ``foundation`` (Sainsot; 0 if rigid).

    Attributes
    ----------
    bending, shear, axial : ndarray
        Potential-energy-method compliances ``1/k_b``, ``1/k_s``, ``1/k_a``, m/N.
    foundation : ndarray
        Fillet-foundation compliance ``1/k_f`` (:func:`fillet_foundation_compliance`), m/N.
    """

    bending: np.ndarray
    shear: np.ndarray
    axial: np.ndarray
    foundation: np.ndarray

    @property
    def total(self) -> np.ndarray:
        """The tooth's total compliance, the sum of the four terms, m/N."""
        return self.bending + self.shear + self.axial + self.foundation


def max_crack_depth(gear: SpurGear, crack_angle: float = DEFAULT_CRACK_ANGLE) -> float:
    """Deepest root crack of the model, m: the crack tip reaching the tooth centreline.

    The crack starts at the root of the cantilever on the loaded (tensile) flank, at half
    thickness ``h_c``, and runs straight at ``crack_angle`` to the centreline, so its tip lies
    at ``h_q = h_c - q sin(crack_angle)`` from the centreline (Wu et al. 2008; Tian 2004).
    The model of Wu et al. holds up to ``h_q = 0``: ``q_max = h_c / sin(crack_angle)``. Deeper
    cracks cross to the other half of the tooth, which this model does not describe; use
    ``fault='chip'`` with ``fraction=1`` for a broken tooth.

    Parameters
    ----------
    gear : SpurGear
        The cracked gear.
    crack_angle : float, optional
        ``nu``, the crack's angle to the tooth centreline, rad, in (0, pi/2] (default 45 deg).

    Returns
    -------
    float
        ``q_max = h_c / sin(crack_angle)``, m.

    Raises
    ------
    InputError
        If ``crack_angle`` is not in (0, pi/2].
    """
    nu = _crack_angle(crack_angle)
    _, h_c, _, _ = _beam_root(gear)
    return h_c / math.sin(nu)


def _crack_angle(value) -> float:
    nu = check("size.angle", value, PositiveFloat)
    if nu > math.pi / 2:
        raise InputError("size.angle", "crack angle to the centreline must lie in (0, pi/2] rad",
                         value)
    return nu


def single_tooth_compliance(gear: SpurGear, load_angle, *, crack_depth: float = 0.0,
                            crack_angle: float = DEFAULT_CRACK_ANGLE, width=None,
                            ) -> ToothCompliance:
    """PEM compliances of one tooth loaded at the flank point of load angle ``load_angle``.

    Parameters
    ----------
    gear : SpurGear
    load_angle : array_like
        Tian's ``alpha_1`` of the contact point (see :class:`ContactAngles`), rad.
    crack_depth : float
        Root crack depth ``q`` along its path, m, ``0 <= q <= max_crack_depth(gear)``. Sections
        between the crack start and the crack tip's position along the centreline keep only
        ``h_q = h_c - q sin(nu)`` of their loaded half (Wu et al. 2008; Tian 2004).
    crack_angle : float
        ``nu``, the crack's angle to the tooth centreline, rad (default 45 deg).
    width : array_like, optional
        Face width carrying the load (default ``gear.face_width``), m, broadcast with
        ``load_angle``; reduced by a spall or a chip (:func:`pair_stiffness`). The foundation
        term always uses the full face width (the gear body is intact).

    Returns
    -------
    ToothCompliance
        Arrays shaped like ``load_angle``, m/N.
    """
    a1 = np.asarray(load_angle, dtype=float)
    L = np.broadcast_to(np.asarray(gear.face_width if width is None else width, dtype=float),
                        a1.shape)
    q = check("size.depth", crack_depth, NonNegativeFloat)
    nu = _crack_angle(crack_angle)
    x0, h0, phi0, straight = _beam_root(gear)
    if q > h0 / math.sin(nu) * (1 + 1e-12):
        raise InputError("size.depth", f"crack deeper than the model allows (tip past the tooth "
                         f"centreline, max {h0 / math.sin(nu):.4g} m)", crack_depth)
    h_q = h0 - q * math.sin(nu)
    x_tip = x0 + q * math.cos(nu) if q > 0 else -np.inf

    phi_c = -a1
    x_c, y_c, _ = _involute_xy(gear, phi_c)
    if np.any(phi_c > phi0 + 1e-12):
        raise InputError("load_angle", "contact point below the start of the tooth model",
                         load_angle)

    # The crack tip splits the involute part where x(phi) = x_tip (x decreases with phi).
    phi_tip = phi0
    if q > 0:
        x_start = _involute_xy(gear, phi0)[0]
        if x_tip > x_start:
            phi_tip = _solve_phi_for_x(gear, x_tip, phi0)
    phi_split = np.clip(phi_tip, phi_c, phi0)  # [phi_c, phi_split] sound, [phi_split, phi0] cracked

    parts = []
    # sound involute part (above the crack tip)
    parts.append(_involute_part(gear, phi_c, phi_split, None))
    # cracked involute part
    parts.append(_involute_part(gear, phi_split, np.full_like(phi_c, phi0), h_q if q > 0 else None))
    if straight is not None:
        xf, xb, hb = straight
        xs = float(np.clip(x_tip, xf, xb))
        for lo, hi, hq in ((xf, xs, h_q if q > 0 else None), (xs, xb, None)):
            xn, wn = _gauss(np.full_like(phi_c, lo), np.full_like(phi_c, hi))
            hn = np.full_like(xn, hb)
            parts.append((xn, wn, hn, None if hq is None else np.minimum(hn, hq)))

    c_b = np.zeros_like(a1)
    c_s = np.zeros_like(a1)
    c_a = np.zeros_like(a1)
    for xn, wn, hn, hpn in parts:
        b, s, a = cantilever_compliance(xn, wn, hn, x_c, y_c, a1, gear.youngs, gear.poisson, L,
                                        loaded_half_thickness=hpn)
        c_b += b
        c_s += s
        c_a += a
    c_f = fillet_foundation_compliance(gear, a1, x_c, y_c)
    return ToothCompliance(bending=c_b, shear=c_s, axial=c_a, foundation=c_f)


def _involute_part(gear, phi_lo, phi_hi, h_q):
    """Quadrature of the involute sections with parameter in [phi_lo, phi_hi] (as x-integral)."""
    pn, wn = _gauss(phi_lo, phi_hi)
    xn, hn, jac = _involute_xy(gear, pn)
    return xn, wn * jac, hn, None if h_q is None else np.minimum(hn, h_q)


def _solve_phi_for_x(gear: SpurGear, x_target: float, phi_hi: float) -> float:
    """phi <= phi_hi with x(phi) = x_target (bisection; x decreases monotonically with phi).
    Returns the tip's phi if the target lies above the tooth tip."""
    phi_tip = float(_phi_at_radius(gear, gear.tip_radius))
    if _involute_xy(gear, phi_tip)[0] <= x_target:
        return phi_tip
    lo, hi = phi_tip, phi_hi
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if _involute_xy(gear, mid)[0] > x_target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def hertz_stiffness(pinion: SpurGear, gear: SpurGear, width=None):
    """Hertzian contact stiffness of the pair, N/m, constant along the path of contact.

    ``k_h = pi L / (2 [(1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2])``, which for one material is the
    ``pi E L / (4 (1 - nu^2))`` of Yang & Sun 1985 used by Tian 2004 and Wu et al. 2008.
    ``width`` (default the smaller face width) may be an array (a spall or chip narrows it).

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair (their ``youngs`` and ``poisson`` enter).
    width : array_like, optional
        Contact width ``L``, m (default the smaller face width).

    Returns
    -------
    float or ndarray
        ``k_h``, N/m, shaped like ``width``.
    """
    L = min(pinion.face_width, gear.face_width) if width is None else np.asarray(width, float)
    return math.pi * L / (2.0 * ((1 - pinion.poisson ** 2) / pinion.youngs
                                 + (1 - gear.poisson ** 2) / gear.youngs))


# --------------------------------------------------------------------------- faults
def _check_fault(fault, on, size):
    if fault not in _FAULTS:
        raise InputError("fault", f"must be one of {', '.join(_FAULTS)}", fault)
    if on not in _MEMBERS:
        raise InputError("on", "must be 'pinion' or 'gear'", on)
    if not isinstance(size, dict):
        raise InputError("size", "must be a dict", size)
    required, optional = _SIZE_KEYS[fault]
    missing = required - set(size)
    if missing:
        raise InputError(f"size.{sorted(missing)[0]}", f"required for a {fault}", size)
    extra = set(size) - required - optional
    if extra:
        raise InputError(f"size.{sorted(extra)[0]}", f"not a {fault} size key", size)


def _profile_arc(gear: SpurGear, roll):
    """Involute arc length from the base circle to the point of roll distance ``roll``:
    ``s^2 / (2 r_b)`` (the involute's radius of curvature is the roll distance), m."""
    return np.asarray(roll) ** 2 / (2.0 * gear.base_radius)


def active_profile_length(pinion: SpurGear, gear: SpurGear, on: str) -> float:
    """Length of the active involute profile of ``on``'s teeth (``'pinion'`` or ``'gear'``), the
    arc between the contact points at engagement and release, m.

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair.
    on : {"pinion", "gear"}
        The member whose profile is measured (any other value measures the gear's).

    Returns
    -------
    float
        Involute arc length, m.

    Raises
    ------
    InputError
        If ``on`` is neither, or the pair is invalid (:func:`path_of_contact`).
    """
    if on not in ("pinion", "gear"):
        raise InputError("on", "'pinion' or 'gear'", on)
    member = pinion if on == "pinion" else gear
    ends = contact_angles(pinion, gear, np.array([0.0, 1.0]))
    roll = ends.roll_pinion if on == "pinion" else ends.roll_gear
    arc = _profile_arc(member, roll)
    return abs(float(arc[1] - arc[0]))


@lru_cache(maxsize=64)
def _profile_ends(pinion: SpurGear, gear: SpurGear, on: str) -> tuple[np.ndarray, float]:
    """The roll distances of ``on``'s contact at engagement and release (m) and its active
    profile length (m): per pair, not per spall (a sweep checks thousands of spalls)."""
    ends = contact_angles(pinion, gear, np.array([0.0, 1.0]))
    roll = ends.roll_pinion if on == "pinion" else ends.roll_gear
    roll.setflags(write=False)
    return roll, active_profile_length(pinion, gear, on)


def _spall_mask(pinion, gear, on, size, x):
    """Boolean mask of positions whose contact point lies on the spall of the faulty tooth.

    The spall spans ``length`` of the faulty tooth's involute profile (arc length, m), centred on
    the pitch point, or, with ``size['start']`` (a roll position in [0, 1]), beginning at the
    contact point of that position and extending towards release.
    """
    member = pinion if on == "pinion" else gear
    length = check("size.length", size["length"], PositiveFloat)
    roll_ends, active = _profile_ends(pinion, gear, on)
    if length > active * (1 + 1e-12):
        raise InputError("size.length", f"spall longer than the active profile "
                         f"({active:.4g} m)", size["length"])
    if "start" in size:
        start = check("size.start", size["start"], Probability)  # a roll position
        a_s = float(_profile_arc(member, np.interp(float(start), [0.0, 1.0], roll_ends)))
        # the pinion's contact climbs its profile with x, the gear's descends it
        lo, hi = (a_s, a_s + length) if on == "pinion" else (a_s - length, a_s)
    else:
        a_p = float(_profile_arc(member, member.base_radius * math.tan(member.pressure_angle)))
        lo, hi = a_p - 0.5 * length, a_p + 0.5 * length
    ang = contact_angles(pinion, gear, x)
    arc = _profile_arc(member, ang.roll_pinion if on == "pinion" else ang.roll_gear)
    return (arc >= lo) & (arc <= hi)


def check_fault_size(pinion: SpurGear, gear: SpurGear, fault: str, on: str, size: dict) -> None:
    """Refuse a fault the stiffness model cannot carry, without its integrals (microseconds, where
    :func:`stiffness_loss` takes milliseconds): the checks :func:`pair_stiffness` makes.

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair.
    fault : {"crack", "spall", "chip"}
        The local fault.
    on : {"pinion", "gear"}
        The member carrying the faulty tooth.
    size : dict
        The fault's size keys (:func:`stiffness_loss`).

    Raises
    ------
    InputError
        As :func:`stiffness_loss` would for the same fault.
    """
    _fault_geometry(pinion, gear, fault, on, size, np.array([0.5]))


def _fault_geometry(pinion, gear, fault, on, size, x):
    """The checked fault as :func:`pair_stiffness` uses it: crack depth (m) and angle (rad), and
    the contact width at each position ``x`` (m)."""
    L = min(pinion.face_width, gear.face_width)
    w_eff = np.full(x.shape, L)
    depth, angle = 0.0, DEFAULT_CRACK_ANGLE
    if fault is not None:
        _check_fault(fault, on, size)
        member = pinion if on == "pinion" else gear
        if fault == "crack":
            depth = check("size.depth", size["depth"], NonNegativeFloat)
            angle = _crack_angle(size.get("angle", DEFAULT_CRACK_ANGLE))
            if depth > max_crack_depth(member, angle) * (1 + 1e-12):
                raise InputError("size.depth", f"crack deeper than the model allows (max "
                                 f"{max_crack_depth(member, angle):.4g} m)", size["depth"])
        elif fault == "spall":
            w = check("size.width", size["width"], PositiveFloat)
            if w > L * (1 + 1e-12):
                raise InputError("size.width", f"spall wider than the face ({L:.4g} m)", w)
            w_eff = np.where(_spall_mask(pinion, gear, on, size, x), max(L - w, 0.0), L)
        else:
            f = size["fraction"]
            if (isinstance(f, bool) or not isinstance(f, Real) or not np.isfinite(f)
                    or not 0.0 < float(f) <= 1.0):
                raise InputError("size.fraction", "chip fraction must lie in (0, 1]", f)
            w_eff = np.full(x.shape, (1.0 - float(f)) * L)
    return depth, angle, w_eff


def pair_stiffness(pinion: SpurGear, gear: SpurGear, positions, fault=None, on=None,
                   size=None) -> np.ndarray:
    """Mesh stiffness of ONE tooth pair at roll positions ``positions`` (engagement -> release).

    ``1/k = 1/k_h + sum_{pinion, gear} (1/k_b + 1/k_s + 1/k_a + 1/k_f)``.

    Faults (on the tooth of ``on``; ``size`` as in :func:`stiffness_loss`):

    * ``'crack'``: root crack, ``{'depth': q}`` (m) and optional ``'angle'`` (rad, default 45 deg),
      Wu et al. 2008 (:func:`single_tooth_compliance`).
    * ``'spall'``: ``{'length': l, 'width': w}`` (m; optional ``'start'``). While the contact
      point lies on the spall the contact line is ``w`` shorter, so ``k_h`` and the faulty
      tooth's bending, shear and axial stiffnesses are those of face width ``L - w`` (Chaari,
      Baccar, Abbes & Haddar, Eur. J. Mech. A/Solids 27 (2008) 691-705: a spall is a loss of
      contact width; ASSUMPTION: its depth is not modelled); elsewhere the pair is healthy.
    * ``'chip'``: ``{'fraction': f}`` in (0, 1]: a fraction ``f`` of the face width broken off
      over the full tooth height (ASSUMPTION: a spall over the whole profile, in the
      loss-of-contact-width view of Chaari et al. 2008): ``k_h`` and the faulty tooth's
      ``k_b, k_s, k_a`` use ``(1 - f) L`` at every position; the foundation is intact.
      ``f = 1`` is a broken tooth: no contact, ``k = 0``.

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair.
    positions : array_like
        Roll positions in [0, 1], engagement -> release.
    fault : {"crack", "spall", "chip"}, optional
        A local fault on one tooth (default healthy).
    on : {"pinion", "gear"}, optional
        The member carrying it.
    size : dict, optional
        The fault's size keys (above).

    Returns
    -------
    numpy.ndarray
        Stiffness, N/m, shaped like ``positions`` (0 where the pair has no contact width).

    Raises
    ------
    InputError
        A position outside [0, 1], an invalid pair, fault, member or size key, or a size out of
        range (crack deeper than :func:`max_crack_depth`, spall wider than the face, chip
        fraction outside (0, 1]).
    """
    x = _positions(positions)
    ang = contact_angles(pinion, gear, x)
    L = min(pinion.face_width, gear.face_width)
    depth, angle, w_eff = _fault_geometry(pinion, gear, fault, on, size, x)
    contact = w_eff > 0.0
    safe_w = np.where(contact, w_eff, L)  # evaluate with any width where there is no contact

    def tooth(member, load, which):
        faulty = fault is not None and on == which
        width = safe_w if faulty else np.full(x.shape, L)
        return single_tooth_compliance(member, load, crack_depth=depth if faulty else 0.0,
                                       crack_angle=angle, width=width).total

    c = (1.0 / hertz_stiffness(pinion, gear, safe_w) + tooth(pinion, ang.load_pinion, "pinion")
         + tooth(gear, ang.load_gear, "gear"))
    return np.where(contact, 1.0 / c, 0.0)


def stiffness_loss(pinion: SpurGear, gear: SpurGear, fault: str, on: str, size: dict,
                   positions) -> np.ndarray:
    """Fraction delta(x) of the healthy single-pair stiffness lost at roll positions `positions`
    (array in [0,1], engagement->release) when tooth of `on` ('pinion' or 'gear') carries `fault`
    ('crack'|'spall'|'chip') with size dict: crack {'depth': m}, spall {'length': m, 'width': m}
    (optional 'start' position), chip {'fraction': f}. Returns delta in [0,1], same shape as
    positions: k_faulty = k_healthy * (1 - delta).

    Optional extra keys: crack ``'angle'`` (rad to the tooth centreline, default 45 deg); spall
    ``'start'`` is the roll position in [0, 1] where the spall begins (it extends towards
    release); without it the spall is centred on the pitch point. Spall ``length`` is measured
    along the involute profile of the faulty tooth. See :func:`pair_stiffness` for the models.

    Parameters
    ----------
    pinion, gear : SpurGear
        The pair.
    fault : {"crack", "spall", "chip"}
        The local fault.
    on : {"pinion", "gear"}
        The member carrying the faulty tooth.
    size : dict
        The fault's size keys (above), m (crack angle rad, chip fraction dimensionless).
    positions : array_like
        Roll positions in [0, 1], engagement -> release.

    Returns
    -------
    ndarray
        ``delta`` in [0, 1], shaped like ``positions``.

    Raises
    ------
    InputError
        If the fault, member or size keys are invalid, a size is out of range (crack deeper than
        :func:`max_crack_depth`, spall wider than the face, chip fraction outside (0, 1]) or a
        position lies outside [0, 1].
    """
    _check_fault(fault, on, size)
    k0 = pair_stiffness(pinion, gear, positions)
    k1 = pair_stiffness(pinion, gear, positions, fault=fault, on=on, size=size)
    return np.clip(1.0 - k1 / k0, 0.0, 1.0)
