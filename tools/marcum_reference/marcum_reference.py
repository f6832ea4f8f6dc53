#!/usr/bin/env python3
"""Reference values of the Marcum Q-function Q_1(a, b) and P_1 = 1 - Q_1 for uavsim's tests.

Computed with mpmath at 50 significant digits by a method independent of uavsim's (which sums
the Neumann series in scaled Bessel functions): the Poisson mixture of gamma laws

    Q_1(a, b) = sum_n e^{-l} l^n / n!  Q(n+1, y),   P_1(a, b) = sum_n e^{-l} l^n / n!  P(n+1, y)

with l = a^2/2, y = b^2/2 and Q, P the regularised incomplete gamma functions of integer
order (Q(n+1, y) by upward recurrence from e^{-y}, P(n+1, y) by downward recurrence from
mpmath's gammainc at the top index, so both are sums of positive terms). Each row is checked
against mpmath's quadrature of the definition Q_1 = int_b^inf x e^{-(x^2+a^2)/2} I_0(a x) dx
where that integral is representable.

Output: tests/channel/marcum_reference.csv with columns a, b, q, p (17 significant digits).
Run: python3 tools/marcum_reference/marcum_reference.py > tests/channel/marcum_reference.csv
"""
import mpmath as mp

mp.mp.dps = 50


def marcum(a, b):
    a, b = mp.mpf(a), mp.mpf(b)  # exact: a and b are Python floats
    lam, y = a * a / 2, b * b / 2
    # enough Poisson terms: the mixture weights and the gamma factors both die off
    n_max = int(lam + y + 40 * mp.sqrt(lam + y + 1) + 200)
    w = mp.e ** (-lam)  # e^{-l} l^n / n!
    term_y = mp.e ** (-y)  # e^{-y} y^n / n!
    q_gamma = term_y  # Q(1, y)
    q = mp.mpf(0)
    weights, terms_y = [], []
    for n in range(n_max + 1):
        q += w * q_gamma
        weights.append(w)
        terms_y.append(term_y)
        w = w * lam / (n + 1)
        term_y = term_y * y / (n + 1)
        q_gamma += term_y
    # P(n+1, y) downward: P(n, y) = P(n+1, y) + e^{-y} y^n / n!
    p_gamma = mp.gammainc(n_max + 1, 0, y, regularized=True)
    p = mp.mpf(0)
    for n in range(n_max, -1, -1):
        p += weights[n] * p_gamma
        p_gamma += terms_y[n]
    return q, p


def quad_q(a, b):
    a, b = mp.mpf(a), mp.mpf(b)
    f = lambda x: x * mp.e ** (-(x * x + a * a) / 2) * mp.besseli(0, a * x)
    return mp.quad(f, [b, b + 10, b + 40, mp.inf])


def rows():
    ks = [0.0, 0.1, 1.0, 10.0, 100.0, 1000.0]
    us = [1e-12, 1e-6, 1e-3, 0.05, 0.3, 0.7, 1.0, 1.5, 3.0, 8.0, 30.0]
    for k in ks:
        for u in us:
            if k >= 1000 and u > 3:
                continue
            yield (float(mp.sqrt(2 * k)), float(mp.sqrt(2 * (k + 1) * u)))
    for a, b in [(12.4, 12.5), (1e-3, 2e-3), (2e-3, 1e-3), (0.5, 0.5), (5.0, 5.0), (30.0, 30.0),
                 (5.0, 40.0), (40.0, 5.0), (30.0, 1.0), (1.0, 30.0), (0.2, 37.0), (60.0, 80.0),
                 (200.0, 195.0), (200.0, 205.0), (3.0, 1e-8)]:
        a, b = float(a), float(b)
        yield (a, b)


def main():
    print("a,b,q,p")
    for a, b in rows():
        # the exact binary values the test will parse
        q, p = marcum(a, b)
        assert abs(q + p - 1) < mp.mpf(10) ** -40, (a, b, q + p)
        if q > mp.mpf(10) ** -250 and 0 < b and a < 20:
            qq = quad_q(a, b)
            assert abs(qq - q) <= mp.mpf(10) ** -20 * max(q, mp.mpf(10) ** -250) + mp.mpf(10) ** -40, (a, b, q, qq)
        print(",".join([repr(a), repr(b)] + [mp.nstr(v, 17, min_fixed=0, max_fixed=0) for v in (q, p)]))


if __name__ == "__main__":
    main()
