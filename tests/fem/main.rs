//! The FE engine (`src/fem`) and its verification cases (`src/verification`): closed forms,
//! patch tests, equilibrium, singular models, and the engine's plumbing against itself. One
//! test binary; a module per topic.

mod assembly;
mod bar_truss;
mod cantilever;
mod condense;
mod equilibrium;
mod iterative;
mod lame;
mod mesh;
mod nonlinear;
mod patch;
mod quality;
mod rbe2;
mod singular;
mod stress_blocks;
mod support;
mod verification_report;
mod vtk;
