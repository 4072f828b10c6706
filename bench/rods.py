"""The absorber's rods as springs: Eq. (26) and its compliant-clamp extension, Eq. (26').

Each of the ``n_rods`` rods is guided at the ring and clamped at the basket top: ``k = 12 E I / l^3``
with ``I = pi d^4 / 64`` (Eq. 26, :func:`rod_stiffness`, inverted by :func:`rod_length`). With a
rotational spring ``k_clamp`` [N m/rad] at the basket end (Eq. 26' of ``docs/model.md``),
``k_eq = 12 E I / l^3 (1 + phi) / (1 + 4 phi)``, ``phi = E I / (k_clamp l)`` (:func:`clamp_ratio`); ``None``
or ``inf`` is the paper's perfect clamp, for which Eq. (26') is Eq. (26) bit for bit. This module is the one
owner of these equations; :mod:`bench.cases` ties ``k_a`` to the rods with them and
:mod:`bench.model.absorber` computes the rod stress.

References
----------
Campos & Nicoletti (2014), section 8, Eq. (26), DOI 10.1007/s40430-014-0161-1.
"""

import math

__all__ = [
    "SLENDER_RATIO",
    "clamp_ratio",
    "rod_length",
    "rod_model_warnings",
    "rod_second_moment",
    "rod_stiffness",
]

#: shortest rod, in diameters, for which the Euler-Bernoulli beam of Eq. (26) holds: below it shear
#: deformation and the joints' size are no longer small (a rod of 2 mm x 2.5 mm is a pin, not a beam) [1]
SLENDER_RATIO = 10.0


def rod_second_moment(diameter: float) -> float:
    """Area moment of inertia of a round rod, ``I = pi d^4 / 64`` [m^4].

    Parameters
    ----------
    diameter : float
        Rod diameter [m].

    Returns
    -------
    float
        Second moment of area [m^4].

    References
    ----------
    Campos & Nicoletti (2014), Eq. (26), DOI 10.1007/s40430-014-0161-1.
    """
    return math.pi * diameter**4 / 64.0  # Eq. (26)


def clamp_ratio(E: float, diameter: float, length: float, k_clamp: float | None = None) -> float:
    """Clamp compliance ratio of a rod, ``phi = E I / (k_clamp l)`` [1] (Eq. 26', docs/model.md).

    The rod's own end rotational stiffness scale ``E I / l`` over the joint's ``k_clamp``: 0 for the
    perfect clamp of Eq. (26), infinite for a pinned joint.

    Parameters
    ----------
    E : float
        Young modulus [Pa].
    diameter, length : float
        Rod diameter and free length [m].
    k_clamp : float or None
        Rotational stiffness of the rod-to-basket joint [N m/rad]; None or ``inf``: perfect clamp.

    Returns
    -------
    float
        ``phi`` [1], exactly 0.0 for a perfect clamp.

    References
    ----------
    Campos & Nicoletti (2014), Eq. (26), DOI 10.1007/s40430-014-0161-1; Eq. (26') is bench's extension.

    Examples
    --------
    >>> clamp_ratio(210e9, 2.5e-3, 0.095)
    0.0
    >>> round(clamp_ratio(210e9, 2.5e-3, 0.095, 42.387), 4)  # k_clamp = 10 E I / l
    0.1
    """
    if k_clamp is None or k_clamp == math.inf:
        return 0.0
    return E * rod_second_moment(diameter) / (k_clamp * length)  # Eq. (26'), docs/model.md


def rod_stiffness(E: float, diameter: float, length: float, k_clamp: float | None = None) -> float:
    """Lateral stiffness of one rod, ``12 E I / l^3`` (Eq. 26), with a compliant clamp (Eq. 26') [N/m].

    The rod is guided at the ring (no rotation) and clamped at the basket top; with ``k_clamp`` the
    basket-end clamp is a rotational spring and ``k_eq = 12 E I / l^3 (1 + phi) / (1 + 4 phi)``,
    ``phi = E I / (k_clamp l)`` (:func:`clamp_ratio`), i.e. in series
    ``1 / k_eq = l^3 / (12 E I) + l^2 / (4 (k_clamp + E I / l))``. It falls from Eq. (26) (perfect clamp,
    bit for bit) to ``3 E I / l^3`` (pinned). ``k_a`` of a case is ``n_rods`` times this.

    Parameters
    ----------
    E : float
        Young modulus [Pa].
    diameter, length : float
        Rod diameter and free length between ring and basket top [m].
    k_clamp : float or None
        Rotational stiffness of the rod-to-basket joint [N m/rad]; None or ``inf``: perfect clamp.

    Returns
    -------
    float
        Stiffness of one rod [N/m].

    References
    ----------
    Campos & Nicoletti (2014), Eq. (26), DOI 10.1007/s40430-014-0161-1; Eq. (26'): docs/model.md,
    section "Rod clamp compliance".

    Examples
    --------
    >>> round(rod_stiffness(210e9, 2.5e-3, 0.095), 1)  # the paper's 5,635.8 N/m
    5635.9
    >>> round(rod_stiffness(210e9, 2.5e-3, 0.095, k_clamp=42.387), 1)  # phi = 0.1: x 1.1 / 1.4
    4428.2
    """
    perfect = 12.0 * E * rod_second_moment(diameter) / length**3  # Eq. (26)
    phi = clamp_ratio(E, diameter, length, k_clamp)
    return perfect * ((1.0 + phi) / (1.0 + 4.0 * phi))  # Eq. (26'), docs/model.md (x 1.0 when perfect)


def rod_length(E: float, diameter: float, stiffness: float, k_clamp: float | None = None) -> float:
    """Rod length giving a per-rod stiffness (Eq. 26 inverted; Eq. 26' with a compliant clamp) [m].

    Perfect clamp: ``l = (12 E I / k_eq)^(1/3)``. With ``k_clamp``, ``x = l / (12 E I / k_eq)^(1/3)`` is
    the root in ``(4^(-1/3), 1]`` of ``x^4 + 4 phi_0 x^3 - x - phi_0 = 0`` with ``phi_0`` the clamp ratio
    at the perfect-clamp length (Eq. 26' rearranged; convex, one positive root), found by Newton's method
    from ``x = 1``, which converges monotonically to machine precision.

    Parameters
    ----------
    E : float
        Young modulus [Pa].
    diameter : float
        Rod diameter [m].
    stiffness : float
        Stiffness of one rod, ``k_a / n_rods`` [N/m].
    k_clamp : float or None
        Rotational stiffness of the rod-to-basket joint [N m/rad]; None or ``inf``: perfect clamp.

    Returns
    -------
    float
        Free rod length [m].

    References
    ----------
    Campos & Nicoletti (2014), Eq. (26), DOI 10.1007/s40430-014-0161-1; Eq. (26'): docs/model.md.

    Examples
    --------
    >>> round(rod_length(210e9, 2.5e-3, 4169.9) * 1e3, 1)  # the paper's 105 mm
    105.0
    >>> round(rod_length(210e9, 2.5e-3, 4169.9, k_clamp=30.0) * 1e3, 2)  # a compliant clamp: shorter rods
    94.5
    """
    perfect = (12.0 * E * rod_second_moment(diameter) / stiffness) ** (1.0 / 3.0)  # Eq. (26)
    phi0 = clamp_ratio(E, diameter, perfect, k_clamp)
    if phi0 == 0.0:
        return perfect
    x = 1.0  # h(1) = 3 phi0 >= 0 and h is convex on x > 0: Newton steps decrease monotonically to the root
    for _ in range(200):
        h = x**4 + 4.0 * phi0 * x**3 - x - phi0  # Eq. (26') in x = l / l_perfect
        step = h / (4.0 * x**3 + 12.0 * phi0 * x**2 - 1.0)
        if not step > 0.0:  # converged: rounding stops the monotone decrease
            break
        x -= step
    return x * perfect


def rod_model_warnings(n_rods: int, length: float, diameter: float) -> list[str]:
    """Warnings when the rods fall outside the model of Eq. (26): fewer than 3 rods (the ring is not held
    guided: docs/model.md, Rod clamp compliance) or rods shorter than :data:`SLENDER_RATIO` diameters.

    Parameters
    ----------
    n_rods : int
        Number of rods [1].
    length : float
        Free rod length [m].
    diameter : float
        Rod diameter [m].

    Returns
    -------
    list of str
        One sentence per doubt, or empty.

    Examples
    --------
    >>> rod_model_warnings(8, 0.095, 0.0025)
    []
    """
    warnings = []
    if n_rods < 3:
        warnings.append(
            f"{n_rods} rod(s) do not hold the ring level (a tilt stretches no rod): Eq. 26's guided ring end "
            "overstates k_a (a free end is 4 times softer); use 3 rods or more around the ring"
        )
    ratio = length / diameter
    if ratio < SLENDER_RATIO:
        warnings.append(
            f"rods of {1e3 * length:g} mm x {1e3 * diameter:g} mm are {ratio:.2g} diameters long (fewer than "
            f"{SLENDER_RATIO:g}): Eq. 26's slender beam overstates their stiffness, its stress is not theirs"
        )
    return warnings
