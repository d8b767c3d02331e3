//! The datasets (`src/dataset`): the `fe` dataset the service starts from, its model geometry,
//! and the questions solved on the fitted functions (`app::limits`, `app::capacity`).

mod capacity;
mod fe;
mod geometry;
mod limits;
mod sharing;
mod support;
