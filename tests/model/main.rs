//! The elbow model (`src/model`): the model file, posing, muscle paths, the mesher and the
//! meshed elbow, and the elbow on the FE engine. One test binary; a module per file or folder
//! of `src/model` it checks.

mod fe;
mod file;
mod iterative;
mod mesh;
mod muscle;
mod nonlinear;
mod pose;
mod tension;
