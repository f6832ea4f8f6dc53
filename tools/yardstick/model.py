"""Exact (numpy) model of the uavsim mission: parameters, baseline, rates, constraints.

Everything here follows docs/model.md sections 2-6 (which override the paper).
Independent of the Rust code: it is the yardstick's own reading of the model.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass

import numpy as np

LN2 = math.log(2.0)
ZETA_MAX = 1.0 - 1e-9  # 0 <= zeta < 1, enforced as zeta <= 1 - 1e-9 in the solver

SCHEMES = ("FUJ", "GJT", "WoJ")


# ----------------------------------------------------------------------------- mission
def parse_set(expr: str):
    """`section.key=VALUE` with VALUE in TOML syntax -> (section, key, value)."""
    if "=" not in expr:
        raise SystemExit(f"--set expects section.key=VALUE, got {expr!r}")
    lhs, rhs = expr.split("=", 1)
    lhs = lhs.strip()
    if "." not in lhs:
        raise SystemExit(f"--set expects section.key=VALUE, got {expr!r}")
    section, key = lhs.split(".", 1)
    try:
        value = tomllib.loads("x = " + rhs.strip())["x"]
    except tomllib.TOMLDecodeError as exc:
        raise SystemExit(f"--set {expr!r}: VALUE is not TOML: {exc}")
    return section.strip(), key.strip(), value


def load_mission(path: str, sets=()) -> dict:
    with open(path, "rb") as fh:
        mission = tomllib.load(fh)
    for expr in sets:
        section, key, value = parse_set(expr)
        mission.setdefault(section, {})[key] = value
    return mission


@dataclass
class Params:
    T: float
    N: int
    H: float
    R: float  # zone radius R_tilde
    wD: np.ndarray
    wE: np.ndarray  # eve estimate (the first disc's)
    RE: float
    Dsafe: float
    vmax: float
    d: float  # per-slot step d_tilde
    s_start: np.ndarray
    s_end: np.ndarray
    s_pbar: float
    s_phat: float
    j_start: np.ndarray
    j_end: np.ndarray
    j_pbar: float
    j_phat: float
    N0: float
    beta: float  # beta_bar = gamma0 * N0
    alpha: float
    psi: float  # Psi_H in mW
    eta: float
    # Every eavesdropper's disc (centre, radius): [[eavesdropper]] entries, or the one of
    # geometry.eve_estimate / eve_radius. The worst case is the largest over them.
    discs: list = None

    @staticmethod
    def from_mission(m: dict) -> "Params":
        t, g, s, j, l = m["time"], m["geometry"], m["source"], m["jammer"], m["link"]
        N = int(t["slots"])
        T = float(t["duration_s"])
        N0 = 10.0 ** (float(l["noise_dbm"]) / 10.0)
        gamma0 = 10.0 ** (float(l["gamma0_db"]) / 10.0)
        arr = lambda v: np.asarray(v, dtype=float)
        if m.get("eavesdropper"):
            discs = [(arr(e["estimate"]), float(e["radius"])) for e in m["eavesdropper"]]
        else:
            discs = [(arr(g["eve_estimate"]), float(g["eve_radius"]))]
        return Params(
            T=T, N=N, H=float(g["altitude"]), R=float(g["zone_radius"]),
            wD=arr(g["destination"]), wE=discs[0][0], RE=discs[0][1], discs=discs,
            Dsafe=float(g["safety_distance"]), vmax=float(g["max_speed"]),
            d=float(g["max_speed"]) * T / N,
            s_start=arr(s["start"]), s_end=arr(s["end"]),
            s_pbar=float(s["average_power_mw"]), s_phat=float(s["peak_power_mw"]),
            j_start=arr(j["start"]), j_end=arr(j["end"]),
            j_pbar=float(j["average_power_mw"]), j_phat=float(j["peak_power_mw"]),
            N0=N0, beta=gamma0 * N0, alpha=float(l["path_loss_exponent"]),
            psi=10.0 ** (float(l["eh_threshold_dbm"]) / 10.0), eta=float(l["eh_efficiency"]),
        )


def canon_scheme(name: str) -> str:
    for s in SCHEMES:
        if s.lower() == str(name).lower():
            return s
    raise ValueError(f"unknown scheme {name!r}")


# ----------------------------------------------------------------------------- baseline
def baseline_path(start, end, h, N, d):
    """Positions q[1..N] (array N x 2) of docs/model.md section 6's baseline.

    p_1 = start, p_{N+1} = end; fly at full step d toward hover point h, hover, leave so that
    the N-th move (from q[N]) lands exactly on `end`; turn midway if time is short.
    """
    start, end, h = (np.asarray(v, float) for v in (start, end, h))
    a = float(np.linalg.norm(h - start))
    b = float(np.linalg.norm(end - h))
    q = np.zeros((N, 2))
    if a + b <= N * d + 1e-12:
        u1 = (h - start) / a if a > 0 else np.zeros(2)
        u2 = (end - h) / b if b > 0 else np.zeros(2)
        for j in range(1, N + 1):
            if (j - 1) * d < a:
                q[j - 1] = start + min((j - 1) * d, a) * u1
            elif (N + 1 - j) * d < b:
                q[j - 1] = end - min((N + 1 - j) * d, b) * u2
            else:
                q[j - 1] = h
        return q
    # Time short: turn at p on start->h with |p-start| + |end-p| = N d.
    L = N * d
    if np.linalg.norm(end - start) > L + 1e-12:
        raise ValueError("landing site unreachable at max speed: |end-start| = "
                         f"{np.linalg.norm(end - start):.6g} > N d = {L:.6g}")
    u1 = (h - start) / a
    lo, hi = 0.0, a
    f = lambda t: t + np.linalg.norm(end - (start + t * u1)) - L
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
    tp = lo
    p = start + tp * u1
    seg2 = float(np.linalg.norm(end - p))
    u2 = (end - p) / seg2 if seg2 > 0 else np.zeros(2)
    for j in range(1, N + 1):
        s = (j - 1) * d
        q[j - 1] = start + s * u1 if s <= tp else p + min(s - tp, seg2) * u2
    return q


def tight_zeta(P: Params, scheme, ps, pj, qs, qj):
    C = eh_input(P, scheme, ps, pj, qs, qj)
    return np.clip(1.0 - P.psi / (P.eta * C), 0.0, ZETA_MAX)


def baseline_point(P: Params, scheme: str) -> dict:
    N = P.N
    qs = baseline_path(P.s_start, P.s_end, P.wD, N, P.d)
    ps = np.full(N, P.s_pbar)
    if scheme == "WoJ":
        qj = None
        pj = np.zeros(N)
    else:
        qj = baseline_path(P.j_start, P.j_end, P.wE, N, P.d)
        pj = np.full(N, P.j_pbar)
    z = tight_zeta(P, scheme, ps, pj, qs, qj)
    return dict(p_s=ps, p_j=pj, zeta=z, q_s=qs, q_j=qj)


# ----------------------------------------------------------------------------- rates
def gain(P: Params, d2):
    return d2 ** (-P.alpha / 2.0)


def eh_input(P: Params, scheme, ps, pj, qs, qj):
    """C_n = P_S beta gSD + P_J beta gJD + N0 (mW), before (1-zeta) eta."""
    gsd = gain(P, np.sum((qs - P.wD) ** 2, axis=1) + P.H ** 2)
    C = ps * P.beta * gsd + P.N0
    if scheme != "WoJ":
        gjd = gain(P, np.sum((qj - P.wD) ** 2, axis=1) + P.H ** 2)
        C = C + pj * P.beta * gjd
    return C


def rates(P: Params, scheme: str, pt: dict):
    """Per-slot I_M, I_E (worst-case bound), secrecy rate, E_H; bits/s/Hz and mW."""
    ps, z, qs = pt["p_s"], pt["zeta"], pt["q_s"]
    gS = ps * P.beta / P.N0
    gsd = gain(P, np.sum((qs - P.wD) ** 2, axis=1) + P.H ** 2)
    discs = P.discs or [(P.wE, P.RE)]
    gse = [gain(P, np.maximum(np.linalg.norm(qs - wE, axis=1) - RE, 0.0) ** 2 + P.H ** 2)
           for wE, RE in discs]
    if scheme == "WoJ":
        IM = np.log1p(z * gS * gsd) / LN2
        IE = np.max([np.log1p(gS * g) / LN2 for g in gse], axis=0)
        pj = np.zeros_like(ps)
        qj = None
    else:
        pj, qj = pt["p_j"], pt["q_j"]
        gJ = pj * P.beta / P.N0
        gjd = gain(P, np.sum((qj - P.wD) ** 2, axis=1) + P.H ** 2)
        gje = [gain(P, (np.linalg.norm(qj - wE, axis=1) + RE) ** 2 + P.H ** 2) for wE, RE in discs]
        if scheme == "GJT":
            IM = np.log1p(z * gS * gsd / (z * gJ * gjd + 1.0)) / LN2
        else:
            IM = np.log1p(z * gS * gsd) / LN2
        IE = np.max([np.log1p(gS * a / (gJ * b + 1.0)) / LN2 for a, b in zip(gse, gje)], axis=0)
    EH = P.eta * (1.0 - z) * eh_input(P, scheme, ps, pj, qs, qj)
    return IM, IE, IM - IE, EH


def violations(P: Params, scheme: str, pt: dict) -> dict:
    """Max violation of each constraint C1-C15 (0 = satisfied), in the constraint's units
    (mW for C1-C4 and C15, length for C5-C13, zeta for C14)."""
    pos = lambda x: float(max(np.max(x), 0.0)) + 0.0 if np.size(x) else 0.0
    nrm = lambda v: np.linalg.norm(v, axis=-1)
    ps, z, qs = pt["p_s"], pt["zeta"], pt["q_s"]
    v = {}
    v["C1"] = pos(np.mean(ps) - P.s_pbar)
    v["C2"] = pos(np.concatenate([-ps, ps - P.s_phat]))
    v["C5"] = float(nrm(qs[0] - P.s_start))
    v["C6"] = pos(nrm(np.diff(qs, axis=0)) - P.d)
    v["C7"] = pos(nrm(P.s_end - qs[-1]) - P.d)
    v["C12"] = pos(nrm(qs - P.wD) - P.R)
    if scheme == "WoJ":
        # No jammer: P_J must be 0 (a nonzero p_j counts against C3/C4); no C8-C11, C13.
        pj = pt.get("p_j")
        bad = float(np.max(np.abs(pj))) if pj is not None and np.size(pj) else 0.0
        v["C3"] = bad
        v["C4"] = bad
        for k in ("C8", "C9", "C10", "C11", "C13"):
            v[k] = 0.0
    else:
        pj, qj = pt["p_j"], pt["q_j"]
        v["C3"] = pos(np.mean(pj) - P.j_pbar)
        v["C4"] = pos(np.concatenate([-pj, pj - P.j_phat]))
        v["C8"] = float(nrm(qj[0] - P.j_start))
        v["C9"] = pos(nrm(np.diff(qj, axis=0)) - P.d)
        v["C10"] = pos(nrm(P.j_end - qj[-1]) - P.d)
        v["C11"] = pos(P.Dsafe - nrm(qs - qj))
        v["C13"] = pos(nrm(qj - P.wD) - P.R)
    # 0 <= zeta < 1: zeta >= 1 breaks the strict inequality and counts as a violation >= 1.
    c14 = pos(-z)
    if np.any(z >= 1.0):
        c14 = max(c14, 1.0 + float(np.max(z) - 1.0))
    v["C14"] = c14
    _, _, _, EH = rates(P, scheme, pt)
    v["C15"] = pos(P.psi - EH)
    return {k: v[k] for k in sorted(v, key=lambda s: int(s[1:]))}


def evaluate(P: Params, scheme: str, pt: dict) -> dict:
    IM, IE, sr, EH = rates(P, scheme, pt)
    viol = violations(P, scheme, pt)
    return dict(
        asr=float(np.mean(np.maximum(sr, 0.0))),
        smooth=float(np.mean(sr)),
        slot_rate=sr, i_m=IM, i_e=IE, e_h=EH,
        violations=viol,
        max_violation=float(max(viol.values())),
    )


def repair_eh(P: Params, scheme: str, pt: dict, margin=1e-6) -> dict:
    """Raise P_S (up to its peak, then P_J) in slots where even zeta = 0 cannot meet EH,
    so that an initial point has a finite reduced-form zeta. Budgets may then be exceeded;
    the solver restores them."""
    pt = {k: (None if v is None else np.array(v, float, copy=True)) for k, v in pt.items()}
    need = P.psi / P.eta * (1.0 + margin)
    gsd = gain(P, np.sum((pt["q_s"] - P.wD) ** 2, axis=1) + P.H ** 2)
    C = eh_input(P, scheme, pt["p_s"], pt["p_j"], pt["q_s"], pt["q_j"])
    short = C < need
    if np.any(short):
        add = (need - C[short]) / (P.beta * gsd[short])
        pt["p_s"][short] = np.minimum(pt["p_s"][short] + add, P.s_phat)
        if scheme != "WoJ":
            C = eh_input(P, scheme, pt["p_s"], pt["p_j"], pt["q_s"], pt["q_j"])
            gjd = gain(P, np.sum((pt["q_j"] - P.wD) ** 2, axis=1) + P.H ** 2)
            short = C < need
            add = (need - C[short]) / (P.beta * gjd[short])
            pt["p_j"][short] = np.minimum(pt["p_j"][short] + add, P.j_phat)
    pt["zeta"] = np.minimum(pt["zeta"], tight_zeta(P, scheme, pt["p_s"], pt["p_j"],
                                                   pt["q_s"], pt["q_j"]))
    return pt
