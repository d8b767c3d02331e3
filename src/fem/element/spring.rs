//! Linear spring with a stiffness per global axis (a CELAS/CBUSH-like element), between two
//! nodes or from a node to ground: per axis i, `K_i = k_i [1 −1; −1 1]` (or `[k_i]` grounded).
//!
//! Depends on: nothing in the crate. Used in tests (a known flexibility in series) and as a soft support.

/// Element stiffness, row-major (6×6 between two nodes, 3×3 to ground) into `k`.
pub fn stiffness(kxyz: [f64; 3], grounded: bool, k: &mut [f64]) {
    let nd = if grounded { 3 } else { 6 };
    k[..nd * nd].fill(0.0);
    for i in 0..3 {
        k[i * nd + i] = kxyz[i];
        if !grounded {
            k[(i + 3) * nd + i + 3] = kxyz[i];
            k[i * nd + i + 3] = -kxyz[i];
            k[(i + 3) * nd + i] = -kxyz[i];
        }
    }
}
