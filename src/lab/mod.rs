//! The lab: what serves tuvcast's own measurements and no embedder. Built with the `lab`
//! feature (the CLI turns it on).

pub mod count;
