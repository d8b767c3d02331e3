//! Slender cylinder cantilever, Tet10.
//!
//! Reference: Timoshenko & Goodier, *Theory of Elasticity*, §120–124 (Saint-Venant flexure of a
//! circular bar); its axis tip deflection equals Euler–Bernoulli's PL³/(3EI) when the root's
//! axis tangent is held (derivation in `verification::analytical::SaintVenantCantilever`).
//! Goal: within 2 % of PL³/(3EI) at L/r = 20, and the error falls as h³ (slope of a log–log
//! least-squares fit over four meshes).
//!
//! ```text
//!   z = 0: exact u imposed           z = L: exact shear traction (resultant P in +x)
//!   |=======================================|  →
//!   r = 10 mm, L = 200 mm, E = 17200 MPa, ν = 0.3, P = 100 N
//! ```

use elbow_effort::verification;

use crate::support::check;

#[test]
fn tip_deflection_matches_euler_bernoulli_within_two_percent() {
    check(verification::cantilever_tet10());
}

#[test]
fn tip_deflection_error_converges_at_third_order() {
    check(verification::cantilever_tet10_rate());
}
