//! No code: this crate exists for its `Cargo.toml`, which gives the Python extension's own build
//! the dependency features of the workspace's build (see the comment there).
