//! Present so that the build-dependencies in `Cargo.toml` (which choose host-side features)
//! are part of the build.
fn main() {}
