//! The seed arm's modes by its chain: the proven fast path
//! ([`super::fast`]) first, the bisection and the Aberth iteration of
//! [`super`] where its proof fails.

use nalgebra::{DMatrix, Matrix5, Vector5};
use num_complex::Complex64;

use super::{
    Cdd, Chain, ChainModes, DampedMode, FreeParts, ModalError, START_VECTORS, UndampedMode,
    chain_mass_mac, cluster_vectors, damped_modes_at, damped_roots, dd, distinct_roots, fast,
    m_orthonormal, null_vectors, real_null_vector, undamped_eigenvalues, undamped_modes_at,
};
use crate::physics::model::ChainLinear;

impl ChainModes {
    /// Both analyses of `lin`.
    pub fn of(lin: &ChainLinear) -> Result<ChainModes, ModalError> {
        Ok(ChainModes {
            undamped: undamped_modes(lin)?,
            damped: damped_modes(lin)?,
        })
    }

    /// The mass-weighted MAC matrix `|φᴴMψ|² / ((φᴴMφ)(ψᴴMψ))`, rows
    /// undamped modes, columns damped modes. The coordinates mix metres and
    /// radians, so only the mass weighting makes the number independent of
    /// units; it is the MAC the sweeps track modes by.
    pub fn mac(&self, m: &Matrix5<f64>) -> DMatrix<f64> {
        let cast = |v: &Vector5<f64>| v.map(|x| Complex64::new(x, 0.0));
        DMatrix::from_fn(self.undamped.len(), self.damped.len(), |i, j| {
            chain_mass_mac(m, &cast(&self.undamped[i].shape), &self.damped[j].shape)
        })
    }
}

/// The undamped modes of `lin`, ascending in frequency.
pub fn undamped_modes(lin: &ChainLinear) -> Result<Vec<UndampedMode>, ModalError> {
    let p = &lin.params;
    let chain = Chain::of(p);
    let free = FreeParts::of(p);
    let rigid = free.springs.len();
    let sigmas = match fast::undamped_eigenvalues(&chain, lin, rigid) {
        Some(sigmas) => sigmas,
        None => undamped_eigenvalues(&chain, rigid)?,
    };

    undamped_modes_at(&lin.m, &free.springs, &sigmas, |shift, cluster, against| {
        START_VECTORS.iter().skip(cluster).find_map(|start| {
            real_null_vector(&chain, shift, start).and_then(|x| m_orthonormal(&lin.m, x, against))
        })
    })
}

/// The damped modes of `lin`, ascending in |λ|.
pub fn damped_modes(lin: &ChainLinear) -> Result<Vec<DampedMode>, ModalError> {
    let p = &lin.params;
    let chain = Chain::of(p);
    let free = FreeParts::of(p);
    // The multiplicity of λ = 0: one per null vector of K, one more per
    // null vector of C within it (there λ²M alone is left).
    let zeros = free.springs.len() + free.both.len();
    let roots = match fast::damped_roots(&chain, zeros) {
        Some(roots) => roots,
        None => damped_roots(&chain, zeros)?,
    };

    let undamped = p.dampings() == [0.0; 6];
    let lambdas = distinct_roots(roots, undamped)?;
    damped_modes_at(
        free.springs.iter().chain(&free.both),
        &lambdas,
        |centre, size| {
            let z = Cdd::new(dd(centre.re), dd(centre.im));
            let vectors = cluster_vectors(&chain, z, size);
            if vectors.is_empty() {
                null_vectors(lin, centre, size)
            } else {
                vectors
            }
        },
    )
}
