//! The datasets (`src/dataset`): the `fe` dataset the service starts from.

mod fe;
