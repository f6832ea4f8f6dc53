#!/usr/bin/env python3
"""uavsim yardstick: solve (P1) directly with CasADi + IPOPT, and evaluate Rust plans.

    yardstick.py MISSION.toml [--set section.key=VALUE ...] [--scheme fuj|gjt|woj|all]
                 [--starts K] [--seed S] --json OUT.json
    yardstick.py --evaluate PLAN.json [--check]

See README.md beside this file. The model is docs/model.md (sections 2-6).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

sys.dont_write_bytecode = True  # leave no __pycache__ in the repo
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model import (LN2, SCHEMES, ZETA_MAX, Params, baseline_path, baseline_point,  # noqa: E402
                   canon_scheme, evaluate, load_mission, repair_eh, tight_zeta)

FEAS_TOL = 1e-6  # a point violating any constraint by more than this is rejected


# ============================================================================ NLP
class Problem:
    """(P1) for one scheme as a CasADi NLP with parameters selecting the objective:

        obj = (1/N) sum_n [ w_lin[n] * R_n + w_sp[n] * tau * softplus(R_n / tau) ]

    with R_n the slot's secrecy rate (bits/s/Hz, the paper's smooth R~_sec[n] with the
    clipped worst case of docs/model.md). w_lin = 1, w_sp = 0 is (P1)'s smooth objective;
    w_lin = indicator of an active set gives the active-set objective; w_sp = 1 the
    softplus approximation of the true ASR. eps smooths ||q_X - w_E_hat|| at 0.

    reduced=False: variables P_S, zeta, q_S (, P_J, q_J), exactly (P1).
    reduced=True: zeta eliminated as zeta = 1 - Psi_H/(eta C_n) (EH tight, optimal for any
    fixed other variables since I_M increases with zeta) and C15 becomes eta C_n >= Psi_H.
    Same optimum, different landscape for IPOPT; used as a second formulation.
    """

    def __init__(self, P: Params, scheme: str, reduced=False, ipopt_opts=None):
        import casadi as ca
        self.ca = ca
        self.P, self.scheme, self.reduced = P, scheme, reduced
        N = P.N
        self.jam = scheme != "WoJ"
        ps = ca.SX.sym("ps", N)
        qsx, qsy = ca.SX.sym("qsx", N), ca.SX.sym("qsy", N)
        names = ["p_s"] + ([] if reduced else ["zeta"]) + ["qsx", "qsy"]
        blocks = {"p_s": ps, "qsx": qsx, "qsy": qsy}
        if not reduced:
            blocks["zeta"] = ca.SX.sym("z", N)
        if self.jam:
            pj = ca.SX.sym("pj", N)
            qjx, qjy = ca.SX.sym("qjx", N), ca.SX.sym("qjy", N)
            blocks.update(p_j=pj, qjx=qjx, qjy=qjy)
            names += ["p_j", "qjx", "qjy"]
        self.names = names
        x = ca.vertcat(*[blocks[k] for k in names])
        w_lin = ca.SX.sym("wlin", N)
        w_sp = ca.SX.sym("wsp", N)
        tau = ca.SX.sym("tau")
        eps = ca.SX.sym("eps")
        p = ca.vertcat(w_lin, w_sp, tau, eps)

        a2 = P.alpha / 2.0
        H2 = P.H ** 2
        gS = ps * (P.beta / P.N0)
        gsd = ((qsx - P.wD[0]) ** 2 + (qsy - P.wD[1]) ** 2 + H2) ** (-a2)
        # Every eavesdropper's disc (several: the largest of their rates, an fmax).
        discs = P.discs or [(P.wE, P.RE)]
        gses, gjes = [], []
        for wE, RE in discs:
            dse = ca.sqrt((qsx - wE[0]) ** 2 + (qsy - wE[1]) ** 2 + eps)
            gses.append((ca.fmax(dse - RE, 0) ** 2 + H2) ** (-a2))
        C = ps * P.beta * gsd + P.N0
        if self.jam:
            gJ = pj * (P.beta / P.N0)
            gjd = ((qjx - P.wD[0]) ** 2 + (qjy - P.wD[1]) ** 2 + H2) ** (-a2)
            for wE, RE in discs:
                dje = ca.sqrt((qjx - wE[0]) ** 2 + (qjy - wE[1]) ** 2 + eps)
                gjes.append(((dje + RE) ** 2 + H2) ** (-a2))
            C = C + pj * P.beta * gjd
        # Reduced: zeta from tight EH; fmax keeps trial points outside C15 finite (inside
        # C15 it is inactive, except at zeta = 0 exactly).
        z = ca.fmax(1 - P.psi / (P.eta * C), 0) if reduced else blocks["zeta"]
        if self.jam:
            if scheme == "GJT":
                jd = z * gJ * gjd
                IM = ca.log(1 + jd + z * gS * gsd) - ca.log1p(jd)
            else:
                IM = ca.log1p(z * gS * gsd)
            IE = None
            for gse, gje in zip(gses, gjes):
                je = gJ * gje
                ie = ca.log(1 + je + gS * gse) - ca.log1p(je)
                IE = ie if IE is None else ca.fmax(IE, ie)
        else:
            IM = ca.log1p(z * gS * gsd)
            IE = None
            for gse in gses:
                ie = ca.log1p(gS * gse)
                IE = ie if IE is None else ca.fmax(IE, ie)
        Rn = (IM - IE) / LN2  # bits/s/Hz
        sp = ca.fmax(Rn, 0) + tau * ca.log1p(ca.exp(-ca.fabs(Rn) / tau))
        obj = ca.sum1(w_lin * Rn + w_sp * sp) / N

        g, lbg, ubg = [], [], []

        def add(expr, lo, hi):
            g.append(expr)
            n = expr.shape[0]
            lbg.append(np.full(n, lo))
            ubg.append(np.full(n, hi))

        d2 = P.d ** 2
        inf = np.inf
        # C1 / C3: average power (scaled by 1/P_bar)
        add(ca.sum1(ps) / (N * P.s_pbar), -inf, 1.0)
        # C6 / C7: moves (squared, scaled by 1/d^2)
        add(((qsx[1:] - qsx[:-1]) ** 2 + (qsy[1:] - qsy[:-1]) ** 2) / d2, -inf, 1.0)
        add(ca.vertcat((P.s_end[0] - qsx[-1]) ** 2 + (P.s_end[1] - qsy[-1]) ** 2) / d2, -inf, 1.0)
        # C12: zone
        add(((qsx - P.wD[0]) ** 2 + (qsy - P.wD[1]) ** 2) / P.R ** 2, -inf, 1.0)
        # C15: EH (scaled by 1/Psi_H); reduced: eta C >= Psi_H (then zeta = tight >= 0)
        add((P.eta * C if reduced else P.eta * (1 - z) * C) / P.psi, 1.0, inf)
        if self.jam:
            add(ca.sum1(pj) / (N * P.j_pbar), -inf, 1.0)
            add(((qjx[1:] - qjx[:-1]) ** 2 + (qjy[1:] - qjy[:-1]) ** 2) / d2, -inf, 1.0)
            add(ca.vertcat((P.j_end[0] - qjx[-1]) ** 2 + (P.j_end[1] - qjy[-1]) ** 2) / d2,
                -inf, 1.0)
            add(((qjx - P.wD[0]) ** 2 + (qjy - P.wD[1]) ** 2) / P.R ** 2, -inf, 1.0)
            # C11: safety distance (squared, scaled)
            add(((qsx - qjx) ** 2 + (qsy - qjy) ** 2) / P.Dsafe ** 2, 1.0, inf)
        self.g = ca.vertcat(*g)
        self.lbg = np.concatenate(lbg)
        self.ubg = np.concatenate(ubg)

        # Bounds: C2, C4, C14; C5, C8 fix q[1]; box around w_D implied by C12/C13.
        big = P.R + 1e-6
        bnd = {"p_s": (0.0, P.s_phat), "zeta": (0.0, ZETA_MAX), "p_j": (0.0, P.j_phat),
               "qsx": (P.wD[0] - big, P.wD[0] + big), "qsy": (P.wD[1] - big, P.wD[1] + big),
               "qjx": (P.wD[0] - big, P.wD[0] + big), "qjy": (P.wD[1] - big, P.wD[1] + big)}
        fix = {"qsx": P.s_start[0], "qsy": P.s_start[1], "qjx": P.j_start[0],
               "qjy": P.j_start[1]}
        lb, ub = [], []
        for k in names:
            lo, hi = np.full(N, bnd[k][0]), np.full(N, bnd[k][1])
            if k in fix:
                lo[0] = hi[0] = fix[k]
            lb.append(lo)
            ub.append(hi)
        self.lbx = np.concatenate(lb)
        self.ubx = np.concatenate(ub)

        self.base_opts = {
            "print_level": 0,
            "sb": "yes",
            "max_iter": 500,
            "tol": 1e-9,
            "acceptable_tol": 1e-6,
            "acceptable_iter": 10,
            "constr_viol_tol": 1e-9,
            "mu_strategy": "monotone",
        }
        self.base_opts.update(ipopt_opts or {})
        self.nlp = {"x": x, "p": p, "f": -obj, "g": self.g}
        self.solver = ca.nlpsol("p1_" + scheme, "ipopt", self.nlp,
                                {"print_time": False, "show_eval_warnings": False,
                                 "ipopt": self.base_opts})
        warm = dict(self.base_opts, warm_start_init_point="yes", mu_init=1e-6, max_iter=300,
                    warm_start_bound_push=1e-9, warm_start_mult_bound_push=1e-9,
                    warm_start_slack_bound_push=1e-9)
        self.warm_solver = ca.nlpsol("p1w_" + scheme, "ipopt", self.nlp,
                                     {"print_time": False, "show_eval_warnings": False,
                                      "ipopt": warm})
        self.zeta_fn = ca.Function("zeta", [x], [z]) if reduced else None

    # ---------------------------------------------------------------- packing
    def pack(self, pt: dict) -> np.ndarray:
        src = {"p_s": pt["p_s"], "zeta": pt["zeta"], "qsx": pt["q_s"][:, 0],
               "qsy": pt["q_s"][:, 1]}
        if self.jam:
            src.update(p_j=pt["p_j"], qjx=pt["q_j"][:, 0], qjy=pt["q_j"][:, 1])
        return np.concatenate([src[k] for k in self.names]).astype(float)

    def unpack(self, x: np.ndarray) -> dict:
        N = self.P.N
        x = np.asarray(x, float).ravel()
        b = {k: x[i * N:(i + 1) * N].copy() for i, k in enumerate(self.names)}
        ps = np.clip(b["p_s"], 0.0, self.P.s_phat)
        qs = np.stack([b["qsx"], b["qsy"]], axis=1)
        qs[0] = self.P.s_start
        if self.jam:
            pj = np.clip(b["p_j"], 0.0, self.P.j_phat)
            qj = np.stack([b["qjx"], b["qjy"]], axis=1)
            qj[0] = self.P.j_start
        else:
            pj, qj = np.zeros(N), None
        if self.reduced:
            z = tight_zeta(self.P, self.scheme, ps, pj, qs, qj)
        else:
            z = np.clip(b["zeta"], 0.0, ZETA_MAX)
        return dict(p_s=ps, p_j=pj, zeta=z, q_s=qs, q_j=qj)

    # ---------------------------------------------------------------- solve
    def solve(self, x0, w_lin, w_sp, tau=1.0, eps=1e-6, warm=None):
        """warm: (lam_x, lam_g) of a previous solve to warm-start IPOPT's duals."""
        p = np.concatenate([w_lin, w_sp, [tau, eps]])
        kw = dict(x0=x0, p=p, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        solver = self.solver
        if warm is not None:
            kw.update(lam_x0=warm[0], lam_g0=warm[1])
            solver = self.warm_solver
        res = solver(**kw)
        stats = solver.stats()
        self.last_duals = (np.array(res["lam_x"]).ravel(), np.array(res["lam_g"]).ravel())
        return (np.array(res["x"]).ravel(), stats.get("return_status", "?"),
                stats.get("iter_count", -1))


# ============================================================================ starts
def _powers_feasible(rng, N, pbar, phat):
    """Random powers with mean exactly pbar and 0 <= P <= phat."""
    w = rng.gamma(2.0, 1.0, N)
    p = np.minimum(w / w.mean() * pbar, phat)
    for _ in range(50):  # redistribute what the clip removed
        deficit = N * pbar - p.sum()
        room = phat - p
        if deficit <= 1e-12 or room.sum() <= 0:
            break
        p = p + room * min(1.0, deficit / room.sum())
    return p


def _zone_point(P: Params, v):
    v = np.asarray(v, float)
    r = np.linalg.norm(v - P.wD)
    lim = 0.95 * P.R
    return P.wD + (v - P.wD) * (lim / r) if r > lim else v


def make_starts(P: Params, scheme: str, K: int, seed: int):
    """K initial points (name, point, reduced?) in priority order; the first is the
    baseline in the full (P1) formulation, the second the baseline in the reduced one;
    the rest alternate between the two formulations."""
    rng = np.random.default_rng(seed)
    N = P.N
    base = baseline_point(P, scheme)

    def with_tight(name, qs, qj, ps=None, pj=None, zscale=1.0):
        ps = np.full(N, P.s_pbar) if ps is None else ps
        if scheme == "WoJ":
            pj, qj = np.zeros(N), None
        elif pj is None:
            pj = np.full(N, P.j_pbar)
        z = tight_zeta(P, scheme, ps, pj, qs, qj) * zscale
        return (name, dict(p_s=ps, p_j=pj, zeta=z, q_s=qs, q_j=qj))

    def path(start, end, h):
        try:
            return baseline_path(start, end, _zone_point(P, h), N, P.d)
        except ValueError:
            return None

    def hover(name, hs, hj):
        qs = path(P.s_start, P.s_end, hs)
        qj = None if scheme == "WoJ" else path(P.j_start, P.j_end, hj)
        if qs is None or (scheme != "WoJ" and qj is None):
            return None
        if qj is not None and np.min(np.linalg.norm(qs - qj, axis=1)) < P.Dsafe:
            return None
        return with_tight(name, qs, qj)

    # Unit direction from D toward Eve's estimate, and its normal.
    e = P.wE - P.wD
    e = e / np.linalg.norm(e) if np.linalg.norm(e) > 0 else np.array([1.0, 0.0])
    nrm = np.array([-e[1], e[0]])
    sline = lambda a, b: a + np.outer(np.arange(N) / N, b - a)
    cands = [
        # the source hovers on the far side of D from Eve, the jammer beyond Eve
        hover("hover-S-0.8e-J+0.6e", P.wD - 0.8 * e, P.wE + 0.6 * e),
        # quiet jammer: the source alone powers the harvester (GJT's jammer hurts D)
        None if scheme == "WoJ" else
        with_tight("quiet-jammer", base["q_s"], base["q_j"], pj=np.full(N, 0.05 * P.j_pbar)),
        ("baseline-zeta0.5", dict(base, zeta=0.5 * base["zeta"])),
        hover("hover-S-0.5e-J+0.3e", P.wD - 0.5 * e, P.wE + 0.3 * e),
        with_tight("straight", sline(P.s_start, P.s_end),
                   None if scheme == "WoJ" else sline(P.j_start, P.j_end)),
        hover("hover-S-1.2e-J+1.0e", P.wD - 1.2 * e, P.wE + 1.0 * e),
        hover("hover-S-0.3e+0.4n-J", P.wD - 0.3 * e + 0.4 * nrm, P.wE),
        hover("hover-S-0.3e-0.4n-J-0.4n", P.wD - 0.3 * e - 0.4 * nrm, P.wE - 0.4 * nrm),
    ]
    cands = [c for c in cands if c is not None]
    # random feasible perturbations: random hover points, random powers, zeta <= tight
    k = 0
    while len(cands) < K + 4 and k < 500:
        k += 1
        hs = P.wD + rng.normal(0, 0.8, 2)
        hj = P.wE + rng.normal(0, 0.8, 2)
        c = hover(f"random-{k}", hs, hj)
        if c is None:
            continue
        ps = _powers_feasible(rng, N, P.s_pbar, P.s_phat)
        pj = None if scheme == "WoJ" else _powers_feasible(rng, N, P.j_pbar, P.j_phat)
        cands.append(with_tight(f"random-{k}", c[1]["q_s"], c[1]["q_j"], ps, pj,
                                zscale=rng.uniform(0.3, 1.0)))
    starts = [("baseline", base, False), ("baseline", base, True)]
    starts += [(n, p, i % 2 == 1) for i, (n, p) in enumerate(cands)]
    return starts[:max(K, 1)]


# ============================================================================ driver
def jsonable(pt: dict, scheme: str) -> dict:
    out = dict(p_s_mw=pt["p_s"].tolist(),
               p_j_mw=(np.zeros_like(pt["p_s"]) if scheme == "WoJ" else pt["p_j"]).tolist(),
               zeta=pt["zeta"].tolist(), q_s=pt["q_s"].tolist())
    out["q_j"] = None if pt["q_j"] is None else pt["q_j"].tolist()
    return out


EPS_COARSE, EPS_FINE = 1e-4, 1e-6  # smoothing of ||q - w_E_hat|| (see Problem)
TX_TOL = 1e-9  # a slot "transmits" (counts in the ASR) when its secrecy rate exceeds this


class Search:
    """Multi-start search for the best true ASR of one scheme."""

    def __init__(self, P: Params, scheme: str, verbose=True):
        self.P, self.scheme, self.verbose = P, scheme, verbose
        self.probs = {False: Problem(P, scheme, reduced=False),
                      True: Problem(P, scheme, reduced=True)}
        self.N = P.N
        self.best = dict(asr=-np.inf)
        self.best_smooth = -np.inf
        self.nsolves = 0

    # ------------------------------------------------------------ bookkeeping
    def consider(self, prob, x, stage, rec, status):
        pt = prob.unpack(x)
        ev = evaluate(self.P, self.scheme, pt)
        feas = ev["max_violation"] <= FEAS_TOL
        if feas:
            self.best_smooth = max(self.best_smooth, ev["smooth"])
            if ev["asr"] > rec["best_asr"]:
                rec.update(best_asr=ev["asr"], best_stage=stage, best_x=x.copy(),
                           best_duals=prob.last_duals, best_prob=prob)
            if ev["asr"] > self.best["asr"]:
                self.best = dict(asr=ev["asr"], smooth=ev["smooth"], pt=pt, ev=ev,
                                 start=rec["start"], stage=stage)
        rec["stages"].append(dict(stage=stage, status=status, asr=ev["asr"],
                                  smooth=ev["smooth"], max_violation=ev["max_violation"],
                                  feasible=bool(feas)))
        return pt, ev, feas

    def run(self, prob, x, w_lin, w_sp, stage, rec, tau=1.0, cold=False, duals=None):
        """cold: coarse-eps solve then fine-eps warm polish; else one warm solve
        from the given duals (default: the last solve's of this start)."""
        warm = duals if duals is not None else rec.get("duals")
        if cold or warm is None:
            x, status, _ = prob.solve(x, w_lin, w_sp, tau=tau, eps=EPS_COARSE)
            self.nsolves += 1
            warm = prob.last_duals
        x, status, _ = prob.solve(x, w_lin, w_sp, tau=tau, eps=EPS_FINE, warm=warm)
        self.nsolves += 1
        rec["duals"] = prob.last_duals
        pt, ev, feas = self.consider(prob, x, stage, rec, status)
        return x, ev, feas

    # ------------------------------------------------------------ phases
    def active_set(self, prob, x, ev, rec, tag, w_used=None):
        """Drop slots with negative secrecy rate from the objective (they keep their
        constraints, notably EH), re-solve, repeat until the set is stable.
        w_used: the linear weights x was solved with (skip if already consistent)."""
        zeros = np.zeros(self.N)
        act = ev["slot_rate"] > TX_TOL
        if w_used is not None and np.array_equal(act, np.asarray(w_used) > 0):
            return x, ev
        seen = {act.tobytes()}
        for it in range(8):
            x, ev, _ = self.run(prob, x, act.astype(float), zeros, f"{tag}-active{it}", rec)
            new = ev["slot_rate"] > TX_TOL
            if np.array_equal(new, act) or new.tobytes() in seen:
                break
            seen.add(new.tobytes())
            act = new
        return x, ev

    def softplus(self, prob, x, rec, tag):
        """Softplus approximation of [.]_+ with decreasing temperature (bits/s/Hz)."""
        zeros, ones = np.zeros(self.N), np.ones(self.N)
        ev = None
        for tau in (0.1, 0.03, 0.01):
            x, ev, _ = self.run(prob, x, zeros, ones, f"{tag}-softplus{tau:g}", rec, tau=tau)
        return self.active_set(prob, x, ev, rec, f"{tag}-softplus")

    def _modified(self, pt, F, to_tx, tx):
        """Point with slots F switched to the mode (transmitting or silent) of their
        nearest slot of that mode: powers copied from it, zeta made tight."""
        P = self.P
        q = {k: (None if v is None else v.copy()) for k, v in pt.items()}
        src = np.setdiff1d(np.nonzero(tx == to_tx)[0], F)
        if src.size == 0:
            return None
        for n in F:
            m = src[np.argmin(np.abs(src - n))]
            q["p_s"][n] = pt["p_s"][m]
            if self.scheme != "WoJ":
                q["p_j"][n] = pt["p_j"][m]
        for k, pb in (("p_s", P.s_pbar), ("p_j", P.j_pbar)):
            if q[k].mean() > pb:
                q[k] *= pb / q[k].mean()
        q["zeta"] = tight_zeta(P, self.scheme, q["p_s"], q["p_j"], q["q_s"], q["q_j"])
        return repair_eh(P, self.scheme, q)

    def mode_search(self, prob, x, duals, rec, deadline, max_rounds=40):
        """Local search over which slots transmit: move each boundary between runs of
        transmitting and silent slots by 32, 16, 8, 4, 2, 1 slots (powers copied from the
        neighbouring run), warm re-solve, active set; keep the first improvement.
        Stops at `deadline` (time.time() value)."""
        N = self.N
        zeros = np.zeros(N)
        pt = prob.unpack(x)
        ev = evaluate(self.P, self.scheme, pt)
        cur = ev["asr"]
        rec["mode_search_stopped"] = "converged"
        for rnd in range(max_rounds):
            tx = ev["slot_rate"] > TX_TOL
            bnds = np.nonzero(tx[1:] != tx[:-1])[0]
            improved = False
            trials = []
            for k in (32, 16, 8, 4, 2, 1):
                for b in bnds:  # boundary between slots b and b+1
                    left = np.arange(max(b - k + 1, 0), b + 1)
                    right = np.arange(b + 1, min(b + k + 1, N))
                    # grow the transmitting run into the silent side, then shrink it
                    trials.append((right, True) if tx[b] else (left, True))
                    trials.append((left, False) if tx[b] else (right, False))
            for F, to_tx in trials:
                if time.time() > deadline:
                    rec["mode_search_stopped"] = "time limit"
                    return x, ev
                q = self._modified(pt, F, to_tx, tx)
                if q is None:
                    continue
                w = tx.astype(float)
                w[F] = 1.0 if to_tx else 0.0
                xt, evt, feas = self.run(prob, prob.pack(q), w, zeros,
                                         f"mode{rnd}-{'grow' if to_tx else 'shrink'}{len(F)}",
                                         rec, duals=duals)
                xt, evt = self.active_set(prob, xt, evt, rec, f"mode{rnd}", w_used=w)
                if evt["max_violation"] <= FEAS_TOL and evt["asr"] > cur + 1e-7:
                    x, ev, cur, duals = xt, evt, evt["asr"], rec["duals"]
                    pt = prob.unpack(x)
                    improved = True
                    break
            if not improved:
                break
        return x, ev

    # ------------------------------------------------------------ driver
    def solve(self, K: int, seed: int, refine: int = 2, mode_seconds: float = 90.0,
              softplus=True):
        N = self.N
        ones, zeros = np.ones(N), np.zeros(N)
        per_start = []
        for name, st, red in make_starts(self.P, self.scheme, K, seed):
            prob = self.probs[red]
            ts = time.time()
            rec = dict(start=f"{name}/{'reduced' if red else 'full'}", best_asr=-np.inf,
                       best_stage=None, stages=[], duals=None)
            x0 = prob.pack(repair_eh(self.P, self.scheme, st))
            prob.last_duals = None
            self.consider(prob, x0, "initial", rec, "-")
            # 1) smooth (P1) objective, then active-set refinement of the true ASR
            xs, evs, _ = self.run(prob, x0, ones, zeros, "smooth", rec, cold=True)
            xa, eva = self.active_set(prob, xs, evs, rec, "smooth", w_used=ones)
            # 2) softplus continuation, only if some slot's secrecy rate is negative
            if softplus and np.any(eva["slot_rate"] < -TX_TOL):
                self.softplus(prob, xa, rec, "smooth")
            rec["seconds"] = time.time() - ts
            per_start.append(rec)
            if self.verbose:
                print(f"  [{self.scheme}] start {rec['start']:30s} best true ASR "
                      f"{rec['best_asr']:.4f} ({rec['best_stage']}, {rec['seconds']:.1f}s)",
                      flush=True)
        # 3) mode search from the best distinct start results, sharing one time budget
        done = []
        deadline = time.time() + mode_seconds
        for rec in sorted([r for r in per_start if r.get("best_x") is not None],
                          key=lambda r: -r["best_asr"]):
            if len(done) >= refine:
                break
            if any(abs(rec["best_asr"] - d) < 1e-6 for d in done):
                continue
            done.append(rec["best_asr"])
            ts = time.time()
            before = rec["best_asr"]
            if time.time() > deadline:
                break
            self.mode_search(rec["best_prob"], rec["best_x"], rec["best_duals"], rec,
                             deadline)
            rec["mode_search_seconds"] = time.time() - ts
            if self.verbose:
                print(f"  [{self.scheme}] mode search from {rec['start']:22s} "
                      f"{before:.4f} -> {rec['best_asr']:.4f} ({rec['best_stage']}, "
                      f"{rec['mode_search_seconds']:.1f}s, {rec['mode_search_stopped']})",
                      flush=True)
        for r in per_start:
            for k in ("duals", "best_x", "best_duals", "best_prob"):
                r.pop(k, None)
        return per_start


def solve_scheme(P: Params, scheme: str, K: int, seed: int, refine: int = 2,
                 mode_seconds: float = 90.0, verbose=True):
    t0, c0 = time.time(), time.process_time()
    S = Search(P, scheme, verbose)
    base = baseline_point(P, scheme)
    base_ev = evaluate(P, scheme, base)
    per_start = S.solve(K, seed, refine, mode_seconds)
    best = S.best
    out = dict(scheme=scheme,
               baseline_asr_bps_hz=base_ev["asr"],
               baseline_smooth_objective_bps_hz=base_ev["smooth"],
               seconds=time.time() - t0, cpu_seconds=time.process_time() - c0,
               solves=S.nsolves, starts=len(per_start))
    if np.isfinite(best["asr"]):
        out.update(best_asr_bps_hz=best["asr"],
                   best_smooth_objective_bps_hz=S.best_smooth,
                   best_point_smooth_objective_bps_hz=best["smooth"],
                   best_start=best["start"], best_stage=best["stage"],
                   max_violation=best["ev"]["max_violation"],
                   violations=best["ev"]["violations"],
                   transmitting_slots=int(np.sum(best["ev"]["slot_rate"] > TX_TOL)),
                   asr_bps_hz=best["asr"])
        out.update(jsonable(best["pt"], scheme))
    else:
        out.update(best_asr_bps_hz=None, best_smooth_objective_bps_hz=None,
                   max_violation=None, note="no feasible point found")
    out["per_start"] = [dict(r, best_asr=(r["best_asr"] if np.isfinite(r["best_asr"]) else None))
                        for r in per_start]
    return out


def run_solve(args):
    mission = load_mission(args.mission, args.set or [])
    P = Params.from_mission(mission)
    schemes = SCHEMES if args.scheme == "all" else (canon_scheme(args.scheme),)
    results = []
    for s in schemes:
        print(f"solving {s}: N={P.N}, {args.starts} starts", flush=True)
        results.append(solve_scheme(P, s, args.starts, args.seed, args.refine,
                                    args.mode_seconds))
    print()
    print(f"{'scheme':6s} {'baseline':>9s} {'best ASR':>9s} {'smooth*':>9s} {'maxviol':>9s} "
          f"{'secs':>7s}  best start/stage")
    for r in results:
        b = r["best_asr_bps_hz"]
        print(f"{r['scheme']:6s} {r['baseline_asr_bps_hz']:9.4f} "
              f"{(b if b is not None else float('nan')):9.4f} "
              f"{(r['best_smooth_objective_bps_hz'] or float('nan')):9.4f} "
              f"{(r['max_violation'] if r['max_violation'] is not None else float('nan')):9.2e} "
              f"{r['seconds']:7.1f}  {r.get('best_start')}/{r.get('best_stage')}")
    doc = dict(tool="uavsim yardstick (CasADi/IPOPT)", mission_file=args.mission,
               overrides=args.set or [], seed=args.seed, starts=args.starts,
               mission=mission, schemes=results)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(doc, fh, indent=1)
        print(f"wrote {args.json}")


# ============================================================================ evaluate
def run_evaluate(args):
    with open(args.evaluate) as fh:
        plan = json.load(fh)
    P = Params.from_mission(plan["mission"])
    ok = True
    for s in plan["schemes"]:
        scheme = canon_scheme(s["scheme"])
        N = P.N
        arr = lambda k: np.asarray(s[k], float) if s.get(k) is not None else None
        pt = dict(p_s=arr("p_s_mw"), p_j=arr("p_j_mw"), zeta=arr("zeta"),
                  q_s=arr("q_s"), q_j=arr("q_j"))
        if scheme == "WoJ":
            pt["q_j"] = None
            if pt["p_j"] is None:
                pt["p_j"] = np.zeros(N)
        problems = []
        for k, shape in (("p_s", (N,)), ("zeta", (N,)), ("q_s", (N, 2))) + \
                (() if scheme == "WoJ" else (("p_j", (N,)), ("q_j", (N, 2)))):
            if pt[k] is None or pt[k].shape != shape:
                problems.append(f"{k}: expected shape {shape}, got "
                                f"{None if pt[k] is None else pt[k].shape}")
        if scheme == "WoJ" and pt["p_j"].shape != (N,):
            problems.append(f"p_j: expected shape {(N,)}, got {pt['p_j'].shape}")
        if problems:
            print(f"{scheme}: malformed plan: " + "; ".join(problems))
            ok = False
            continue
        ev = evaluate(P, scheme, pt)
        claimed = s.get("asr_bps_hz")
        rel = (abs(ev["asr"] - claimed) / max(abs(claimed), 1e-12)
               if claimed is not None else float("nan"))
        print(f"{scheme}: recomputed ASR {ev['asr']:.9f} bits/s/Hz (plan says "
              f"{claimed if claimed is not None else 'nothing'}; rel. diff {rel:.2e}), "
              f"smooth objective {ev['smooth']:.9f}, slots with rate <= 0 "
              f"{int(np.sum(ev['slot_rate'] <= TX_TOL))}/{N}")
        print("   " + "  ".join(f"{k}={v:.2e}" for k, v in ev["violations"].items()))
        bad = [k for k, v in ev["violations"].items() if v > FEAS_TOL]
        if bad:
            print(f"   constraints violated by more than {FEAS_TOL:g}: {', '.join(bad)}")
            ok = False
        if claimed is None or not rel <= 1e-6:
            print("   ASR mismatch (or missing asr_bps_hz)")
            ok = False
    print("CHECK " + ("PASSED" if ok else "FAILED"))
    if args.check and not ok:
        sys.exit(1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mission", nargs="?", help="mission TOML file")
    ap.add_argument("--set", action="append", metavar="section.key=VALUE",
                    help="override a mission key; VALUE is TOML (repeatable)")
    ap.add_argument("--scheme", default="all", choices=["fuj", "gjt", "woj", "all"],
                    type=str.lower)
    ap.add_argument("--starts", type=int, default=6, help="initial points per scheme")
    ap.add_argument("--refine", type=int, default=2,
                    help="run the mode search from this many best distinct starts")
    ap.add_argument("--mode-seconds", type=float, default=90.0,
                    help="time budget (s) of the mode search per scheme")
    ap.add_argument("--seed", type=int, default=12345, help="numpy seed for random starts")
    ap.add_argument("--json", metavar="OUT.json", help="write results here")
    ap.add_argument("--evaluate", metavar="PLAN.json", help="evaluate a plan file instead")
    ap.add_argument("--check", action="store_true",
                    help="with --evaluate: exit 1 on ASR mismatch or violation > 1e-6")
    args = ap.parse_args(argv)
    if args.evaluate:
        run_evaluate(args)
    elif args.mission:
        run_solve(args)
    else:
        ap.error("give MISSION.toml or --evaluate PLAN.json")


if __name__ == "__main__":
    main()
