"""The seed's equations 1-12 re-derived by computer algebra (sympy), slip by slip.

Each test derives a step of the seed's reduction (Wang, Zhang, Wang, Yang 2016) from the
step before it and compares with the equation as printed: the derivation must give the
corrected form identically, and must NOT give the printed one (so that each test fails if
the slip it documents is not there). docs/slips.md states the results in words.

Notation: zeta = omega1 + i omega2 (the seed's zeta, later written xi), F = F1 + i F2,
Delta = omega3 - omega3^0, A the bending and C the twisting stiffness.
"""

import pytest
import sympy as sp

# sympy with mpmath >= 1.4 warns from inside mpmath; nothing of ours.
pytestmark = pytest.mark.filterwarnings("ignore:bitcount function is deprecated")

I = sp.I
s = sp.symbols("s", real=True)
A, C, r, sigma, sigma1 = sp.symbols("A C r sigma sigma1", positive=True)
w3, w30, H, c, J, m = sp.symbols("omega3 omega3_0 H c J m", real=True)
w1, w2 = (sp.Function(n, real=True)(s) for n in ("omega1", "omega2"))
F1, F2, F3 = (sp.Function(n, real=True)(s) for n in ("F1", "F2", "F3"))
f1, f2 = sp.symbols("f1 f2", real=True)
Delta = w3 - w30
a = 2 * w3 - C * Delta / A                          # after Eq. 7, as printed
b = w3 ** 2 - C * w3 * Delta / A + H                # after Eq. 7, as printed


def is_zero(expr) -> bool:
    """Identically zero: sympy simplifies it to 0 (a proof when it does)."""
    return sp.simplify(sp.expand(expr)) == 0


def nonzero(expr) -> bool:
    """Not identically zero, shown by a value: every function, derivative and symbol set
    to fixed numbers in (0.1, 0.7) (so that r^2 kappa^2 < 1), then |expr| > 1e-9.
    (A failure of simplify alone would not prove anything.)"""
    expr = sp.expand(expr)
    values = iter(0.1 + 0.6 * ((i * 0.6180339887) % 1.0) for i in range(1, 1000))
    derivatives = sorted(expr.atoms(sp.Derivative), key=lambda d: -d.derivative_count)
    expr = expr.subs({d: next(values) for d in derivatives})
    funcs = expr.atoms(sp.core.function.AppliedUndef)
    expr = expr.subs({f: next(values) for f in funcs})
    expr = expr.subs({x: next(values) for x in sorted(expr.free_symbols, key=str)})
    return abs(complex(sp.N(expr, 30))) > 1e-9


def kirchhoff():
    """Eq. 1 from its vector form F' + omega x F + f = 0, M' + omega x M + e3 x F = 0,
    with Eq. 2's M = (A omega1, A omega2, C (omega3 - omega3^0)) and omega3 constant."""
    omega = sp.Matrix([w1, w2, w3])
    F = sp.Matrix([F1, F2, F3])
    M = sp.Matrix([A * w1, A * w2, C * Delta])
    f = sp.Matrix([f1, f2, 0])
    force = F.diff(s) + omega.cross(F) + f
    moment = M.diff(s) + omega.cross(M) + sp.Matrix([0, 0, 1]).cross(F)
    return force, moment


def traction():
    """The traction after Eq. 3 (as printed), with g = 1 - 1/sqrt(1 - r^2 |zeta|^2)."""
    k2 = w1 ** 2 + w2 ** 2
    g = 1 - 1 / sp.sqrt(1 - r ** 2 * k2)
    return (-2 * sp.pi * sigma / r * w2 / k2 * g, 2 * sp.pi * sigma / r * w1 / k2 * g), g


# -- Eq. 1 ---------------------------------------------------------------------------------

def test_eq1_first_line_has_a_slip_the_others_do_not():
    force, moment = kirchhoff()
    printed_first = F1.diff(s) + w1 * F2 - w3 * F2 + f1
    assert nonzero(force[0] - printed_first)
    assert is_zero(force[0] - (F1.diff(s) + w2 * F3 - w3 * F2 + f1))
    printed = [F2.diff(s) + w3 * F1 - w1 * F3 + f2,
               F3.diff(s) + w1 * F2 - w2 * F1,
               A * w1.diff(s) + w2 * C * Delta - w3 * A * w2 - F2,
               A * w2.diff(s) + w3 * A * w1 - w1 * C * Delta + F1,
               (C * Delta).diff(s) + w1 * A * w2 - w2 * A * w1]
    for got, want in zip(list(force[1:]) + list(moment), printed):
        assert is_zero(got - want)


def test_eq4_first_integral():
    """(1/2) A |zeta|^2 + F3 is constant along solutions of Eq. 1 (Eq. 4 adds the
    constant C omega3^2 / 2)."""
    force, moment = kirchhoff()
    d1, d2, dF3 = sp.symbols("d1 d2 dF3")
    sol = sp.solve([moment[0].subs(w1.diff(s), d1), moment[1].subs(w2.diff(s), d2),
                    force[2].subs(F3.diff(s), dF3)], [d1, d2, dF3], dict=True)[0]
    energy_rate = A * (w1 * d1 + w2 * d2) + dF3
    assert is_zero(energy_rate.subs(sol))


# -- Eq. 5 ---------------------------------------------------------------------------------

def _eq5_residual(expr_of):
    """Substitute Eq. 1's fourth and fifth lines (omega1', omega2') into an Eq. 5 form."""
    _, moment = kirchhoff()
    d1, d2 = sp.symbols("d1 d2")
    sol = sp.solve([moment[0].subs(w1.diff(s), d1), moment[1].subs(w2.diff(s), d2)],
                   [d1, d2], dict=True)[0]
    zeta, zeta_p, F = w1 + I * w2, d1 + I * d2, F1 + I * F2
    return sp.expand(expr_of(zeta, zeta_p, F).subs(sol))


def test_eq5_reads_i_omega3_zeta_and_iF_over_A():
    corrected = _eq5_residual(lambda z, zp, F: zp + I * (w3 * z - C / A * Delta * z) + I * F / A)
    printed = _eq5_residual(lambda z, zp, F: zp + I * (w3 * F - C / A * Delta * z) + I * F)
    assert is_zero(corrected)
    assert nonzero(printed)
    # Either fix alone is not enough; with A = 1 only the omega3 F -> omega3 zeta slip is left.
    assert nonzero(_eq5_residual(
        lambda z, zp, F: zp + I * (w3 * z - C / A * Delta * z) + I * F))
    assert nonzero(_eq5_residual(
        lambda z, zp, F: zp + I * (w3 * F - C / A * Delta * z) + I * F / A))
    assert is_zero(_eq5_residual(
        lambda z, zp, F: zp + I * (w3 * z - C / A * Delta * z) + I * F / A).subs(A, 1))
    assert nonzero(_eq5_residual(
        lambda z, zp, F: zp + I * (w3 * F - C / A * Delta * z) + I * F).subs(A, 1))


# -- Eq. 6 ---------------------------------------------------------------------------------

def test_eq6_traction_term_is_zeta_over_abs_zeta_squared():
    (t1, t2), g = traction()
    zeta = w1 + I * w2
    k2 = w1 ** 2 + w2 ** 2
    f = t1 + I * t2
    assert is_zero(f - I * 2 * sp.pi * sigma / r * g * zeta / k2)
    assert nonzero(f - I * 2 * sp.pi * sigma / r * g * zeta / sp.sqrt(k2))


def test_eq6_from_eq1_and_eq4():
    """F' + i omega3 F - i F3 zeta + f = 0 from Eq. 1 (first line corrected), and with
    Eq. 4's F3 = H - |zeta|^2/2 (units A = 1, C omega3^2/2 taken into H) the printed
    Eq. 6 with zeta/|zeta|^2 in the traction term."""
    force, _ = kirchhoff()
    (t1, t2), g = traction()
    zeta = w1 + I * w2
    k2 = w1 ** 2 + w2 ** 2
    F = F1 + I * F2
    complex_force = sp.expand((force[0] + I * force[1]).subs({f1: t1, f2: t2}))
    F3_eq4 = H - k2 / 2
    derived = F.diff(s) + I * w3 * F - I * F3 * zeta + t1 + I * t2
    assert is_zero(complex_force - derived)
    corrected = (F.diff(s) + I * w3 * F - I * (H - k2 / 2) * zeta
                 + I * 2 * sp.pi * sigma / r * g * zeta / k2)
    printed = (F.diff(s) + I * w3 * F - I * (H - k2 / 2) * zeta
               + I * 2 * sp.pi * sigma / r * g * zeta / sp.sqrt(k2))
    assert is_zero(derived.subs(F3, F3_eq4) - corrected)
    assert nonzero(derived.subs(F3, F3_eq4) - printed)


# -- Eq. 7 ---------------------------------------------------------------------------------

def _eq7_from_eq5_eq6(traction_power):
    """Eliminate F between Eq. 5 (corrected, F in units of A) and Eq. 6 with the traction
    term zeta / |zeta|**traction_power; returns -i times the result."""
    (_, _), g = traction()
    zeta = w1 + I * w2
    k2 = w1 ** 2 + w2 ** 2
    p = w3 - C * Delta / A
    F = I * zeta.diff(s) - p * zeta                    # Eq. 5 solved for F/A
    eq6 = (F.diff(s) + I * w3 * F - I * (H - k2 / 2) * zeta
           + I * 2 * sp.pi * sigma1 / r * g * zeta / k2 ** sp.Rational(traction_power, 2))
    return sp.expand(-I * eq6), g, zeta, k2


def test_eq7_follows_from_corrected_eq5_and_eq6():
    derived, g, zeta, k2 = _eq7_from_eq5_eq6(2)
    eq7 = (zeta.diff(s, 2) + I * a * zeta.diff(s) - b * zeta + k2 * zeta / 2
           + 2 * sp.pi * sigma1 / (r * k2) * g * zeta)
    assert is_zero(derived - eq7)
    # As printed, Eq. 7's traction term lacks its factor zeta:
    eq7_printed = eq7 - 2 * sp.pi * sigma1 / (r * k2) * g * zeta + 2 * sp.pi * sigma1 / (r * k2) * g
    assert nonzero(derived - eq7_printed)
    # and with Eq. 6 as printed (zeta/|zeta|) the |zeta|^2 of Eq. 7 would not come out:
    derived_printed_eq6, *_ = _eq7_from_eq5_eq6(1)
    assert nonzero(derived_printed_eq6 - eq7)


# -- Eq. 8, Eq. 9 and the torsion --------------------------------------------------------

kappa = sp.Function("kappa", positive=True)(s)
tau = sp.Function("tau", real=True)(s)
theta = sp.Function("theta", real=True)(s)


def _eq8_parts():
    """Eq. 7 (corrected) with zeta = kappa exp(i theta), theta = pi/2 - chi, so
    theta' = -chi' = tau - omega3 by Eq. 3; real and imaginary parts over exp(i theta)."""
    g = 1 - 1 / sp.sqrt(1 - r ** 2 * kappa ** 2)
    zeta = kappa * sp.exp(I * theta)
    eq7 = (zeta.diff(s, 2) + I * a * zeta.diff(s) - b * zeta + kappa ** 2 * zeta / 2
           + 2 * sp.pi * sigma1 / (r * kappa ** 2) * g * zeta)
    e = sp.expand(sp.simplify(eq7 * sp.exp(-I * theta)))
    e = e.subs(theta.diff(s, 2), tau.diff(s)).subs(theta.diff(s), tau - w3)
    e = sp.expand(e)
    return e.subs(I, 0), e.coeff(I), g


def _eq8(m_value):
    g = 1 - 1 / sp.sqrt(1 - r ** 2 * kappa ** 2)
    cc = b - a ** 2 / 4
    line1 = (kappa.diff(s, 2) - kappa * (tau - m_value / 2) ** 2 - cc * kappa + kappa ** 3 / 2
             + 2 * sp.pi * sigma1 / (r * kappa) * g)
    line2 = kappa * tau.diff(s) + 2 * kappa.diff(s) * (tau - m_value / 2)
    return line1, line2


def test_eq8_follows_with_m_equal_2_omega3_minus_a():
    real, imag, _ = _eq8_parts()
    line1, line2 = _eq8(2 * w3 - a)
    assert is_zero(real - line1)
    assert is_zero(imag - line2)


def test_eq8_does_not_follow_with_m_as_printed():
    real, imag, _ = _eq8_parts()
    line1, line2 = _eq8(w3 - a / 2)
    assert nonzero(real - line1)
    assert nonzero(imag - line2)
    # The printed m is half the one that works: omega3 - a/2 = (C/2A) Delta, 2 omega3 - a =
    # (C/A) Delta; the two agree only without twist strain (omega3 = omega3^0) or C = 0.
    assert is_zero((2 * w3 - a) - C * Delta / A)
    assert is_zero((w3 - a / 2) - (2 * w3 - a) / 2)


def test_eq8_first_integral_and_torsion():
    """kappa * (Eq. 8, line 2) = d/ds [kappa^2 (tau - m/2)], so J = kappa^2 (tau - m/2) and
    tau = m/2 + J/kappa^2: the relation keeps its form, only m's definition changes."""
    _, line2 = _eq8(m)
    assert is_zero(kappa * line2 - (kappa ** 2 * (tau - m / 2)).diff(s))
    tau_J = sp.solve(sp.Eq(kappa ** 2 * (tau - m / 2), J), tau)[0]
    assert is_zero(tau_J - (m / 2 + J / kappa ** 2))


def test_eq9_from_eq8():
    line1, _ = _eq8(m)
    g = 1 - 1 / sp.sqrt(1 - r ** 2 * kappa ** 2)
    cc = b - a ** 2 / 4
    eq9 = (kappa.diff(s, 2) - J ** 2 / kappa ** 3 - cc * kappa + kappa ** 3 / 2
           + 2 * sp.pi * sigma1 / (r * kappa) * g)
    assert is_zero(line1.subs(tau, m / 2 + J / kappa ** 2) - eq9)


def test_chi_prime_is_omega3_minus_tau():
    """Eq. 8's text writes d xi/ds = omega3 - tau; Eq. 3 gives it for the twist angle chi."""
    chi = sp.Function("chi", real=True)(s)
    # omega3 = tau + chi' (Eq. 3)
    assert is_zero(sp.solve(sp.Eq(w3, tau + chi.diff(s)), chi.diff(s))[0] - (w3 - tau))


# -- the potential, the Hamiltonian and Eq. 11 -----------------------------------------

k, D = sp.symbols("k D", positive=True)


def force_eq9(kk):
    """f(kappa) of Eq. 9 written as kappa'' + f(kappa) = 0."""
    return (-J ** 2 / kk ** 3 - c * kk + kk ** 3 / 2
            + 2 * sp.pi * sigma1 / (r * kk) * (1 - 1 / sp.sqrt(1 - r ** 2 * kk ** 2)))


def potential(kk, with_r=True):
    """F(kappa) with F' = f; the seed's Hamiltonian and Eq. 11 print it without the 1/r."""
    factor = 2 * sp.pi * sigma1 / (r if with_r else 1)
    return (J ** 2 / (2 * kk ** 2) - c * kk ** 2 / 2 + kk ** 4 / 8
            + factor * sp.log(1 + sp.sqrt(1 - r ** 2 * kk ** 2)))


def test_potential_needs_the_1_over_r():
    assert is_zero(potential(k).diff(k) - force_eq9(k))
    published = potential(k, with_r=False).diff(k) - force_eq9(k)
    assert nonzero(published)
    assert is_zero(published.subs(r, 1))
    assert nonzero(published.subs(r, 2))


def test_variational_form_gives_eq9_with_the_1_over_r():
    """The seed's 'variational formulation' -kappa'^2/2 + V(kappa): its Euler-Lagrange
    equation dL/dkappa - d/ds dL/dkappa' = V' + kappa'' = 0 is Eq. 9 when V carries the
    1/r (the sign convention of the kinetic term does not matter for it)."""
    from sympy.calculus.euler import euler_equations

    eq9 = kappa.diff(s, 2) + force_eq9(kappa)
    for with_r, ok in ((True, True), (False, False)):
        L = -kappa.diff(s) ** 2 / 2 + potential(kappa, with_r)
        el = euler_equations(L, [kappa], s)[0].lhs
        assert is_zero(el - eq9) if ok else nonzero(el - eq9)


def test_ebm_collocation_formula():
    """R(x) = omega^2 D^2 sin^2(omega x)/2 + F(D cos omega x) - F(D) at omega x = pi/4 gives
    omega^2 = 4 (F(D) - F(D/sqrt 2)) / D^2, the seed's omega_EBM."""
    w = sp.Symbol("w", positive=True)
    R = (w ** 2 * D ** 2 * sp.sin(sp.pi / 4) ** 2 / 2
         + potential(D * sp.cos(sp.pi / 4)) - potential(D))
    w2 = sp.solve(sp.Eq(R, 0), w)[0] ** 2
    assert is_zero(w2 - 4 * (potential(D) - potential(D * sp.sqrt(2) / 2)) / D ** 2)


def test_eq11_follows_from_the_energy_balance_with_the_1_over_r():
    rho = sp.log((1 + sp.sqrt(1 - r ** 2 * D ** 2)) / (1 + sp.sqrt(1 - r ** 2 * D ** 2 / 2)))

    def radicand(factor):
        return -J ** 2 / (2 * D ** 2) - c * D ** 2 / 4 + 3 * D ** 4 / 32 + factor * rho

    balance = 4 * (potential(D) - potential(D * sp.sqrt(2) / 2)) / D ** 2
    consistent = (2 / D) ** 2 * radicand(2 * sp.pi * sigma1 / r)
    printed = (2 / D) ** 2 * radicand(2 * sp.pi * sigma1)
    assert is_zero(sp.expand_log(balance - consistent, force=True))
    assert nonzero(sp.expand_log(balance - printed, force=True))
    assert is_zero(sp.expand_log((balance - printed).subs(r, 1), force=True))


def test_frequency_from_the_residual():
    """varpi = sqrt(2) sqrt(P) / (D sin(varpi s)) solves R = 0 (the seed's step before
    collocation), P as printed."""
    w, x = sp.symbols("w x", positive=True)
    u = D * sp.cos(x)
    P = -(potential(u) - potential(D))
    R = (D * w * sp.sin(x)) ** 2 / 2 + potential(u) - potential(D)
    assert is_zero(R.subs(w, sp.sqrt(2) * sp.sqrt(P) / (D * sp.sin(x))))


# -- units: J carries 1/l^3 ------------------------------------------------------------------

def test_J_scales_as_inverse_length_cubed():
    """Lengths scaled by lam (s -> lam s, r -> lam r, kappa -> kappa/lam) leave Eq. 9
    invariant (it scales as lam^-3) when c ~ lam^-2, sigma1 ~ lam^-3 and J ~ lam^-3;
    J ~ lam^-2 breaks it. Also J = kappa^2 (tau - m/2) is (1/l^2)(1/l)."""
    lam = sp.Symbol("lam", positive=True)
    K, Kpp = sp.symbols("K Kpp")                     # kappa and kappa'' in the old unit

    def eq9(kk, kpp, rr, cc, JJ, ss1):
        return (kpp - JJ ** 2 / kk ** 3 - cc * kk + kk ** 3 / 2
                + 2 * sp.pi * ss1 / (rr * kk) * (1 - 1 / sp.sqrt(1 - rr ** 2 * kk ** 2)))

    ref = eq9(K, Kpp, r, c, J, sigma1)
    scaled = eq9(K / lam, Kpp / lam ** 3, r * lam, c / lam ** 2, J / lam ** 3,
                 sigma1 / lam ** 3)
    assert is_zero(scaled - ref / lam ** 3)
    wrong = eq9(K / lam, Kpp / lam ** 3, r * lam, c / lam ** 2, J / lam ** 2,
                sigma1 / lam ** 3)
    assert nonzero(wrong - ref / lam ** 3)
    # sigma1 = sigma / A: (N/m) / (N m^2) = 1/m^3, hence sigma1 = sigma l^3 / A in units of l
    N, meter = sp.symbols("N meter", positive=True)
    assert sp.simplify((N / meter) / (N * meter ** 2) * meter ** 3) == 1


# -- the text around the equations -----------------------------------------------------------
# (docs/slips.md, "Slips of the text": the seed's own words are quoted there)

def test_kinks_need_a_large_sigma1_not_a_small_one():
    """The seed: 'Equation 11 shows that some pieces of a rod with a small interfacial
    energy factor may lead to equilibrium configuration with a large curvature'. Its Eqs. 9
    and 11 say the opposite: raising sigma1 raises F(D) - F(k) on the way to the kink
    limit (so the kink set {F(k) < F(D) on (D, 1/r]} grows with sigma1), and lowers the
    EBM's omega^2 (Eq. 11) towards its kink criterion omega^2 <= 0."""
    kk = sp.Symbol("kk", positive=True)
    gap = potential(D) - potential(kk)                        # F(D) - F(k)
    d_gap = sp.diff(gap, sigma1)
    assert is_zero(d_gap - 2 * sp.pi / r * (sp.log(1 + sp.sqrt(1 - r ** 2 * D ** 2))
                                           - sp.log(1 + sp.sqrt(1 - r ** 2 * kk ** 2))))
    rho = sp.log((1 + sp.sqrt(1 - r ** 2 * D ** 2)) / (1 + sp.sqrt(1 - r ** 2 * D ** 2 / 2)))
    omega2 = (2 / D) ** 2 * (-J ** 2 / (2 * D ** 2) - c * D ** 2 / 4 + 3 * D ** 4 / 32
                             + 2 * sp.pi * sigma1 / r * rho)              # Eq. 11 squared
    d_omega2 = sp.diff(omega2, sigma1)
    # signs over 0 < D < kk <= 1/r (r = 1 and r = 2), sampled: d gap > 0, d omega^2 < 0
    for rr in (1, 2):
        for x in (0.05, 0.3, 0.6, 0.9, 0.99):
            Dv = x / rr
            assert float(d_omega2.subs({r: rr, D: Dv})) < 0
            for y in (0.2, 0.5, 0.8, 1.0):
                kv = Dv + y * (1 / rr - Dv)
                assert float(d_gap.subs({r: rr, D: Dv, kk: kv})) > 0


def test_kinks_at_figure1_appear_above_a_sigma1_threshold():
    """Independent of kinkmap's solvers: at Figure 1's D = 0.8, c = 0.01, J = 0, r = 1 the
    orbit from rest at D reaches kappa = 1/r iff F(k) < F(D) on (D, 1/r] (F even), which
    holds for large sigma1 and not for the figure's small one; kinkmap's exact classifier
    agrees on both sides."""
    import numpy as np

    import kinkmap

    f_pot = sp.lambdify((k, sigma1), potential(k).subs({J: 0, c: sp.Rational(1, 100), r: 1}),
                        "numpy")
    grid = np.linspace(0.8, 1.0, 4001)[1:]

    def reaches_the_limit(s1):
        return bool(np.all(f_pot(grid, s1) < f_pot(0.8, s1)))

    for s1, kinks in ((1e-5, False), (1e-3, False), (0.04, False), (0.06, True), (0.5, True)):
        assert reaches_the_limit(s1) is kinks, s1
        assert (kinkmap.orbit(0.8, s1, c=0.01, J=0.0, r=1.0).regime == "kink") is kinks


def test_a_falling_tension_kinks_below_a_critical_concentration():
    """The seed reads Eq. 12 as decreasing in eta ('a decreasing function of the
    concentration') and concludes that kinks appear above a critical concentration. With
    kinks at large sigma1 (above) a decreasing sigma(eta) makes them appear below it: the
    chain rule d(F(D) - F(k))/d eta = (d sigma1/d eta) (2 pi / r) ln(...) < 0."""
    gamma, R, T, K, eta, A_ = sp.symbols("Gamma_max R T K eta A", positive=True)
    sigma_eq12 = sigma - gamma * R * T * sp.log(1 + K * eta)   # seed Eq. 12, Gamma > 0
    dsigma1 = sp.diff(sigma_eq12 / A_, eta)                    # sigma1 = sigma / A
    assert is_zero(dsigma1 + gamma * R * T * K / (A_ * (1 + K * eta)))
    assert dsigma1.is_negative                                 # for every positive symbol


def test_eq6_drops_the_half_C_omega3_squared_of_eq4():
    """Eq. 4 as printed gives F3 = H - |zeta|^2/2 - C omega3^2/2 (A = 1); Eq. 6 writes
    F3 = H - |xi|^2/2. The dropped term is a constant (omega3 is), so it only renames H:
    b -> b - C omega3^2/2, and c = b - a^2/4 shifts by the same constant."""
    force, _ = kirchhoff()
    (t1, t2), g = traction()
    zeta = w1 + I * w2
    k2 = w1 ** 2 + w2 ** 2
    F = F1 + I * F2
    derived = F.diff(s) + I * w3 * F - I * F3 * zeta + t1 + I * t2    # Eq. 1, lines 1 + i 2
    assert is_zero(sp.expand((force[0] + I * force[1]).subs({f1: t1, f2: t2})) - derived)
    F3_eq4 = H - k2 / 2 - C * w3 ** 2 / 2                              # Eq. 4 as printed
    printed_eq6 = (F.diff(s) + I * w3 * F - I * (H - k2 / 2) * zeta
                   + I * 2 * sp.pi * sigma / r * g * zeta / k2)        # (zeta/|zeta|^2 fixed)
    assert nonzero(derived.subs(F3, F3_eq4) - printed_eq6)
    assert is_zero(derived.subs(F3, F3_eq4) - printed_eq6.subs(H, H - C * w3 ** 2 / 2))
    # the constant carries through Eq. 7 to c = b - a^2/4 and nowhere else
    b_eq4 = w3 ** 2 - C * w3 * Delta / A + (H - C * w3 ** 2 / 2)
    shift = (b_eq4 - a ** 2 / 4) - (b - a ** 2 / 4)
    assert is_zero(shift + C * w3 ** 2 / 2)
    assert shift.diff(s) == 0                                          # a constant


def test_gamma_max_is_a_surface_excess_not_a_concentration():
    """Eq. 12, sigma = sigma0 - Gamma_max R T ln(1 + K eta), needs Gamma_max R T in N/m:
    with R T in J/mol that makes Gamma_max mol/m^2, a surface excess, not the 'maximum
    concentration' the seed calls it (a concentration, mol/m^3, would give N/m^2)."""
    N, meter, mol, K_ = sp.symbols("N meter mol kelvin", positive=True)
    J_ = N * meter
    RT = J_ / (mol * K_) * K_
    tension = N / meter
    assert sp.simplify(tension / RT) == mol / meter ** 2
    assert sp.simplify(mol / meter ** 3 * RT / tension) != 1          # not a concentration
    assert sp.simplify(mol / meter ** 2 * RT / tension) == 1


def test_p_stands_for_pi_in_I_and_J():
    """The seed: 'I = pr^4/4 and J = pr^4/2'. The second moment of area of a disc of
    radius r about a diameter and its polar moment are pi r^4/4 and pi r^4/2: the 'p' is
    pi (and J here is not Eq. 9's J)."""
    rho_, phi, R_ = sp.symbols("rho phi R", positive=True)
    second = sp.integrate(sp.integrate((rho_ * sp.sin(phi)) ** 2 * rho_, (rho_, 0, R_)),
                          (phi, 0, 2 * sp.pi))
    polar = sp.integrate(sp.integrate(rho_ ** 2 * rho_, (rho_, 0, R_)), (phi, 0, 2 * sp.pi))
    assert is_zero(second - sp.pi * R_ ** 4 / 4) and is_zero(polar - sp.pi * R_ ** 4 / 2)
    p = sp.Symbol("p", positive=True)
    assert sp.solve(sp.Eq(p * R_ ** 4 / 4, second), p) == [sp.pi]
    assert sp.solve(sp.Eq(p * R_ ** 4 / 2, polar), p) == [sp.pi]
