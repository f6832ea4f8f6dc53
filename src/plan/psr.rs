//! The power-splitting block of Algorithm 1 (the paper's P6): with powers and routes fixed,
//! I_M increases with zeta and EH `eta (1 - zeta) C_n >= Psi_H` bounds it above, so the
//! optimum is the EH-tight closed form `zeta = [1 - Psi_H / (eta C_n)]_+`
//! ([`LinkModel::eh_tight_psr`]). Exact: no surrogate.

use crate::design::Design;
use crate::link::{LinkModel, Scheme};

/// The optimal zeta of every slot of `design`.
pub fn psr_block(link: &LinkModel, scheme: Scheme, design: &Design) -> Vec<f64> {
    design
        .slot_iter()
        .map(|s| link.eh_tight_psr(scheme, &s))
        .collect()
}
