//! The fits (`src/fit`) against the paper's published coefficients.

mod table3;
